#pragma once
// Reference solutions for verification (PHYSICS.md §5): the terminal velocity of a single sphere
// with Schiller-Naumann drag, the Stokes limit, and the Ergun minimum fluidization velocity.
// These are what the settling and fluidization tests of the coupled solver compare with.
namespace pyrobed::coupling {

/// Universal gas constant, J/(kmol K) (CODATA 2018).
inline constexpr double gas_constant = 8314.462618;
/// Gravity of the paper case, m/s^2 (cases use 9.81; PHYSICS.md §5 values are computed with it).
inline constexpr double paper_gravity = 9.81;

/// Ideal-gas density ρ = p M / (R T), kg/m^3 (p in Pa, M in kg/kmol, T in K).
double ideal_gas_density(double p_pa, double molar_mass_kg_kmol, double t_k);

struct SettlingInput {
    double d_p = 0.0;   // particle diameter, m
    double rho_p = 0.0; // particle density, kg/m^3
    double rho_f = 0.0; // gas density, kg/m^3
    double mu_f = 0.0;  // gas viscosity, Pa s
    double g = paper_gravity;
};

/// Stokes terminal velocity (ρ_p - ρ_f) g d² / (18 μ), m/s.
double stokes_terminal_velocity(const SettlingInput& in);
/// Terminal velocity with Schiller-Naumann drag: the root of the force balance
/// (ρ_p - ρ_f) g π d³/6 = ½ ρ_f C_D(Re) π d²/4 U², i.e. C_D Re² = (4/3) Ar with
/// Ar = ρ_f (ρ_p - ρ_f) g d³ / μ², solved for Re by bisection to machine precision (C_D Re² is
/// increasing in Re; at the C_D jump at Re = 1000 a balance that falls in the gap returns
/// Re = 1000). m/s. InputError for non-physical input (d, ρ, μ, g <= 0, ρ_p <= ρ_f).
double terminal_velocity(const SettlingInput& in);

struct ErgunInput {
    double d_p = 0.0;    // particle diameter, m
    double rho_p = 0.0;  // particle density, kg/m^3
    double rho_f = 0.0;  // gas density, kg/m^3
    double mu_f = 0.0;   // gas viscosity, Pa s
    double eps_mf = 0.4; // voidage at minimum fluidization
    double sphericity = 1.0;
    double g = paper_gravity;
};

/// Ergun pressure gradient -dp/dz (Pa/m) of a fixed bed at superficial velocity U (m/s):
/// 150 μ U (1-ε)² / (ε³ (φ d)²) + 1.75 ρ U |U| (1-ε) / (ε³ φ d).
double ergun_pressure_gradient(const ErgunInput& bed, double eps, double u_superficial);
/// Minimum fluidization velocity: Ergun at ε_mf equals the bed weight (1-ε_mf)(ρ_p - ρ_f) g; the
/// positive root of the quadratic, in the cancellation-free form U = 2c / (b + √(b² + 4ac)).
/// m/s. InputError for non-physical input.
double ergun_minimum_fluidization_velocity(const ErgunInput& in);

} // namespace pyrobed::coupling
