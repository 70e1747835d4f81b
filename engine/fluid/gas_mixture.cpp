#include "fluid/gas_mixture.hpp"

#include "base/error.hpp"

#include <cmath>

namespace pyrobed::fluid {

MixtureProperties mixture_properties(std::span<const GasSpecies> species,
                                     std::span<const double> mass_fractions) {
    PYROBED_VERIFY(species.size() == mass_fractions.size() && !species.empty(),
                   "gas mixture: one mass fraction per species");
    double inv_m = 0.0, sum_y = 0.0;
    MixtureProperties p;
    for (std::size_t k = 0; k < species.size(); ++k) {
        const double y = mass_fractions[k];
        PYROBED_VERIFY(y >= 0.0 && y <= 1.0, "gas mixture: mass fraction outside [0, 1]");
        const GasSpecies& s = species[k];
        sum_y += y;
        inv_m += y / s.molar_mass;
        p.heat_capacity += y * s.heat_capacity;
        p.viscosity += y * s.viscosity;
        p.conductivity += y * s.conductivity;
    }
    PYROBED_VERIFY(std::abs(sum_y - 1.0) <= 1e-12, "gas mixture: mass fractions do not sum to 1");
    p.molar_mass = 1.0 / inv_m;
    return p;
}

std::vector<GasSpecies> reference_species() {
    return {{"N2", 28.013, 1121.0, 3.58e-5, 0.0565},
            {"tar", 100.0, 2500.0, 3.0e-5, 0.0258},
            {"gas", 30.0, 1100.0, 3.0e-5, 0.0258}};
}

} // namespace pyrobed::fluid
