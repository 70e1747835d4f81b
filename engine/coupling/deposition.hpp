#pragma once
// Particle-to-grid deposition with DPVM weights (PHYSICS.md §3.3). Kernels over particle arrays
// (owned particles [0, n_owned) only: a particle's deposit is made once, by its owner, and the
// parts that land in ghost cells are reverse-summed to their owning ranks by grid/). Each
// kernel calls `sink(global_cell, amount)` once per stencil entry; ScalarSink / VectorSink
// (cell_window.hpp) add into arrays, any callable with that signature plugs into other storage.
//
// Conservation: every particle's weights sum to 1 (exactly, in stencil order), so the deposit
// of a particle quantity q sums over the cells to q up to the rounding of the products W q and
// of the additions into the cells (relative ~1e-16 per term; tested 1e-14 for 10,000 particles).
#include "coupling/dpvm.hpp"

#include "base/error.hpp"

#include <cstddef>
#include <numbers>
#include <span>

namespace pyrobed::coupling {

/// Volume of a sphere of radius r (m^3).
constexpr double sphere_volume(double r) {
    return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

/// The stencil of every particle i in [0, out.size()) (centres x, m; radii, m).
inline void compute_stencils(const DpvmMapper& mapper, std::span<const Vec3> x,
                             std::span<const double> radius, std::span<DpvmStencil> out) {
    PYROBED_VERIFY(x.size() >= out.size() && radius.size() >= out.size(),
                   "compute_stencils: " << out.size() << " stencils from " << x.size()
                                        << " positions and " << radius.size() << " radii");
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = mapper.stencil(x[i], radius[i]);
}

/// Solid volume fraction: adds V_p W / V_cell (dimensionless) for every particle, so that after
/// the reverse sum the field holds ε_s and ε_f = 1 - ε_s.
template <class Sink>
void deposit_solid_fraction(std::span<const DpvmStencil> stencils, std::span<const double> radius,
                            double cell_volume, Sink&& sink) {
    PYROBED_VERIFY(radius.size() >= stencils.size() && cell_volume > 0.0,
                   "deposit_solid_fraction: " << stencils.size() << " stencils, " << radius.size()
                                              << " radii, cell volume " << cell_volume << " m^3");
    const double inv_cell = 1.0 / cell_volume;
    for (std::size_t i = 0; i < stencils.size(); ++i) {
        const DpvmStencil& s = stencils[i];
        const double q = sphere_volume(radius[i]) * inv_cell;
        for (int k = 0; k < s.count; ++k)
            sink(s.cell[static_cast<std::size_t>(k)], s.weight[static_cast<std::size_t>(k)] * q);
    }
}

/// Generic scalar source: adds scale q_i W for every particle (e.g. the drag coefficient sum
/// Σ K_i W / V_cell for the implicit gas momentum, or heat and mass sources later).
template <class Sink>
void deposit_scalar(std::span<const DpvmStencil> stencils, std::span<const double> q, double scale,
                    Sink&& sink) {
    PYROBED_VERIFY(q.size() >= stencils.size(),
                   "deposit_scalar: " << stencils.size() << " stencils, " << q.size() << " values");
    for (std::size_t i = 0; i < stencils.size(); ++i) {
        const DpvmStencil& s = stencils[i];
        const double v = scale * q[i];
        for (int k = 0; k < s.count; ++k)
            sink(s.cell[static_cast<std::size_t>(k)], s.weight[static_cast<std::size_t>(k)] * v);
    }
}

/// Vector source: adds scale f_i W for every particle (momentum: the gas receives the drag
/// forces with scale = -1 / V_cell, N/m^3; per cell centre, the fluid module averages the two
/// cells next to a face for the face-staggered momentum equation).
template <class Sink>
void deposit_vector(std::span<const DpvmStencil> stencils, std::span<const Vec3> f, double scale,
                    Sink&& sink) {
    PYROBED_VERIFY(f.size() >= stencils.size(),
                   "deposit_vector: " << stencils.size() << " stencils, " << f.size() << " values");
    for (std::size_t i = 0; i < stencils.size(); ++i) {
        const DpvmStencil& s = stencils[i];
        const Vec3 v = scale * f[i];
        for (int k = 0; k < s.count; ++k)
            sink(s.cell[static_cast<std::size_t>(k)], s.weight[static_cast<std::size_t>(k)] * v);
    }
}

} // namespace pyrobed::coupling
