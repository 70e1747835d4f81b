#pragma once
// Gas-particle convection (PHYSICS.md §3.4, eq. 24-26), the conductance of one particle:
//   h A = π Nu k_f d,  Nu = Gunn(ε_f, Re, Pr),  Re = ε_f ρ_f d |u_f − v| / μ_f (with ε_f, as
//   Hu et al. and MFiX's two-fluid model; MFiX-DEM leaves ε_f out, docs/heat-transfer.md),
//   Pr = c_p,f μ_f / k_f,
// from the gas frozen at the particle (ParticleFields, sampled at the last fluid step).
// ParticleGasCoupling::exchange_heat() applies it once per fluid step, cell by cell of the
// particle's DPVM stencil: q = Σ_c h A W_c (T_c − T_p), the cell c receiving −h A W_c (T_c − T_p),
// so a cell only gains heat from a hotter particle (the gas stays within the temperatures
// present) and the gas gains exactly what the particles lose.
#include "base/vec3.hpp"
#include "thermal/heat_laws.hpp"

#include <cmath>

namespace pyrobed::coupling {

struct GasHeatProperties {
    double viscosity = 0.0;     // μ_f, Pa s
    double heat_capacity = 0.0; // c_p,f, J/(kg K)
    double conductivity = 0.0;  // k_f, W/(m K)
    double prandtl_cbrt() const { return std::cbrt(heat_capacity * viscosity / conductivity); }
};

/// h A of a particle of diameter d (m) with slip u_f − v (m/s) in gas of volume fraction eps and
/// density rho (kg/m³), viscosity mu (Pa s), conductivity k (W/(m K)) and Pr^⅓ pr_third
/// (GasHeatProperties::prandtl_cbrt() of a uniform gas, or the mixture's interpolated), W/K.
inline double gas_particle_conductance(double eps, double rho, const Vec3& slip, double d,
                                       double mu, double k, double pr_third) {
    const double re = eps * rho * d * norm(slip) / mu;
    return thermal::convective_conductance(thermal::gunn_nusselt_cbrt_pr(eps, re, pr_third), k, d);
}

} // namespace pyrobed::coupling
