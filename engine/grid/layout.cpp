#include "grid/layout.hpp"

#include "base/error.hpp"

#include <cmath>
#include <sstream>

namespace pyrobed::grid {

decomposition::Decomposition make_decomposition(const GridGeometry& geom,
                                                std::array<bool, 3> periodic,
                                                double particle_ghost_range, MPI_Comm comm,
                                                int min_block_cells) {
    std::array<int, 3> k{}, min_bins{};
    for (int d = 0; d < 3; ++d) {
        const double dx = geom.spacing(d);
        int kd = std::max(1, static_cast<int>(std::ceil(particle_ghost_range / dx)));
        while (kd > 1 && (kd - 1) * dx >= particle_ghost_range) --kd; // smallest k, k dx >= range
        while (kd * dx < particle_ghost_range) ++kd;
        k[static_cast<std::size_t>(d)] = kd;
        min_bins[static_cast<std::size_t>(d)] = (min_block_cells + kd - 1) / kd;
    }
    return decomposition::Decomposition(geom.lo, geom.hi, periodic, geom.n, k, comm, min_bins);
}

namespace {
/// One unit of cost per cell, on bins of ghost_width + 1 cells.
decomposition::CostHistogram cell_histogram(const decomposition::Decomposition& dec) {
    decomposition::CostHistogram h;
    h.bins = dec.bins();
    h.cost.resize(static_cast<std::size_t>(h.bins[0]) * h.bins[1] * h.bins[2]);
    auto width = [&](int d, int b) { return dec.bin_cell(d, b + 1) - dec.bin_cell(d, b); };
    for (int z = 0; z < h.bins[2]; ++z)
        for (int y = 0; y < h.bins[1]; ++y)
            for (int x = 0; x < h.bins[0]; ++x)
                h.cost[static_cast<std::size_t>((z * h.bins[1] + y) * h.bins[0] + x)] =
                    static_cast<double>(width(0, x)) * width(1, y) * width(2, z);
    return h;
}
decomposition::Decomposition cell_bins(const GridGeometry& geom, std::array<bool, 3> periodic,
                                       MPI_Comm comm, int ghost_width) {
    const int k = ghost_width + 1;
    return decomposition::Decomposition(geom.lo, geom.hi, periodic, geom.n, {k, k, k}, comm);
}
} // namespace

Layout balanced_layout(const GridGeometry& geom, std::array<bool, 3> periodic, MPI_Comm comm,
                       int ghost_width) {
    decomposition::Decomposition dec = cell_bins(geom, periodic, comm, ghost_width);
    if (dec.size() > 1) dec.set_cuts(dec.plan(cell_histogram(dec), {0, 0, 0}));
    return Layout(geom, dec, ghost_width);
}

BalancedCellCuts balanced_cell_cuts(const GridGeometry& geom, std::array<bool, 3> periodic,
                                    int ranks, int ghost_width) {
    const decomposition::Decomposition dec = cell_bins(geom, periodic, MPI_COMM_SELF, ghost_width);
    const auto h = cell_histogram(dec);
    BalancedCellCuts out;
    if (h.bins[0] * h.bins[1] * h.bins[2] < ranks) return out; // no layout (cuts empty)
    const auto bc = decomposition::balance(
        h, ranks, {0, 0, 0}, {geom.hi.x - geom.lo.x, geom.hi.y - geom.lo.y, geom.hi.z - geom.lo.z});
    out.dims = bc.dims;
    out.imbalance = bc.imbalance;
    for (int d = 0; d < 3; ++d)
        for (int b : bc.cut_bins[static_cast<std::size_t>(d)])
            out.cells[static_cast<std::size_t>(d)].push_back(dec.bin_cell(d, b));
    return out;
}

Layout::Layout(const GridGeometry& geom, const decomposition::Decomposition& dec, int ghost_width)
    : m_geom(geom)
    , m_ghost(ghost_width)
    , m_periodic(dec.periodic())
    , m_comm(dec.comm())
    , m_rank(dec.rank()) {
    if (ghost_width < 1)
        throw InputError("grid: ghost width " + std::to_string(ghost_width) + " must be >= 1");
    for (int d = 0; d < 3; ++d) {
        const auto a = static_cast<std::size_t>(d);
        const int n = geom.n[a];
        const int c = dec.coords()[a];
        const auto& cut_bins = dec.balanced_cuts().cut_bins[a];
        PYROBED_VERIFY(static_cast<int>(cut_bins.size()) == dec.dims()[a] + 1,
                       "decomposition has no cuts set");
        auto to_cell = [&](int b) {
            if (dec.cell_aligned()) {
                PYROBED_VERIFY(dec.cells()[a] == n, "decomposition built on another cell grid");
                return dec.bin_cell(d, b);
            }
            const long long num = static_cast<long long>(b) * n;
            const int nb = dec.bins()[a];
            if (num % nb != 0) {
                std::ostringstream os;
                os << "grid: the cut plane at bin " << b << " of " << nb << " along axis " << d
                   << " does not lie on a face of the " << n
                   << " cells; build the decomposition with grid::make_decomposition";
                throw InputError(os.str());
            }
            return static_cast<int>(num / nb);
        };
        m_owned.lo[a] = to_cell(cut_bins[static_cast<std::size_t>(c)]);
        m_owned.hi[a] = to_cell(cut_bins[static_cast<std::size_t>(c + 1)]);
        m_neighbor[a] = {dec.neighbor(d, -1), dec.neighbor(d, +1)};
        const bool has_neighbor = m_neighbor[a][0] >= 0 || m_neighbor[a][1] >= 0;
        if (has_neighbor && m_owned.extent(d) < ghost_width + 1) {
            std::ostringstream os;
            os << "grid: rank " << m_rank << " owns " << m_owned.extent(d) << " cell(s) along axis "
               << d << ", fewer than ghost width + 1 = " << ghost_width + 1
               << "; use fewer ranks or a finer grid";
            throw InputError(os.str());
        }
    }
}

CellBox Layout::owned_faces(int d) const {
    CellBox b = m_owned;
    if (at_wall(d, +1)) b.hi[static_cast<std::size_t>(d)] += 1;
    return b;
}

} // namespace pyrobed::grid
