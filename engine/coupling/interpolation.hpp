#pragma once
// Grid-to-particle interpolation with the DPVM weights (PHYSICS.md §3.3): a particle sees the
// weighted average of the cells its volume overlaps, φ_p = Σ_k W_k φ(c_k).
//
// Evaluated as φ_p = φ(c_last) + Σ_{k<last} W_k (φ(c_k) - φ(c_last)) (c_last = the centre's
// cell; equal to Σ W φ because Σ W = 1), so a constant field is reproduced exactly in floating
// point. What is exact: constant fields, always; linear fields φ = a + b·x when the sphere lies
// inside one cell and at a cell centre, or when its centre is on a face (symmetric split). In
// general DPVM is a volume average, not a point interpolation: for a linear field the error is
// at most |b_d| Δx_d / 2 per axis (first order in Δx), tested.
//
// Face-staggered velocity (MAC grid, component d on faces normal to d): the cell-centre value of
// cell c is the average of its two faces, u_d(c) = (u_d(face c) + u_d(face c + e_d)) / 2, and
// these cell-centre values are averaged with the DPVM weights. The source must reach faces
// c and c + 1 along d of every stencil cell (one ghost layer of cells, plus the upper face).
#include "coupling/dpvm.hpp"

namespace pyrobed::coupling {

/// Σ W φ over a stencil; `source(global_cell)` returns φ at a cell centre.
template <class Source> double interpolate_scalar(const DpvmStencil& s, Source&& source) {
    const auto last = static_cast<std::size_t>(s.count - 1);
    const double base = source(s.cell[last]);
    double acc = 0.0;
    for (std::size_t k = 0; k < last; ++k) acc += s.weight[k] * (source(s.cell[k]) - base);
    return base + acc;
}

/// Σ W u_d(c) with u_d(c) the average of the two d-faces of cell c; `face_source(face_index)`
/// returns component d on the face with that global index (faces along d are numbered 0..n_d).
template <class Source>
double interpolate_face_component(const DpvmStencil& s, int d, Source&& face_source) {
    const auto ud = static_cast<std::size_t>(d);
    auto centre = [&](const Index3& c) {
        Index3 up = c;
        ++up[ud];
        return 0.5 * (face_source(c) + face_source(up));
    };
    return interpolate_scalar(s, centre);
}

/// The gas velocity at a particle from the three face-centred components.
template <class Sx, class Sy, class Sz>
Vec3 interpolate_face_velocity(const DpvmStencil& s, Sx&& ux, Sy&& uy, Sz&& uz) {
    return {interpolate_face_component(s, 0, ux), interpolate_face_component(s, 1, uy),
            interpolate_face_component(s, 2, uz)};
}

} // namespace pyrobed::coupling
