#pragma once
// Gas-mixture properties (PHYSICS.md §2, "Gas properties"; docs/fluid.md "Energy"): a species
// table and mass fractions Y_k give
//   M_mix = 1 / Σ_k (Y_k / M_k)        (kg/kmol; ideal-gas mixture)
//   c_p   = Σ_k Y_k c_p,k              (J/kg/K)
//   μ     = Σ_k Y_k μ_k,  k = Σ_k Y_k k_k   (mass-weighted; N2 stays > 90 %, PHYSICS.md)
// One mixture per call, so a per-cell evaluation (the species issue: Y per cell) is a loop over
// cells calling mixture_properties() with that cell's Y. Today the gas is N2 alone (Y = 1) and
// the solver evaluates the mixture once.
#include <span>
#include <string>
#include <vector>

namespace pyrobed::fluid {

struct GasSpecies {
    std::string name;
    double molar_mass = 0.0;    // M_k, kg/kmol
    double heat_capacity = 0.0; // c_p,k, J/kg/K
    double viscosity = 0.0;     // μ_k, Pa s
    double conductivity = 0.0;  // k_k, W/m/K
};

struct MixtureProperties {
    double molar_mass = 0.0;    // kg/kmol
    double heat_capacity = 0.0; // J/kg/K
    double viscosity = 0.0;     // Pa s
    double conductivity = 0.0;  // W/m/K
};

/// The mixture of `species` with mass fractions `mass_fractions` (same order). InternalError
/// when the sizes differ, a Y is outside [0, 1] or Σ Y differs from 1 by more than 1e-12.
MixtureProperties mixture_properties(std::span<const GasSpecies> species,
                                     std::span<const double> mass_fractions);

/// The species table of PHYSICS.md §2 (Xue lineage, constant properties): N2, tar, gas.
std::vector<GasSpecies> reference_species();

} // namespace pyrobed::fluid
