#include "decomposition/decomposition.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>

namespace pyrobed::decomposition {

Decomposition::Decomposition(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic,
                             double bin_width, MPI_Comm comm)
    : m_lo(lo)
    , m_hi(hi)
    , m_periodic(periodic)
    , m_comm(comm) {
    for (int d = 0; d < 3; ++d)
        m_bins[static_cast<std::size_t>(d)] =
            std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / bin_width)));
    init_comm();
}

Decomposition::Decomposition(const Vec3& lo, const Vec3& hi, std::array<bool, 3> periodic,
                             std::array<int, 3> cells, std::array<int, 3> cells_per_bin,
                             MPI_Comm comm, std::array<int, 3> min_bins)
    : m_lo(lo)
    , m_hi(hi)
    , m_periodic(periodic)
    , m_cells(cells)
    , m_cells_per_bin(cells_per_bin)
    , m_min_bins(min_bins)
    , m_comm(comm) {
    for (std::size_t d = 0; d < 3; ++d) {
        PYROBED_VERIFY(cells[d] >= 1 && cells_per_bin[d] >= 1,
                       "cell-aligned decomposition needs >= 1 cell and >= 1 cell per bin");
        m_bins[d] = std::max(1, cells[d] / cells_per_bin[d]);
    }
    init_comm();
}

void Decomposition::init_comm() {
    MPI_Comm_rank(m_comm, &m_rank);
    MPI_Comm_size(m_comm, &m_size);
    if (m_size == 1) {
        BalancedCuts c; // one block; with more ranks set_cuts(plan(...)) comes first
        for (int d = 0; d < 3; ++d)
            c.cut_bins[static_cast<std::size_t>(d)] = {0, m_bins[static_cast<std::size_t>(d)]};
        set_cuts(c);
    }
}

int Decomposition::bin_cell(int axis, int b) const {
    const auto a = static_cast<std::size_t>(axis);
    PYROBED_VERIFY(cell_aligned(), "bin_cell() of a decomposition without a cell grid");
    return b >= m_bins[a] ? m_cells[a] : b * m_cells_per_bin[a];
}

std::vector<int> Decomposition::cut_cells(int axis) const {
    std::vector<int> c;
    for (int b : m_balanced.cut_bins[static_cast<std::size_t>(axis)])
        c.push_back(bin_cell(axis, b));
    return c;
}

int Decomposition::bin_of(int axis, double x) const {
    const auto a = static_cast<std::size_t>(axis);
    if (cell_aligned()) {
        const int cell = static_cast<int>(
            std::floor((x - m_lo[axis]) / ((m_hi[axis] - m_lo[axis]) / m_cells[a])));
        return std::clamp(cell / std::max(1, m_cells_per_bin[a]), 0, m_bins[a] - 1);
    }
    const double f = (x - m_lo[axis]) / (m_hi[axis] - m_lo[axis]);
    return std::clamp(static_cast<int>(f * m_bins[a]), 0, m_bins[a] - 1);
}

CostHistogram Decomposition::histogram(const std::vector<Vec3>& x, std::size_t n, bool reduce,
                                       const std::vector<double>* weights) const {
    CostHistogram h;
    h.bins = m_bins;
    h.cost.assign(static_cast<std::size_t>(m_bins[0]) * m_bins[1] * m_bins[2], 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        std::array<int, 3> b{};
        for (int d = 0; d < 3; ++d) b[static_cast<std::size_t>(d)] = bin_of(d, x[i][d]);
        h.cost[static_cast<std::size_t>((b[2] * m_bins[1] + b[1]) * m_bins[0] + b[0])] +=
            weights ? (*weights)[i] : 1.0;
    }
    if (reduce)
        MPI_Allreduce(MPI_IN_PLACE, h.cost.data(), static_cast<int>(h.cost.size()), MPI_DOUBLE,
                      MPI_SUM, m_comm);
    return h;
}

BalancedCuts Decomposition::plan(const CostHistogram& h, std::array<int, 3> fixed_dims) const {
    return balance(h, m_size, fixed_dims, {m_hi.x - m_lo.x, m_hi.y - m_lo.y, m_hi.z - m_lo.z},
                   m_min_bins);
}

void Decomposition::set_cuts(const BalancedCuts& c) {
    m_balanced = c;
    for (int d = 0; d < 3; ++d) {
        const auto& cb = c.cut_bins[static_cast<std::size_t>(d)];
        m_dims[static_cast<std::size_t>(d)] = static_cast<int>(cb.size()) - 1;
        auto& cut = m_cuts[static_cast<std::size_t>(d)];
        cut.resize(cb.size());
        for (std::size_t k = 0; k < cb.size(); ++k)
            cut[k] =
                cell_aligned()
                    // the cell face as grid::GridGeometry::face computes it
                    ? m_lo[d] + bin_cell(d, cb[k]) *
                                    ((m_hi[d] - m_lo[d]) / m_cells[static_cast<std::size_t>(d)])
                    : m_lo[d] + (m_hi[d] - m_lo[d]) * cb[k] / m_bins[static_cast<std::size_t>(d)];
        cut.front() = m_lo[d];
        cut.back() = m_hi[d];
    }
    PYROBED_VERIFY(m_dims[0] * m_dims[1] * m_dims[2] == m_size,
                   "decomposition does not match the rank count");
    const int r = m_rank;
    m_coords = {r % m_dims[0], (r / m_dims[0]) % m_dims[1], r / (m_dims[0] * m_dims[1])};
    for (int d = 0; d < 3; ++d) {
        m_block_lo[d] = m_cuts[static_cast<std::size_t>(d)]
                              [static_cast<std::size_t>(m_coords[static_cast<std::size_t>(d)])];
        m_block_hi[d] = m_cuts[static_cast<std::size_t>(d)]
                              [static_cast<std::size_t>(m_coords[static_cast<std::size_t>(d)] + 1)];
    }
    m_imbalance = c.imbalance;
}

int Decomposition::block_rank(std::array<int, 3> c) const {
    return (c[2] * m_dims[1] + c[1]) * m_dims[0] + c[0];
}

int Decomposition::owner(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) {
        const auto& cut = m_cuts[static_cast<std::size_t>(d)];
        const int k = static_cast<int>(std::upper_bound(cut.begin() + 1, cut.end() - 1, x[d]) -
                                       (cut.begin() + 1));
        c[static_cast<std::size_t>(d)] = k;
    }
    return block_rank(c);
}

Vec3 Decomposition::wrap(const Vec3& x) const {
    Vec3 y = x;
    for (int d = 0; d < 3; ++d) {
        if (!m_periodic[static_cast<std::size_t>(d)]) continue;
        const double L = m_hi[d] - m_lo[d];
        if (y[d] < m_lo[d]) y[d] += L * std::ceil((m_lo[d] - y[d]) / L);
        if (y[d] >= m_hi[d]) y[d] -= L * std::floor((y[d] - m_lo[d]) / L);
        if (y[d] >= m_hi[d] || y[d] < m_lo[d]) y[d] = m_lo[d]; // round-off at the face
    }
    return y;
}

int Decomposition::neighbor(int axis, int dir) const {
    std::array<int, 3> c = m_coords;
    auto& k = c[static_cast<std::size_t>(axis)];
    k += dir;
    const int n = m_dims[static_cast<std::size_t>(axis)];
    if (k < 0 || k >= n) {
        if (!m_periodic[static_cast<std::size_t>(axis)]) return -1;
        k = (k + n) % n;
    }
    return block_rank(c);
}

} // namespace pyrobed::decomposition
