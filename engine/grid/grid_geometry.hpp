#pragma once
// The fluid grid's geometry (PHYSICS.md §1-§2): a uniform Cartesian grid of n[0] x n[1] x n[2]
// cells over the domain box [lo, hi]. Staggered (MAC) layout: scalars (p, ε_f, ρ_f, T_f, Y_k)
// at cell centres, velocity component d on the faces normal to axis d. Cell (i, j, k) spans
// [lo + i dx, lo + (i+1) dx] x ...; face index i along axis d is the face at lo_d + i dx_d
// (i = 0 .. n_d). Plain data shared by grid/, fluid/ and coupling/ (no MPI here).
#include "base/vec3.hpp"

#include <array>
#include <cmath>

namespace pyrobed::grid {

using Index3 = std::array<int, 3>;

/// Axis d as an array index.
inline std::size_t axis_index(int d) {
    return static_cast<std::size_t>(d);
}
/// The index c moved by `by` along axis d.
inline Index3 shifted(Index3 c, int d, int by) {
    c[axis_index(d)] += by;
    return c;
}

struct GridGeometry {
    Vec3 lo{}, hi{};
    Index3 n{1, 1, 1}; // global cell counts

    double spacing(int d) const { return (hi[d] - lo[d]) / n[static_cast<std::size_t>(d)]; }
    Vec3 spacing() const { return {spacing(0), spacing(1), spacing(2)}; }
    double cell_volume() const { return spacing(0) * spacing(1) * spacing(2); }
    /// Global index of the cell containing coordinate x along axis d (clamped to [0, n_d - 1]).
    int cell_of(int d, double x) const {
        const int i = static_cast<int>(std::floor((x - lo[d]) / spacing(d)));
        const int nd = n[static_cast<std::size_t>(d)];
        return i < 0 ? 0 : (i >= nd ? nd - 1 : i);
    }
    /// Coordinate of face i along axis d and of the centre of cell i.
    double face(int d, int i) const { return lo[d] + i * spacing(d); }
    double centre(int d, int i) const { return lo[d] + (i + 0.5) * spacing(d); }
};

/// A block of cells [lo, hi) per axis (global indices), e.g. the cells one rank owns.
struct CellBox {
    Index3 lo{0, 0, 0}, hi{0, 0, 0};
    int extent(int d) const {
        return hi[static_cast<std::size_t>(d)] - lo[static_cast<std::size_t>(d)];
    }
    long long cells() const { return static_cast<long long>(extent(0)) * extent(1) * extent(2); }
    bool contains(const Index3& c) const {
        for (std::size_t d = 0; d < 3; ++d)
            if (c[d] < lo[d] || c[d] >= hi[d]) return false;
        return true;
    }
};

} // namespace pyrobed::grid
