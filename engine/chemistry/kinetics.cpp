#include "chemistry/kinetics.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace pyrobed::chemistry {

namespace {

[[noreturn]] void bad_parameter(std::string_view prefix, std::string_view field, double value,
                                std::string_view unit, std::string_view allowed) {
    std::ostringstream os;
    os << prefix << '.' << field << " = " << value;
    if (!unit.empty()) os << ' ' << unit;
    os << ": must be " << allowed;
    throw InputError(os.str());
}

void validate_reaction(const Arrhenius& r, std::string_view prefix, std::string_view name) {
    const std::string key = std::string(prefix) + "." + std::string(name);
    if (!(std::isfinite(r.pre_exponential_per_s) && r.pre_exponential_per_s > 0.0))
        bad_parameter(key, "A", r.pre_exponential_per_s, "1/s", "finite and > 0");
    if (!(std::isfinite(r.activation_energy_j_per_mol) && r.activation_energy_j_per_mol >= 0.0))
        bad_parameter(key, "E", r.activation_energy_j_per_mol, "J/mol", "finite and >= 0");
    if (!std::isfinite(r.enthalpy_j_per_kg))
        bad_parameter(key, "dH", r.enthalpy_j_per_kg, "J/kg", "finite");
}

[[noreturn]] void bad_state(const Masses& m, double temperature_k, double dt_s) {
    std::ostringstream os;
    os << "pyrolysis step with cellulose " << m.cellulose << ", active " << m.active << ", char "
       << m.char_mass << " kg at T = " << temperature_k << " K over dt = " << dt_s << " s: ";
    const auto mass_ok = [](double x) { return std::isfinite(x) && x >= 0.0; };
    if (!(mass_ok(m.cellulose) && mass_ok(m.active) && mass_ok(m.char_mass)))
        os << "masses must be finite and >= 0";
    else if (!(std::isfinite(temperature_k) && temperature_k > 0.0))
        os << "the temperature must be finite and > 0 K";
    else
        os << "the step must be finite and >= 0 s";
    throw NumericalError(os.str());
}

} // namespace

KineticParams hu2019_kinetics() {
    return KineticParams{
        .primary = {.pre_exponential_per_s = 2.8e19,
                    .activation_energy_j_per_mol = 242.4e3,
                    .enthalpy_j_per_kg = 0.0},
        .tar = {.pre_exponential_per_s = 3.28e14,
                .activation_energy_j_per_mol = 196.5e3,
                .enthalpy_j_per_kg = 255e3},
        .char_gas = {.pre_exponential_per_s = 1.3e10,
                     .activation_energy_j_per_mol = 150.5e3,
                     .enthalpy_j_per_kg = -20e3},
        .char_yield = 0.35,
    };
}

Arrhenius hu2019_tar_cracking() {
    return Arrhenius{.pre_exponential_per_s = 4.28e6,
                     .activation_energy_j_per_mol = 108e3,
                     .enthalpy_j_per_kg = -42e3};
}

void validate_kinetic_params(const KineticParams& params, std::string_view prefix) {
    validate_reaction(params.primary, prefix, "primary");
    validate_reaction(params.tar, prefix, "tar");
    validate_reaction(params.char_gas, prefix, "char_gas");
    if (!(params.char_yield >= 0.0 && params.char_yield <= 1.0))
        bad_parameter(prefix, "char_yield", params.char_yield, "",
                      "in [0, 1] (kg char per kg active converted by k3; 0.35 in Hu et al. 2019)");
}

double arrhenius_rate(const Arrhenius& reaction, double temperature_k) {
    return reaction.pre_exponential_per_s *
           std::exp(-reaction.activation_energy_j_per_mol / (gas_constant * temperature_k));
}

Rates rates(double temperature_k, const KineticParams& params) {
    return Rates{.k1 = arrhenius_rate(params.primary, temperature_k),
                 .k2 = arrhenius_rate(params.tar, temperature_k),
                 .k3 = arrhenius_rate(params.char_gas, temperature_k)};
}

double one_minus_exp_over(double z) {
    // φ(z) = -expm1(-z)/z: expm1 is accurate to an ulp for small |z|, the division adds half an
    // ulp; z = 0 is the limit 1. For z -> ∞, φ -> 1/z (no overflow).
    if (z == 0.0) return 1.0;
    return -std::expm1(-z) / z;
}

StepResult integrate(const Masses& masses, double temperature_k, double dt_s,
                     const KineticParams& params) {
    const bool ok = std::isfinite(masses.cellulose) && masses.cellulose >= 0.0 &&
                    std::isfinite(masses.active) && masses.active >= 0.0 &&
                    std::isfinite(masses.char_mass) && masses.char_mass >= 0.0 &&
                    std::isfinite(temperature_k) && temperature_k > 0.0 && std::isfinite(dt_s) &&
                    dt_s >= 0.0;
    if (!ok) bad_state(masses, temperature_k, dt_s);

    const Rates k = rates(temperature_k, params);
    const double k_active = k.k2 + k.k3; // K, total loss rate of the active mass

    // m_1 = M_c (1 - e^{-k1 dt}), without cancellation for small k1 dt; M_c(dt) = M_c - m_1.
    const double converted_primary =
        std::min(masses.cellulose, -masses.cellulose * std::expm1(-k.k1 * dt_s));
    const double cellulose_new = masses.cellulose - converted_primary;

    // M_a(dt) = M_a e^{-K dt} + k1 M_c D, D = (e^{-k1 dt} - e^{-K dt})/(K - k1), symmetric in
    // (k1, K): D = dt e^{-a dt} φ((b - a) dt), a = min, b = max, φ(z) = (1 - e^{-z})/z.
    const double rate_lo = std::min(k.k1, k_active);
    const double rate_hi = std::max(k.k1, k_active);
    const double divided_difference =
        dt_s * std::exp(-rate_lo * dt_s) * one_minus_exp_over((rate_hi - rate_lo) * dt_s);
    const double active_closed =
        masses.active * std::exp(-k_active * dt_s) + k.k1 * masses.cellulose * divided_difference;

    // Active balance M_a(dt) = M_a + m_1 - m_23: m_23 (converted by k2 and k3 together) is the
    // remainder, clipped at 0 so a last-ulp excess of the closed form cannot create mass.
    const double active_available = masses.active + converted_primary;
    const double active_new = std::min(active_closed, active_available);
    const double converted_active = active_available - active_new;

    // k2 and k3 act on the same M_a(t), so their integrals split m_23 in the ratio k2 : k3.
    const double tar = k_active > 0.0 ? converted_active * (k.k2 / k_active) : 0.0;
    const double converted_char_gas = converted_active - tar;
    const double char_gain = params.char_yield * converted_char_gas;
    const double gas = converted_char_gas - char_gain;

    const double heat = -(params.primary.enthalpy_j_per_kg * converted_primary +
                          params.tar.enthalpy_j_per_kg * tar +
                          params.char_gas.enthalpy_j_per_kg * converted_char_gas);
    return StepResult{.masses = {.cellulose = cellulose_new,
                                 .active = active_new,
                                 .char_mass = masses.char_mass + char_gain},
                      .tar_released = tar,
                      .gas_released = gas,
                      .reaction_heat_j = heat,
                      .converted_primary = converted_primary,
                      .converted_char_gas = converted_char_gas};
}

} // namespace pyrobed::chemistry
