#pragma once
// The cells one simulation rank owns (docs/grid.md). The blocks of the particle decomposition
// are the blocks of the fluid grid: every cut plane lies on a cell face, converted to a cell
// index exactly through the bin grid (never by rounding a coordinate). A Layout is a snapshot:
// after set_cuts() (rebalance) build a new Layout and move the fields onto it.
#include "decomposition/decomposition.hpp"
#include "grid/grid_geometry.hpp"

#include <mpi.h>

#include <array>
#include <vector>

namespace pyrobed::grid {

/// A Decomposition whose bins are whole cells of `geom`: along axis d a bin is k_d cells wide,
/// k_d the smallest integer with k_d dx_d >= particle_ghost_range (the last bin takes the
/// remainder), and a block is at least ceil(min_block_cells / k_d) bins wide. So every block is
/// at least as wide as the particle ghost range and holds at least min_block_cells cells per
/// axis, while the cuts can fall on any k_d-th cell face (one-cell steps on the paper grid).
/// Collective over comm only through MPI_Comm_rank/size.
decomposition::Decomposition make_decomposition(const GridGeometry& geom,
                                                std::array<bool, 3> periodic,
                                                double particle_ghost_range, MPI_Comm comm,
                                                int min_block_cells = 3);

class Layout;

/// The gas phase's own layout (docs/design-decisions.md, "The gas on its own blocks"): blocks of
/// near-equal cell counts, cuts on cell faces, every block >= ghost_width + 1 cells wide, found
/// by the particle balancer with one unit of cost per cell. It depends only on the grid and the
/// rank count, not on where the particles are. Collective over comm.
Layout balanced_layout(const GridGeometry& geom, std::array<bool, 3> periodic, MPI_Comm comm,
                       int ghost_width = 2);

/// The blocks balanced_layout() would give `ranks` ranks, without communication (pyrobed
/// check): cut planes as cell indices per axis (dims + 1 each; empty if the grid has fewer
/// bins than ranks) and the max/mean cells per block.
struct BalancedCellCuts {
    std::array<int, 3> dims{0, 0, 0};
    std::array<std::vector<int>, 3> cells;
    double imbalance = 0.0;
};
BalancedCellCuts balanced_cell_cuts(const GridGeometry& geom, std::array<bool, 3> periodic,
                                    int ranks, int ghost_width = 2);

class Layout {
public:
    Layout() = default;
    /// The owned cells of this rank from the decomposition's cuts (cell-aligned decompositions
    /// exactly; others only when every cut bin lies on a cell face, InputError otherwise).
    /// ghost_width >= 1 layers of ghost cells; on axes with a neighbour every block must have
    /// at least ghost_width + 1 cells (InputError otherwise).
    Layout(const GridGeometry& geom, const decomposition::Decomposition& dec, int ghost_width = 2);

    const GridGeometry& geometry() const { return m_geom; }
    const CellBox& owned_cells() const { return m_owned; }
    int ghost_width() const { return m_ghost; }
    const std::array<bool, 3>& periodic() const { return m_periodic; }
    /// Neighbour rank along axis in direction dir (-1 or +1), -1 at a physical wall. May be
    /// this rank itself (periodic axis with one block).
    int neighbor(int axis, int dir) const {
        return m_neighbor[static_cast<std::size_t>(axis)][dir < 0 ? 0 : 1];
    }
    /// Does the owned box touch the physical (non-periodic) domain face at side dir?
    bool at_wall(int axis, int dir) const { return neighbor(axis, dir) < 0; }
    MPI_Comm comm() const { return m_comm; }
    int rank() const { return m_rank; }
    /// Faces normal to axis d owned by this rank (global face indices, [lo, hi)): the low face
    /// of every owned cell, plus face n_d when the block ends at a non-periodic high wall.
    CellBox owned_faces(int d) const;

private:
    GridGeometry m_geom{};
    CellBox m_owned{};
    int m_ghost = 2;
    std::array<bool, 3> m_periodic{};
    std::array<std::array<int, 2>, 3> m_neighbor{};
    MPI_Comm m_comm = MPI_COMM_NULL;
    int m_rank = 0;
};

} // namespace pyrobed::grid
