#include "thermal/heat_laws.hpp"

#include <sstream>
#include <string>

namespace pyrobed::thermal {

namespace {
[[noreturn]] void bad_value(std::string_view key, double value, std::string_view unit,
                            std::string_view allowed) {
    std::ostringstream os;
    os << key << " = " << value;
    if (!unit.empty()) os << ' ' << unit;
    os << ": must be " << allowed;
    throw InputError(os.str());
}
} // namespace

void validate_conductivity(std::string_view key, double k_w_per_m_k) {
    if (!(std::isfinite(k_w_per_m_k) && k_w_per_m_k > 0.0))
        bad_value(key, k_w_per_m_k, "W/m/K", "finite and > 0");
}

void validate_pfp_parameters(std::string_view lens_key, double lens_factor,
                             std::string_view s_min_key, double s_min_m) {
    if (!(lens_factor >= 1.0 && lens_factor <= 2.0))
        bad_value(lens_key, lens_factor, "",
                  "in [1, 2] (the gas lens radius over the larger particle radius; 1.04 in "
                  "Hu et al. 2019)");
    if (!(std::isfinite(s_min_m) && s_min_m > 0.0))
        bad_value(s_min_key, s_min_m, "m", "finite and > 0 (the smallest gap conducted across)");
}

void validate_elastic(std::string_view youngs_key, double youngs_pa, std::string_view poisson_key,
                      double poisson) {
    if (!(std::isfinite(youngs_pa) && youngs_pa > 0.0))
        bad_value(youngs_key, youngs_pa, "Pa", "finite and > 0");
    if (!(poisson > -1.0 && poisson < 0.5)) bad_value(poisson_key, poisson, "", "in (-1, 0.5)");
}

void check_pair_geometry(double r_i, double r_j, double l, double lens_factor) {
    const bool radii_ok = r_i > 0.0 && r_j > 0.0 && std::isfinite(r_i) && std::isfinite(r_j);
    const bool distance_ok = l > 0.0 && std::isfinite(l);
    if (radii_ok && distance_ok && pfp_geometry_valid(r_i, r_j, l, lens_factor)) return;
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    const double r_lens = lens_factor * rk;
    std::ostringstream os;
    os << "particle pair with radii " << r_i << " m and " << r_j << " m at centre distance " << l
       << " m: ";
    if (!radii_ok)
        os << "radii must be finite and > 0";
    else if (!distance_ok)
        os << "the centre distance must be finite and > 0";
    else
        os << "overlap too deep for the conduction laws: the centre distance must be >= "
           << std::sqrt((r_lens - rl) * (r_lens + rl))
           << " m (the gas lens circle on the near half of the smaller particle; overlap "
           << rk + rl - l << " m)";
    throw NumericalError(os.str());
}

} // namespace pyrobed::thermal
