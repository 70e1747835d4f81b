#include "coupling/reference_velocities.hpp"

#include "base/error.hpp"
#include "coupling/drag_models.hpp"

#include <cmath>
#include <sstream>

namespace pyrobed::coupling {

namespace {

void require_positive(double v, const char* what, const char* unit) {
    if (v > 0.0 && std::isfinite(v)) return;
    std::ostringstream os;
    os << what << " must be a positive finite number, got " << v << " " << unit;
    throw InputError(os.str());
}

void check(const SettlingInput& in) {
    require_positive(in.d_p, "particle diameter", "m");
    require_positive(in.rho_p, "particle density", "kg/m^3");
    require_positive(in.rho_f, "gas density", "kg/m^3");
    require_positive(in.mu_f, "gas viscosity", "Pa s");
    require_positive(in.g, "gravity", "m/s^2");
    if (!(in.rho_p > in.rho_f)) {
        std::ostringstream os;
        os << "settling: particle density " << in.rho_p << " kg/m^3 must exceed the gas density "
           << in.rho_f << " kg/m^3";
        throw InputError(os.str());
    }
}

} // namespace

double ideal_gas_density(double p_pa, double molar_mass_kg_kmol, double t_k) {
    require_positive(p_pa, "pressure", "Pa");
    require_positive(molar_mass_kg_kmol, "molar mass", "kg/kmol");
    require_positive(t_k, "temperature", "K");
    return p_pa * molar_mass_kg_kmol / (gas_constant * t_k);
}

double stokes_terminal_velocity(const SettlingInput& in) {
    check(in);
    return (in.rho_p - in.rho_f) * in.g * in.d_p * in.d_p / (18.0 * in.mu_f);
}

double terminal_velocity(const SettlingInput& in) {
    check(in);
    const double ar =
        in.rho_f * (in.rho_p - in.rho_f) * in.g * in.d_p * in.d_p * in.d_p / (in.mu_f * in.mu_f);
    const double target = 4.0 / 3.0 * ar;
    // C_D Re >= 24 everywhere, so the Stokes Reynolds number target/24 bounds the root above
    double lo = 0.0;
    double hi = target / 24.0;
    for (int it = 0; it < 2000 && hi - lo > 1e-16 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;
        (schiller_naumann_cd_re(mid) * mid < target ? lo : hi) = mid;
    }
    const double re = 0.5 * (lo + hi);
    return re * in.mu_f / (in.rho_f * in.d_p);
}

double ergun_pressure_gradient(const ErgunInput& bed, double eps, double u) {
    const double d = bed.sphericity * bed.d_p;
    const double e3 = eps * eps * eps;
    return 150.0 * bed.mu_f * u * (1.0 - eps) * (1.0 - eps) / (e3 * d * d) +
           1.75 * bed.rho_f * u * std::abs(u) * (1.0 - eps) / (e3 * d);
}

double ergun_minimum_fluidization_velocity(const ErgunInput& in) {
    check({in.d_p, in.rho_p, in.rho_f, in.mu_f, in.g});
    if (!(in.eps_mf > 0.0 && in.eps_mf < 1.0) || !(in.sphericity > 0.0 && in.sphericity <= 1.0)) {
        std::ostringstream os;
        os << "Ergun U_mf: voidage eps_mf must be in (0, 1) and sphericity in (0, 1], got eps_mf = "
           << in.eps_mf << ", sphericity = " << in.sphericity;
        throw InputError(os.str());
    }
    const double e = in.eps_mf;
    const double e3 = e * e * e;
    const double d = in.sphericity * in.d_p;
    const double a = 1.75 * in.rho_f * (1.0 - e) / (e3 * d);
    const double b = 150.0 * in.mu_f * (1.0 - e) * (1.0 - e) / (e3 * d * d);
    const double c = (1.0 - e) * (in.rho_p - in.rho_f) * in.g;
    return 2.0 * c / (b + std::sqrt(b * b + 4.0 * a * c));
}

} // namespace pyrobed::coupling
