#include "particles/neighbor_list.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pyrobed::particles {

void NeighborList::build(const ParticleStore& p, double skin, const Vec3& lo, const Vec3& hi,
                         double cell_size) {
    const std::size_t n = p.n_local();
    const auto n_owned = static_cast<std::int32_t>(p.n_owned());
    std::array<int, 3> nc{};
    for (int d = 0; d < 3; ++d)
        nc[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / cell_size)));
    const Vec3 inv{nc[0] / (hi.x - lo.x), nc[1] / (hi.y - lo.y), nc[2] / (hi.z - lo.z)};
    const std::size_t n_cells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
    PYROBED_VERIFY(n_cells < (1u << 31), "too many neighbour cells: " << n_cells);

    auto cell_coord = [&](double v, int d) {
        const int c = static_cast<int>((v - lo[d]) * inv[d]);
        return std::clamp(c, 0, nc[d] - 1);
    };
    m_cell_of.resize(n);
    m_cell_start.assign(n_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& xi = p.x[i];
        const int c =
            (cell_coord(xi.z, 2) * nc[1] + cell_coord(xi.y, 1)) * nc[0] + cell_coord(xi.x, 0);
        m_cell_of[i] = c;
        ++m_cell_start[static_cast<std::size_t>(c) + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c) m_cell_start[c + 1] += m_cell_start[c];
    m_cell_items.resize(n);
    {
        std::vector<std::int32_t> fill(m_cell_start.begin(), m_cell_start.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            m_cell_items[static_cast<std::size_t>(fill[static_cast<std::size_t>(m_cell_of[i])]++)] =
                static_cast<std::int32_t>(i);
    }

    // Half stencil: the 13 cells "after" the home cell in lexicographic (z, y, x) order.
    static constexpr std::array<std::array<int, 3>, 13> half = {{{1, 0, 0},
                                                                 {-1, 1, 0},
                                                                 {0, 1, 0},
                                                                 {1, 1, 0},
                                                                 {-1, -1, 1},
                                                                 {0, -1, 1},
                                                                 {1, -1, 1},
                                                                 {-1, 0, 1},
                                                                 {0, 0, 1},
                                                                 {1, 0, 1},
                                                                 {-1, 1, 1},
                                                                 {0, 1, 1},
                                                                 {1, 1, 1}}};
    first.assign(n + 1, 0);
    nbr.resize(std::max<std::size_t>(nbr.size(), n * 8));
    const double* r = p.radius.data();
    const Vec3* x = p.x.data();
    std::size_t count = 0;
    // candidates are appended without a branch (most are rejected, unpredictably): the slot is
    // written, and the count advances only for a listed pair. Ghost-ghost pairs belong to other
    // ranks.
    auto consider = [&](std::int32_t i, std::int32_t j, bool i_owned) {
        const Vec3 d = x[i] - x[j];
        const double cut = r[i] + r[j] + skin;
        nbr[count] = j;
        count += (dot(d, d) < cut * cut) & (i_owned | (j < n_owned));
    };
    for (std::size_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::int32_t>(ii);
        const bool i_owned = i < n_owned;
        first[ii] = static_cast<std::int32_t>(count);
        const int c = m_cell_of[ii];
        const int cx = c % nc[0], cy = (c / nc[0]) % nc[1], cz = c / (nc[0] * nc[1]);
        // room for every candidate of this row
        std::size_t candidates = 0;
        std::array<std::int32_t, 13> cells{};
        int n_cells_used = 0;
        for (const auto& o : half) {
            const int x2 = cx + o[0], y2 = cy + o[1], z2 = cz + o[2];
            if (x2 < 0 || y2 < 0 || z2 < 0 || x2 >= nc[0] || y2 >= nc[1] || z2 >= nc[2]) continue;
            const auto c2 = (z2 * nc[1] + y2) * nc[0] + x2;
            cells[static_cast<std::size_t>(n_cells_used++)] = c2;
            candidates += static_cast<std::size_t>(m_cell_start[static_cast<std::size_t>(c2) + 1] -
                                                   m_cell_start[static_cast<std::size_t>(c2)]);
        }
        candidates += static_cast<std::size_t>(m_cell_start[static_cast<std::size_t>(c) + 1] -
                                               m_cell_start[static_cast<std::size_t>(c)]);
        if (count + candidates > nbr.size()) nbr.resize(2 * (count + candidates));
        // own cell: j after i in cell storage order
        for (std::int32_t k = m_cell_start[static_cast<std::size_t>(c)];
             k < m_cell_start[static_cast<std::size_t>(c) + 1]; ++k) {
            const std::int32_t j = m_cell_items[static_cast<std::size_t>(k)];
            if (j > i) consider(i, j, i_owned);
        }
        for (int q = 0; q < n_cells_used; ++q) {
            const auto c2 = static_cast<std::size_t>(cells[static_cast<std::size_t>(q)]);
            for (std::int32_t k = m_cell_start[c2]; k < m_cell_start[c2 + 1]; ++k)
                consider(i, m_cell_items[static_cast<std::size_t>(k)], i_owned);
        }
    }
    nbr.resize(count);
    first[n] = static_cast<std::int32_t>(nbr.size());
    home.resize(nbr.size());
    for (std::size_t ii = 0; ii < n; ++ii)
        std::fill(home.begin() + first[ii], home.begin() + first[ii + 1],
                  static_cast<std::int32_t>(ii));
}

} // namespace pyrobed::particles
