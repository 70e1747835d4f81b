#pragma once
// W contacts at once: the spring-dashpot law of spring_dashpot.hpp on W-lane double vectors
// (GCC/Clang vector extensions; W = 2 fills one SSE2 or NEON register per quantity). The pair loop
// feeds it the touching pairs of the whole list two by two (contact_forces.cpp).
//
// Why: the scalar law is one long dependency chain (two square roots and up to three divisions)
// with data-dependent branches; two independent lanes halve the arithmetic instructions and the
// branches become selects. Every lane runs the same operations, so the two ranks that hold a
// cross-rank pair still compute (i, j) and (j, i) as exact negations of each other (tested in
// tests/dem/test_pair_forces.cpp). W = 4 (-DPYROBED_CONTACT_LANES=4) is for machines with
// full-width AVX2 units; on Zen 1 it was 15 % slower, and the tests assume W = 2.
#include "base/vec3.hpp"
#include "contact/spring_dashpot.hpp"

#include <cmath>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace pyrobed::contact::lanes {

#ifndef PYROBED_CONTACT_LANES
#define PYROBED_CONTACT_LANES 2
#endif
inline constexpr int W = PYROBED_CONTACT_LANES; // contacts per vector
using D = double __attribute__((vector_size(8 * W)));
using Mask = decltype(D{} < D{});

/// {f(0), ..., f(W-1)}
template <class F> inline D make(F f) {
    D r{};
    for (int l = 0; l < W; ++l) r[l] = f(l);
    return r;
}
inline D splat(double a) {
    return make([a](int) { return a; }); // not D{} + a: 0 + a is not a for a = -0
}
inline D sqrt(D a) {
#if PYROBED_CONTACT_LANES == 4 && defined(__AVX__)
    return _mm256_sqrt_pd(a);
#elif PYROBED_CONTACT_LANES == 2 && defined(__SSE2__)
    return _mm_sqrt_pd(a);
#else
    return make([&](int l) { return std::sqrt(a[l]); });
#endif
}
inline bool any(Mask m) {
#if PYROBED_CONTACT_LANES == 4 && defined(__AVX__)
    return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;
#elif PYROBED_CONTACT_LANES == 2 && defined(__SSE2__)
    return _mm_movemask_pd(reinterpret_cast<__m128d>(m)) != 0;
#else
    bool r = false;
    for (int l = 0; l < W; ++l) r |= m[l] != 0;
    return r;
#endif
}
inline D select(Mask m, D a, D b) {
    return m ? a : b;
}

struct V3 {
    D x, y, z;
};

/// {p[idx[0]], ..., p[idx[W-1]]} as one vector per component.
inline V3 gather(const Vec3* p, const std::int32_t* idx) {
    return {make([&](int l) { return p[idx[l]].x; }), make([&](int l) { return p[idx[l]].y; }),
            make([&](int l) { return p[idx[l]].z; })};
}
inline D gather(const double* p, const std::int32_t* idx) {
    return make([&](int l) { return p[idx[l]]; });
}
inline Vec3 lane(const V3& a, int l) {
    return {a.x[l], a.y[l], a.z[l]};
}
inline V3 operator+(const V3& a, const V3& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline V3 operator-(const V3& a, const V3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V3 operator-(const V3& a) {
    return {-a.x, -a.y, -a.z};
}
inline V3 operator*(D s, const V3& a) {
    return {s * a.x, s * a.y, s * a.z};
}
inline D dot(const V3& a, const V3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V3 select(Mask m, const V3& a, const V3& b) {
    return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

/// LawCoefficients, one per lane.
struct Coefficients {
    D kn, kt, cn, ct, mu, inv_kt;
};
inline Coefficients splat(const LawCoefficients& c) {
    return {splat(c.kn), splat(c.kt), splat(c.cn), splat(c.ct), splat(c.mu), splat(c.inv_kt)};
}
/// law(l) for every lane l.
template <class F> inline Coefficients gather(F law) {
    return {make([&](int l) { return law(l).kn; }), make([&](int l) { return law(l).kt; }),
            make([&](int l) { return law(l).cn; }), make([&](int l) { return law(l).ct; }),
            make([&](int l) { return law(l).mu; }), make([&](int l) { return law(l).inv_kt; })};
}

/// pair_law() in every lane whose m_eff is below the law's m_limit (law(l): lane l's
/// coefficients); the other lanes keep theirs bit for bit. The same operations as the scalar
/// pair_law(), so the lanes agree with it exactly.
template <class F> inline void limit_collision_time(Coefficients& c, D meff, D sqm, F law) {
    const Mask light = meff < make([&](int l) { return law(l).m_limit; });
    if (!any(light)) return;
    const D kn = meff * make([&](int l) { return law(l).k_per_mass; });
    const D cn = sqm * make([&](int l) { return law(l).cn_per_sqm; });
    const D kt = make([&](int l) { return law(l).kt_ratio; }) * kn;
    const D ct = make([&](int l) { return law(l).ct_ratio; }) * cn;
    const D inv_kt = make([&](int l) { return kt[l] > 0 ? 1.0 / kt[l] : 0.0; });
    c.kn = select(light, kn, c.kn);
    c.cn = select(light, cn, c.cn);
    c.kt = select(light, kt, c.kt);
    c.ct = select(light, ct, c.ct);
    c.inv_kt = select(light, inv_kt, c.inv_kt);
}

struct Result {
    V3 force;      // on i (j receives -force)
    V3 n_cross_ft; // n × f_t
};

/// spring_dashpot() on W touching contacts: d2 = |d|², dist = |d| > 0, overlap > 0 per lane. xi is
/// updated in place.
inline Result spring_dashpot(const Coefficients& c, const V3& d, D d2, D dist, D overlap,
                             const V3& vr, const V3& wr, D sqm, double dt, V3& xi) {
    // rotate the spring into the tangent plane keeping its length (see spring_dashpot.hpp)
    const D mag0 = dot(xi, xi);
    const D along = dot(xi, d);
    xi = xi - (along / d2) * d;
    const D mag1 = dot(xi, xi);
    const Mask rotated = (along * along > 1e-14 * mag0 * d2) & (mag1 > 0);
    const D e = mag0 / select(rotated, mag1, splat(1.0)) - 1.0;
    const Mask series = e < 1e-5;
    D scale = select(rotated, 1.0 + e * (0.5 - 0.125 * e), splat(1.0));
    if (any(~series & rotated)) scale = select(series, scale, sqrt(1.0 + e)); // rare
    xi = scale * xi; // (x 1.0 is exact where nothing rotated)

    const D inv = 1.0 / dist;
    const V3 n = inv * d;
    const D vnn = dot(vr, n);
    const V3 vt = vr - vnn * n;
    const V3 vtr = vt - cross(wr, n);
    const D fn = c.kn * overlap - c.cn * sqm * vnn;
    xi = xi + splat(dt) * vtr;

    const D eta_t = c.ct * sqm;
    V3 ft = -(c.kt * xi + eta_t * vtr);
    const D ft2 = dot(ft, ft);
    const D fmax = c.mu * select(fn < 0, -fn, fn);
    const Mask sliding = ft2 > fmax * fmax;
    // gross sliding: cap f_t at μ|f_n| and reset the spring to match it (computed in every
    // lane and selected: a branch on it mispredicts)
    const D cap = select(sliding, fmax / sqrt(select(sliding, ft2, splat(1.0))), splat(1.0));
    ft = cap * ft;
    xi = select(sliding, -c.inv_kt * (ft + eta_t * vtr), xi);
    return {fn * n + ft, cross(n, ft)};
}

} // namespace pyrobed::contact::lanes
