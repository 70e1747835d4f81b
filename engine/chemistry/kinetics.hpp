#pragma once
// Pyrolysis kinetics of a biomass particle (PHYSICS.md §3.5; Hu et al. 2019 eq. 36-40): the
// competitive scheme of Di Blasi / Bradbury-Sakai-Shafizadeh as pure kernels, SI units, no
// state. Derivation, verification and sources: docs/chemistry.md.
//
//   cellulose --k1--> active
//   active    --k2--> tar                       (released to the gas)
//   active    --k3--> Y char + (1 - Y) gas      (char stays in the particle, gas is released)
//   k_j = A_j exp(-E_j / (R T)), first order in the reactant, R = 8.314 J/mol/K
//
// integrate() advances the masses over a step at constant particle temperature with the EXACT
// solution of the linear system (closed form, stable at any dt, mass conserved to round-off).
//
// Heat sign convention: ΔH_j is the enthalpy of reaction j per kg of reactant converted (J/kg,
// > 0 endothermic). The reaction heat returned is Q = -Σ_j ΔH_j m_j (J), m_j the reactant mass
// converted by reaction j over the step: Q > 0 heats the particle, Q < 0 (endothermic tar
// release) cools it.
//
// Errors: integrate() throws NumericalError for a state no simulation should produce (a
// negative or non-finite mass, T <= 0 or non-finite, dt < 0 or non-finite); it names the value
// and the allowed range. validate_kinetic_params() throws InputError for case-file parameters.

#include <string_view>

namespace pyrobed::chemistry {

/// Universal gas constant used by the paper's rates (PHYSICS.md §3.5), J/mol/K.
inline constexpr double gas_constant = 8.314;

/// One first-order Arrhenius reaction: k = A exp(-E / (R T)).
struct Arrhenius {
    double pre_exponential_per_s;       ///< A, 1/s, > 0
    double activation_energy_j_per_mol; ///< E, J/mol, >= 0
    double enthalpy_j_per_kg;           ///< ΔH per kg of reactant, J/kg, > 0 endothermic
};

/// Parameters of the competitive scheme; no defaults (hu2019_kinetics() gives the paper's).
struct KineticParams {
    Arrhenius primary;  ///< k1: cellulose -> active
    Arrhenius tar;      ///< k2: active -> tar
    Arrhenius char_gas; ///< k3: active -> Y char + (1 - Y) gas
    double char_yield;  ///< Y, mass of char per mass of active converted by k3, in [0, 1]
};

/// Hu et al. 2019 / PHYSICS.md §3.5 table: k1 2.8e19 1/s, 242.4 kJ/mol, 0; k2 3.28e14 1/s,
/// 196.5 kJ/mol, +255 kJ/kg; k3 1.3e10 1/s, 150.5 kJ/mol, -20 kJ/kg; Y = 0.35.
KineticParams hu2019_kinetics();
/// The gas-phase tar cracking tar --k4--> gas of the same table: 4.28e6 1/s, 108 kJ/mol,
/// -42 kJ/kg (not used by integrate(); for the gas phase).
Arrhenius hu2019_tar_cracking();

/// Throws InputError naming `prefix`.<field>, the value, unit and allowed range when a
/// parameter is non-finite, A <= 0, E < 0 or Y outside [0, 1].
void validate_kinetic_params(const KineticParams& params, std::string_view prefix);

/// k = A exp(-E / (R T)), 1/s; T in K, > 0 (not checked).
double arrhenius_rate(const Arrhenius& reaction, double temperature_k);

/// The three rates at one temperature, 1/s.
struct Rates {
    double k1; ///< cellulose -> active
    double k2; ///< active -> tar
    double k3; ///< active -> char + gas
};
/// k1, k2, k3 at T (K, > 0; not checked).
Rates rates(double temperature_k, const KineticParams& params);

/// The solid masses of one particle, kg (any common unit works: the kernels are linear).
struct Masses {
    double cellulose; ///< unreacted (virgin) cellulose
    double active;    ///< active (intermediate) cellulose
    double char_mass; ///< char
};

/// What one step produced.
struct StepResult {
    Masses masses;             ///< the masses at the end of the step
    double tar_released;       ///< tar released to the gas over the step (= active converted by k2)
    double gas_released;       ///< permanent gas released over the step
    double reaction_heat_j;    ///< Q = -Σ ΔH_j m_j over the step, J (> 0 heats the particle)
    double converted_primary;  ///< m_1: cellulose converted by k1
    double converted_char_gas; ///< m_3: active converted by k3 (= char gain + gas released)
};

/// The exact solution of dM_c/dt = -k1 M_c, dM_a/dt = k1 M_c - K M_a (K = k2 + k3), char gain
/// Y k3 M_a, tar k2 M_a, gas (1 - Y) k3 M_a, at constant temperature over dt >= 0:
///   M_c(dt) = M_c e^{-k1 dt}
///   M_a(dt) = M_a e^{-K dt} + k1 M_c (e^{-k1 dt} - e^{-K dt}) / (K - k1)
/// with the divided difference evaluated as dt e^{-a dt} φ((b - a) dt), a = min(k1, K),
/// b = max, φ(z) = -expm1(-z)/z (φ(0) = 1): no cancellation at k1 ≈ K, no overflow at any dt.
/// Masses are non-negative and (Δcellulose + Δactive + Δchar) + tar + gas = 0 to a few ulps of
/// the total mass. Throws NumericalError on negative/non-finite masses, T <= 0, dt < 0.
StepResult integrate(const Masses& masses, double temperature_k, double dt_s,
                     const KineticParams& params);

/// φ(z) = (1 - e^{-z}) / z for z >= 0, φ(0) = 1, accurate to round-off (expm1).
double one_minus_exp_over(double z);

} // namespace pyrobed::chemistry
