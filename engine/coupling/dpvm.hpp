#pragma once
// DPVM, the divided particle volume method (PHYSICS.md §3.3; Hu et al. 2019, eq. 5-8): each
// sphere's volume is divided among the grid cells it overlaps, and the same weights deposit
// particle quantities to the grid and interpolate gas fields to the particle.
//
// Geometry. On a Cartesian grid whose cells are at least one particle diameter wide along every
// axis, a sphere crosses at most one face per axis, so it overlaps at most 2 cells per axis and
// 8 in all. Along axis d the part of the sphere beyond a face at distance s from its centre is
// the spherical cap of height h = r - s, whose volume fraction is
//     f = h^2 (3r - h) / (4 r^3)            (cap volume pi h^2 (3r - h)/3 over 4/3 pi r^3)
//       = (1 - t)^2 (2 + t) / 4,  t = s/r.
// The weight of cell (i, j, k) is W = f_x(i) f_y(j) f_z(k) (PHYSICS.md, the paper). It is the
// exact overlap fraction when one axis cuts the sphere; where faces of two or three axes cut it,
// the corner pieces are approximated by the product, and the sum stays Π_d (Σ f_d) = 1, so the
// mapping conserves particle volume whatever the cut.
//
// Sum of the weights. Per axis the neighbour gets f_n = cap (<= 1/2) and the centre's cell
// f_c = 1 - cap, so f_n + f_c == 1 exactly in floating point (|fl(1 - a) - (1 - a)| <= 2^-54 for
// a <= 1/2, and 1 + e rounds to 1 for |e| <= 2^-54). In 3D each product carries <= 2 roundings,
// so the unadjusted sum is within 9 u (u = 2^-53, about 1.0e-15) of 1. The stencil stores the
// centre's cell (weight >= 1/8) last with W_last = 1 - (sum of the others in stencil order), so
// summing a stencil in its order gives exactly 1.0 (same argument, the others sum to <= 7/8).
//
// Boundaries. Periodic axes wrap cell indices into [0, n_d) (positions may lie outside the box
// between neighbour-list rebuilds; they are wrapped too). Wall axes: the part of a sphere
// beyond the domain face (a particle pressing into the wall, or a centre outside the box) stays
// in the boundary cell, f = 1 there along that axis, so the deposited volume always equals the
// particle volume. An axis with one cell takes the whole sphere (f = 1).
#include "base/vec3.hpp"
#include "grid/grid_geometry.hpp"

#include <array>
#include <span>
#include <string>

namespace pyrobed::coupling {

using grid::Index3;

/// Volume fraction of a sphere beyond a plane at signed distance s = t r from its centre
/// (t in [-1, 1]): f(1) = 0 (tangent), f(0) = 1/2, f(-1) = 1.
constexpr double cap_fraction(double t) {
    return 0.25 * (1.0 - t) * (1.0 - t) * (2.0 + t);
}

/// The split of a sphere along one axis: cell[0] holds the centre (f[0] >= 1/2), cell[1] the
/// neighbour across the nearest face if the sphere crosses it (count 2). f[0] + f[1] == 1.
struct AxisSplit {
    std::array<int, 2> cell{0, 0};
    std::array<double, 2> f{1.0, 0.0};
    int count = 1;
};

/// Up to 8 (global cell index, weight) pairs, no allocation. Cells are wrapped into [0, n_d) on
/// periodic axes; the centre's cell is last; weights summed in stencil order give exactly 1.
struct DpvmStencil {
    static constexpr int max_cells = 8;
    std::array<Index3, max_cells> cell{};
    std::array<double, max_cells> weight{};
    int count = 0;
};

/// The compact stencil the coupling keeps per particle (48 bytes against DpvmStencil's 168):
/// per axis the centre's cell, the neighbour's (the centre's again if none) and the
/// neighbour's fraction (0 if none). expand_weights() gives the eight weights of the cells
/// (cell[a][0], cell[b][1], cell[c][2]) for (a, b, c) in stencil_order; the entries with a
/// missing neighbour have weight 0, the others are DpvmStencil's weights bit for bit, in its
/// order, so a sum over the eight equals the sum over the stencil exactly.
struct DpvmSplits {
    std::array<std::array<int, 3>, 2>
        cell{};                  // cell[0][d]: the centre's cell along d; [1]: neighbour
    std::array<double, 3> cap{}; // the neighbour's fraction along each axis
};

/// The (a, b, c) of the eight entries, neighbours first and the centre's cell (0, 0, 0) last:
/// DpvmStencil's order with the missing entries in their places.
inline constexpr std::array<std::array<int, 3>, 8> stencil_order{
    {{1, 1, 1}, {0, 1, 1}, {1, 0, 1}, {0, 0, 1}, {1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}}};

/// The eight weights of s in stencil_order: W = f_x(a) (f_y(b) f_z(c)) with f(0) = 1 - cap,
/// f(1) = cap, and the last the remainder 1 - Σ others (exactly DpvmStencil's arithmetic).
inline std::array<double, 8> expand_weights(const DpvmSplits& s) {
    const std::array<double, 2> fx{1.0 - s.cap[0], s.cap[0]}, fy{1.0 - s.cap[1], s.cap[1]},
        fz{1.0 - s.cap[2], s.cap[2]};
    std::array<double, 8> w{};
    double sum = 0.0;
    for (std::size_t k = 0; k < 7; ++k) {
        const auto& o = stencil_order[k];
        const auto a = static_cast<std::size_t>(o[0]), b = static_cast<std::size_t>(o[1]),
                   c = static_cast<std::size_t>(o[2]);
        w[k] = fx[a] * (fy[b] * fz[c]);
        sum += w[k];
    }
    w[7] = 1.0 - sum;
    return w;
}

class DpvmMapper {
public:
    /// `periodic[d]`: axis d wraps; otherwise both ends of axis d are walls.
    DpvmMapper(const grid::GridGeometry& geometry, std::array<bool, 3> periodic);

