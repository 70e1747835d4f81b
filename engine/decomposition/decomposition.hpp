#pragma once
// Decomposition: the simulation ranks as a px × py × pz grid of blocks whose faces are the
// load-balanced cut planes (tensor product: all blocks of a slab share its cuts). Rank of block
// (cx, cy, cz) = (cz * py + cy) * px + cx in the simulation communicator.
#include "base/vec3.hpp"
#include "decomposition/load_balance.hpp"

#include <mpi.h>

#include <array>
#include <vector>

namespace pyrobed::decomposition {

class Decomposition {
public:
    Decomposition() = default;
    /// bin_width: smallest allowed block width (>= ghost range), cuts lie on this bin grid.
    Decomposition(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic, double bin_width,
                  MPI_Comm comm);

    /// Bin-grid histogram of the cost of x[0, n) (weights[i], or 1 per particle); with reduce,
    /// summed over all ranks (collective).
    CostHistogram histogram(const std::vector<Vec3>& x, std::size_t n, bool reduce,
                            const std::vector<double>* weights = nullptr) const;
    /// Set cuts from a balance result.
    void set_cuts(const BalancedCuts& cuts);
    /// Balance for `ranks` blocks on a global histogram (no communication).
    BalancedCuts plan(const CostHistogram& h, std::array<int, 3> fixed_dims) const;

    int owner(const Vec3& x) const; // x must be wrapped into the domain
    Vec3 wrap(const Vec3& x) const; // periodic axes wrapped into [lo, hi)
    int rank() const { return m_rank; }
    int size() const { return m_size; }
    MPI_Comm comm() const { return m_comm; }
    const std::array<int, 3>& dims() const { return m_dims; }
    const std::array<int, 3>& coords() const { return m_coords; }
    Vec3 block_lo() const { return m_block_lo; }
    Vec3 block_hi() const { return m_block_hi; }
    Vec3 domain_lo() const { return m_lo; }
    Vec3 domain_hi() const { return m_hi; }
    const std::array<bool, 3>& periodic() const { return m_periodic; }
    /// Neighbour rank along axis in direction dir (-1 or +1), or -1 at a wall.
    int neighbor(int axis, int dir) const;
    std::array<int, 3> bins() const { return m_bins; }
    const std::array<std::vector<double>, 3>& cuts() const { return m_cuts; }
    /// The cuts as last set (bin indices; checkpoints store them for exact continuation).
    const BalancedCuts& balanced_cuts() const { return m_balanced; }
    double imbalance() const { return m_imbalance; }
    void set_imbalance(double v) { m_imbalance = v; }

private:
    int block_rank(std::array<int, 3> c) const;
    Vec3 m_lo{}, m_hi{};
    std::array<bool, 3> m_periodic{};
    std::array<int, 3> m_bins{1, 1, 1};
    MPI_Comm m_comm = MPI_COMM_NULL;
    int m_rank = 0, m_size = 1;
    std::array<int, 3> m_dims{1, 1, 1}, m_coords{0, 0, 0};
    std::array<std::vector<double>, 3> m_cuts; // dims+1 coordinates per axis
    Vec3 m_block_lo{}, m_block_hi{};
    double m_imbalance = 1.0;
    BalancedCuts m_balanced;
};

} // namespace pyrobed::decomposition
