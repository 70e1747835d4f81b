#pragma once
// Decomposition: the simulation ranks as a px × py × pz grid of blocks whose faces are the
// load-balanced cut planes (tensor product: all blocks of a slab share its cuts). Rank of block
// (cx, cy, cz) = (cz * py + cy) * px + cx in the simulation communicator.
#include "base/vec3.hpp"
#include "decomposition/load_balance.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <vector>

namespace pyrobed::decomposition {

class Decomposition {
public:
    Decomposition() = default;
    /// bin_width: smallest allowed block width (>= ghost range), cuts lie on this bin grid.
    Decomposition(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic, double bin_width,
                  MPI_Comm comm);
    /// Bins on a cell grid (the fluid grid, grid::make_decomposition): axis d has cells[d] cells
    /// of equal width (hi - lo) / cells[d]; every bin is cells_per_bin[d] cells wide except the
    /// last, which also takes the remainder (cells_per_bin[d] .. 2 cells_per_bin[d] - 1 cells),
    /// so every cut plane lies exactly on a cell face: cut_cells() gives its cell index. Blocks
    /// are at least min_bins[d] bins wide along axes that are cut.
    Decomposition(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic,
                  std::array<int, 3> cells, std::array<int, 3> cells_per_bin, MPI_Comm comm,
                  std::array<int, 3> min_bins = {1, 1, 1});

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
    /// Built on a cell grid (the second constructor)?
    bool cell_aligned() const { return m_cells[0] > 0; }
    /// Cell counts and cells per bin of a cell-aligned decomposition ({0, 0, 0} otherwise).
    std::array<int, 3> cells() const { return m_cells; }
    std::array<int, 3> cells_per_bin() const { return m_cells_per_bin; }
    /// Smallest block width in bins along an axis that is cut.
    std::array<int, 3> min_bins() const { return m_min_bins; }
    /// Most blocks that fit along axis d.
    int max_blocks(int d) const {
        return std::max(1, m_bins[static_cast<std::size_t>(d)] /
                               m_min_bins[static_cast<std::size_t>(d)]);
    }
    /// Cell index of the low face of bin b along axis (b = bins: the number of cells).
    /// Cell-aligned decompositions only.
    int bin_cell(int axis, int b) const;
    /// The cut planes as cell indices (dims+1 per axis). Cell-aligned decompositions only.
    std::vector<int> cut_cells(int axis) const;
    double imbalance() const { return m_imbalance; }
    void set_imbalance(double v) { m_imbalance = v; }

private:
    int block_rank(std::array<int, 3> c) const;
    void init_comm();
    int bin_of(int axis, double x) const;
    Vec3 m_lo{}, m_hi{};
    std::array<bool, 3> m_periodic{};
    std::array<int, 3> m_bins{1, 1, 1};
    std::array<int, 3> m_cells{0, 0, 0}, m_cells_per_bin{0, 0, 0}; // cell-aligned bins only
    std::array<int, 3> m_min_bins{1, 1, 1};
    MPI_Comm m_comm = MPI_COMM_NULL;
    int m_rank = 0, m_size = 1;
    std::array<int, 3> m_dims{1, 1, 1}, m_coords{0, 0, 0};
    std::array<std::vector<double>, 3> m_cuts; // dims+1 coordinates per axis
    Vec3 m_block_lo{}, m_block_hi{};
    double m_imbalance = 1.0;
    BalancedCuts m_balanced;
};

} // namespace pyrobed::decomposition
