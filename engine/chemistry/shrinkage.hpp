#pragma once
// Particle shrinkage during pyrolysis: Di Blasi's volume model (PHYSICS.md §3.6; Hu et al.
// 2019 eq. 41-43 and Table 3; Di Blasi 1996). Pure inline kernels, SI units; docs/chemistry.md.
//
//   V   = V_s + V_g
//   V_s = V_w0 (M_w/M_w0 + α M_c/M_w0)                              solid volume
//   V_g = (M_w/M_w0) V_gi + (1 - M_w/M_w0) β V_gi + γ (V_w0 - V_s)    pore volume
//   M_w = cellulose + active mass, M_c = char mass, M_w0 the initial M_w; d = (6 V/π)^⅓.
//
// Volumes enter as fractions of the initial volume V_0 = V_w0 + V_gi, so d/d0 = (V/V_0)^⅓.
#include "chemistry/kinetics.hpp"

#include "base/error.hpp"

#include <array>
#include <cmath>
#include <sstream>

namespace pyrobed::chemistry {

/// One of Di Blasi's shrinkage patterns (Hu et al. 2019 Table 3).
struct ShrinkagePattern {
    double alpha; ///< α: char solid volume per unit initial wood solid volume and mass fraction
    double beta;  ///< β: fraction of the initial pores kept as wood converts
    double gamma; ///< γ: fraction of the vanished solid volume that becomes pore
    double solid_fraction; ///< V_w0 / V_0
    double pore_fraction;  ///< V_gi / V_0
};

/// The four patterns of PHYSICS.md §3.6, index 0..3 = pattern 1..4:
///   1 constant size, 2 strong shrinkage, 3 medium shrinkage, 4 constant density.
/// Final d/d0 at char 0.023 of the initial mass: 1.000, 0.534, 0.632, 0.284.
inline constexpr std::array<ShrinkagePattern, 4> di_blasi_patterns{{
    {.alpha = 1.0, .beta = 1.0, .gamma = 1.0, .solid_fraction = 0.5, .pore_fraction = 0.5},
    {.alpha = 0.3, .beta = 0.0, .gamma = 0.3, .solid_fraction = 0.5, .pore_fraction = 0.5},
    {.alpha = 0.5, .beta = 0.0, .gamma = 0.5, .solid_fraction = 0.5, .pore_fraction = 0.5},
    {.alpha = 1.0, .beta = 0.0, .gamma = 0.0, .solid_fraction = 1.0, .pore_fraction = 0.0},
}};

/// Pattern by its number in the paper (1..4); throws InputError naming the key otherwise.
inline const ShrinkagePattern& shrinkage_pattern(int number) {
    if (number < 1 || number > static_cast<int>(di_blasi_patterns.size())) {
        std::ostringstream os;
        os << "shrinkage pattern = " << number
           << ": must be 1 (constant size), 2 (strong shrinkage), 3 (medium) or 4 (constant "
              "density)";
        throw InputError(os.str());
    }
    return di_blasi_patterns[static_cast<std::size_t>(number - 1)];
}

/// V / V_0 (eq. 41-43) at wood fraction x = M_w/M_w0 and char fraction c = M_c/M_w0.
inline double volume_ratio(double wood_fraction, double char_fraction, const ShrinkagePattern& p) {
    const double solid = p.solid_fraction * (wood_fraction + p.alpha * char_fraction);
    const double pores = wood_fraction * p.pore_fraction +
                         (1.0 - wood_fraction) * p.beta * p.pore_fraction +
                         p.gamma * (p.solid_fraction - solid);
    return solid + pores;
}

/// Particle diameter from its solid masses (Di Blasi, eq. 41-43), m: d = d0 (V/V_0)^⅓.
/// initial_diameter_m: d0 > 0; masses: current cellulose, active, char (>= 0);
/// initial_wood_mass: M_w0 = cellulose + active at insertion (> 0, same unit as masses).
/// Throws NumericalError on d0 <= 0, M_w0 <= 0 or a negative / non-finite mass.
inline double diameter(double initial_diameter_m, const Masses& masses, double initial_wood_mass,
                       const ShrinkagePattern& pattern) {
    const auto ok = [](double m) { return std::isfinite(m) && m >= 0.0; };
    if (!(initial_diameter_m > 0.0 && initial_wood_mass > 0.0 && std::isfinite(initial_wood_mass) &&
          ok(masses.cellulose) && ok(masses.active) && ok(masses.char_mass))) {
        std::ostringstream os;
        os << "shrinkage: initial diameter " << initial_diameter_m << " m, initial wood mass "
           << initial_wood_mass << " kg, cellulose " << masses.cellulose << ", active "
           << masses.active << ", char " << masses.char_mass
           << " kg: the diameter and initial mass must be > 0, the masses finite and >= 0";
        throw NumericalError(os.str());
    }
    const double x = (masses.cellulose + masses.active) / initial_wood_mass;
    const double c = masses.char_mass / initial_wood_mass;
    return initial_diameter_m * std::cbrt(volume_ratio(x, c, pattern));
}

} // namespace pyrobed::chemistry
