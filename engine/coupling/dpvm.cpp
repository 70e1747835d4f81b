#include "coupling/dpvm.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#if defined(__SSE2__)
#include <immintrin.h>
#endif
#include <sstream>

namespace pyrobed::coupling {

namespace {

constexpr const char* axis_name(int d) {
    return d == 0 ? "x" : (d == 1 ? "y" : "z");
}

int wrap(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

/// min(max(v, 0), 1) without a branch: whether a sphere crosses a face is a coin toss for the
/// branch predictor (the branchy std::clamp cost ~30 ns per particle in splits()).
inline double clamp01(double v) {
#if defined(__SSE2__)
    const __m128d r = _mm_max_sd(_mm_min_sd(_mm_set_sd(v), _mm_set_sd(1.0)), _mm_setzero_pd());
    return _mm_cvtsd_f64(r);
#else
    return std::clamp(v, 0.0, 1.0);
#endif
}

/// split()'s precondition failed (out of line: the check is in the particle loop).
[[noreturn, gnu::cold, gnu::noinline]] void fail_split(int d, double r, double dx) {
    PYROBED_VERIFY(r > 0.0 && 2.0 * r <= dx, "DPVM: particle diameter "
                                                 << 2.0 * r << " m exceeds the cell size " << dx
                                                 << " m along " << axis_name(d)
                                                 << " (check_cell_size() should have "
                                                    "rejected it)");
    std::abort();
}

} // namespace

DpvmMapper::DpvmMapper(const grid::GridGeometry& geometry, std::array<bool, 3> periodic)
    : m_geometry(geometry)
    , m_periodic(periodic) {
    for (int d = 0; d < 3; ++d) {
        const auto u = static_cast<std::size_t>(d);
        PYROBED_VERIFY(geometry.n[u] >= 1 && geometry.hi[d] > geometry.lo[d],
                       "DPVM: grid axis " << axis_name(d) << " has " << geometry.n[u]
                                          << " cells over [" << geometry.lo[d] << ", "
                                          << geometry.hi[d] << "] m");
        m_dx[u] = geometry.spacing(d);
        m_inv_dx[u] = 1.0 / m_dx[u];
    }
}

inline DpvmMapper::Cut DpvmMapper::cut(int d, double x, double r, double inv_r) const {
    const auto u = static_cast<std::size_t>(d);
    const int n = m_geometry.n[u];
    if (!(r > 0.0 && 2.0 * r <= m_dx[u])) [[unlikely]]
        fail_split(d, r, m_dx[u]);
    if (n == 1) return {0, 0, 0.0}; // one cell: the whole sphere (cell 0, f = 1)
    const int i = static_cast<int>(std::floor((x - m_geometry.lo[d]) * m_inv_dx[u]));
    if (!m_periodic[u] && (i < 0 || i >= n)) [[unlikely]] {
        // centre outside a wall: everything in the boundary cell
        const int wall = i < 0 ? 0 : n - 1;
        return {wall, wall, 0.0};
    }
    // The nearer face of the centre's cell: the sphere crosses it when the distance to it, as
    // a fraction t of r clamped to [0, 1], is below 1 (rounding in floor() may put x a hair
    // outside its cell; the clamp keeps f[0] >= 1/2). cap_fraction(1) == 0 exactly, so "no
    // crossing" is a zero cap; everything below is selects, no data-dependent branch.
    const double to_lo = x - (m_geometry.lo[d] + i * m_dx[u]); // face(d, i), face(d, i + 1)
    const double to_hi = (m_geometry.lo[d] + (i + 1) * m_dx[u]) - x;
    const int upper = to_hi <= to_lo;
    const double cap = cap_fraction(clamp01(std::min(to_lo, to_hi) * inv_r));
    const int neighbour = i - 1 + 2 * upper;
    if (m_periodic[u]) return {wrap(i, n), wrap(neighbour, n), cap};
    // the cap beyond a wall stays in the boundary cell (products with 0 or 1 are exact)
    const int inside = neighbour >= 0 && neighbour < n;
    const double kept = cap * inside;
    return {i, i + (neighbour - i) * (kept > 0.0), kept};
}

inline AxisSplit DpvmMapper::split_inline(int d, double x, double r) const {
    const Cut c = cut(d, x, r, 1.0 / r);
    AxisSplit s;
    s.cell[0] = c.centre;
    if (c.cap > 0.0) {
        s.cell[1] = c.neighbour;
        s.f[1] = c.cap;
        s.f[0] = 1.0 - c.cap;
        s.count = 2;
    }
    return s;
}

AxisSplit DpvmMapper::split(int d, double x, double r) const {
    return split_inline(d, x, r);
}

DpvmSplits DpvmMapper::splits(const Vec3& x, double r) const {
    const double inv_r = 1.0 / r; // the same reciprocal as split()'s
    const Cut c[3] = {cut(0, x.x, r, inv_r), cut(1, x.y, r, inv_r), cut(2, x.z, r, inv_r)};
    DpvmSplits s;
    for (std::size_t d = 0; d < 3; ++d) {
        s.cell[0][d] = c[d].centre;
        s.cell[1][d] = c[d].neighbour; // the centre's cell when there is no neighbour
        s.cap[d] = c[d].cap;           // then 0, and f[0] == 1 - 0 == 1 as in the split
    }
    return s;
}

void DpvmMapper::splits(std::span<const Vec3> x, std::span<const double> r,
                        std::span<DpvmSplits> out) const {
    PYROBED_VERIFY(x.size() >= out.size() && r.size() >= out.size(),
                   "DPVM: " << out.size() << " stencils from " << x.size() << " positions and "
                            << r.size() << " radii");
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = splits(x[i], r[i]);
}

DpvmStencil DpvmMapper::stencil(const Vec3& x, double r) const {
    const AxisSplit sx = split_inline(0, x.x, r);
    const AxisSplit sy = split_inline(1, x.y, r);
    const AxisSplit sz = split_inline(2, x.z, r);
    DpvmStencil st;
    // neighbours first, the centre's cell (a = b = c = 0) last
    double sum = 0.0;
    for (int c = sz.count - 1; c >= 0; --c) {
        for (int b = sy.count - 1; b >= 0; --b) {
            const double fyz =
                sy.f[static_cast<std::size_t>(b)] * sz.f[static_cast<std::size_t>(c)];
            for (int a = sx.count - 1; a >= 0; --a) {
                const auto k = static_cast<std::size_t>(st.count++);
                st.cell[k] = {sx.cell[static_cast<std::size_t>(a)],
                              sy.cell[static_cast<std::size_t>(b)],
                              sz.cell[static_cast<std::size_t>(c)]};
                st.weight[k] = sx.f[static_cast<std::size_t>(a)] * fyz;
                if (a + b + c > 0) sum += st.weight[k];
            }
        }
    }
    // the remainder to the centre's cell: the stencil sums to exactly 1 in its order
    st.weight[static_cast<std::size_t>(st.count - 1)] = 1.0 - sum;
    return st;
}

CellSizeCheck check_cell_size(const grid::GridGeometry& geometry, double d_max) {
    if (!(d_max > 0.0) || !std::isfinite(d_max)) {
        std::ostringstream os;
        os << "cell size check: the largest particle diameter must be a positive finite length, "
              "got "
           << d_max << " m";
        throw InputError(os.str());
    }
    CellSizeCheck c;
    c.d_max = d_max;
    double worst = 0.0;
    for (int d = 0; d < 3; ++d) {
        const double h = geometry.spacing(d);
        if (d == 0 || h < worst) {
            worst = h;
            c.axis = d;
        }
    }
    c.cell_size = worst;
    const double ratio = worst / d_max;
    const int d = c.axis;
    const double length = geometry.hi[d] - geometry.lo[d];
    const int n = geometry.n[static_cast<std::size_t>(d)];
    std::ostringstream os;
    os.precision(4);
    if (ratio < 1.0) {
        c.status = CellSizeStatus::error;
        os << "grid cell size " << worst * 1e3 << " mm along " << axis_name(d)
           << " is smaller than the largest particle diameter " << d_max * 1e3 << " mm (ratio "
           << ratio << "; " << n << " cells over " << length * 1e3
           << " mm): the DPVM mapping needs cells of at least one particle diameter; use at most "
           << static_cast<long long>(std::floor(length / d_max + 1e-9)) << " cells along "
           << axis_name(d);
    } else if (ratio < cell_size_warning_ratio) {
        c.status = CellSizeStatus::warning;
        os << "grid cell size " << worst * 1e3 << " mm along " << axis_name(d) << " is only "
           << ratio << " times the largest particle diameter " << d_max * 1e3 << " mm (below "
           << cell_size_warning_ratio << "): the solid fraction will be noisy; at most "
           << static_cast<long long>(std::floor(length / (cell_size_warning_ratio * d_max) + 1e-9))
           << " cells along " << axis_name(d) << " avoid this warning";
    }
    c.message = os.str();
    return c;
}

CellSizeCheck require_cell_size(const grid::GridGeometry& geometry, double d_max) {
    CellSizeCheck c = check_cell_size(geometry, d_max);
    if (c.status == CellSizeStatus::error) throw InputError(c.message);
    return c;
}

} // namespace pyrobed::coupling