    const grid::GridGeometry& geometry() const { return m_geometry; }
    bool periodic(int d) const { return m_periodic[static_cast<std::size_t>(d)]; }

    /// Split along axis d of a sphere with centre coordinate x (m) and radius r (m).
    /// Throws InternalError if the cell is narrower than 2r along d (check_cell_size() rejects
    /// such cases when they are read) or if r is not positive.
    AxisSplit split(int d, double x, double r) const;
    /// The DPVM weights of a sphere (centre x, radius r).
    DpvmStencil stencil(const Vec3& x, double r) const;
    /// The same in compact form.
    DpvmSplits splits(const Vec3& x, double r) const;
    /// splits(x[i], r[i]) for every i in [0, out.size()) (one call: the axis splits inline).
    void splits(std::span<const Vec3> x, std::span<const double> r,
                std::span<DpvmSplits> out) const;

private:
    /// The split along d as (centre's cell, neighbour's cell or the centre's, cap), from the
    /// precomputed 1/r: the core of split() and splits().
    struct Cut {
        int centre, neighbour;
        double cap;
    };
    Cut cut(int d, double x, double r, double inv_r) const;
    AxisSplit split_inline(int d, double x, double r) const; // split(), inlined in stencil()
    grid::GridGeometry m_geometry;
    std::array<bool, 3> m_periodic;
    std::array<double, 3> m_dx{};
    std::array<double, 3> m_inv_dx{};
};

// ---- cell size against particle size (the bad-input rule) ----

/// Cells narrower than this many diameters give noisy ε_s (warning); below 1 diameter the
/// mapping is undefined (error).
inline constexpr double cell_size_warning_ratio = 1.6;

enum class CellSizeStatus { ok, warning, error };

struct CellSizeCheck {
    CellSizeStatus status = CellSizeStatus::ok;
    int axis = 0;           // the axis with the smallest cell / d_max ratio
    double cell_size = 0.0; // m, along `axis`
    double d_max = 0.0;     // m
    std::string message;    // empty when ok
};

/// Compare the smallest cell width with the largest particle diameter d_max (m): warning below
/// 1.6 d_max, error below d_max; the message names both sizes, the ratio and the largest cell
/// count that would pass. Throws InputError if d_max is not a positive finite number.
CellSizeCheck check_cell_size(const grid::GridGeometry& geometry, double d_max);
/// check_cell_size(), throwing InputError with the message on error; returns the check
/// (possibly a warning for the caller to log).
CellSizeCheck require_cell_size(const grid::GridGeometry& geometry, double d_max);

} // namespace pyrobed::coupling
