#pragma once
// Two contacts at once: the spring-dashpot law of spring_dashpot.hpp on 2-lane double vectors
// (GCC/Clang vector extensions: one SSE2 or NEON register per quantity). The pair loop feeds
// it the touching pairs of one neighbour-list row two by two (contact_forces.cpp).
//
// Why: the scalar law is one long dependency chain (two square roots and up to three divisions)
// with data-dependent branches; two independent lanes halve the arithmetic instructions and the
// branches become selects. Every lane runs the same operations, so the two ranks that hold a
// cross-rank pair still compute (i, j) and (j, i) as exact negations of each other.
#include "base/vec3.hpp"
#include "contact/spring_dashpot.hpp"

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pyrobed::contact::lanes {

using D = double __attribute__((vector_size(16)));
using Mask = decltype(D{} < D{});

inline D splat(double a) {
    return D{a, a};
}
inline D sqrt(D a) {
#if defined(__SSE2__)
    return _mm_sqrt_pd(a);
#else
    return D{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}
inline bool any(Mask m) {
    return (m[0] | m[1]) != 0;
}
inline D select(Mask m, D a, D b) {
    return m ? a : b;
}

struct V3 {
    D x, y, z;
};

inline V3 splat(const Vec3& a) {
    return {splat(a.x), splat(a.y), splat(a.z)};
}
/// {p[a], p[b]} as one 2-lane vector per component.
inline V3 gather(const Vec3* p, std::int32_t a, std::int32_t b) {
    return {D{p[a].x, p[b].x}, D{p[a].y, p[b].y}, D{p[a].z, p[b].z}};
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
inline Coefficients gather(const LawCoefficients& a, const LawCoefficients& b) {
    return {D{a.kn, b.kn}, D{a.kt, b.kt}, D{a.cn, b.cn},
            D{a.ct, b.ct}, D{a.mu, b.mu}, D{a.inv_kt, b.inv_kt}};
}

struct Result {
    V3 force;      // on i (j receives -force)
    V3 n_cross_ft; // n × f_t
    D overlap;
};

/// spring_dashpot() on two touching contacts (d2 < rsum² in both lanes). xi is updated in place.
inline Result spring_dashpot(const Coefficients& c, const V3& d, D d2, D rsum, const V3& vr,
                             const V3& wr, D sqm, double dt, V3& xi) {
    // rotate the spring into the tangent plane keeping its length (see spring_dashpot.hpp)
    const D mag0 = dot(xi, xi);
    const D along = dot(xi, d);
    xi = xi - (along / d2) * d;
    const D mag1 = dot(xi, xi);
    const Mask rotated = (along * along > 1e-14 * mag0 * d2) & (mag1 > 0);
    if (any(rotated)) {
        const D e = mag0 / select(rotated, mag1, splat(1.0)) - 1.0;
        const Mask series = e < 1e-5;
        D scale = 1.0 + e * (0.5 - 0.125 * e);
        if (any(~series & rotated)) scale = select(series, scale, sqrt(1.0 + e));
        xi = select(rotated, scale * xi, xi);
    }

    const D dist = sqrt(d2);
    const D overlap = rsum - dist;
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
    if (any(sliding)) {
        // gross sliding: cap f_t at μ|f_n| and reset the spring to match it
        const D scale = fmax / sqrt(select(sliding, ft2, splat(1.0)));
        const V3 capped = scale * ft;
        xi = select(sliding, -c.inv_kt * (capped + eta_t * vtr), xi);
        ft = select(sliding, capped, ft);
    }
    return {fn * n + ft, cross(n, ft), overlap};
}

} // namespace pyrobed::contact::lanes
