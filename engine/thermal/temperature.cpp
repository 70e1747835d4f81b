#include "thermal/temperature.hpp"

namespace pyrobed::thermal {

TemperatureStep advance_temperature(particles::ParticleStore& p, const ParticleFields& fields,
                                    const std::vector<double>& inv_heat_capacity,
                                    const std::vector<double>& conductance_sum, double dt_heat) {
    const auto f = fields.view(p);
    TemperatureStep st;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        const double k =
            dt_heat * p.inv_mass[i] * inv_heat_capacity[static_cast<std::size_t>(p.material[i])];
        f.temperature[i] += k * (f.heat_convection[i] + f.heat_contact[i] + f.heat_pfp[i]);
        const double number = k * conductance_sum[i];
        if (number > st.heat_number) st.heat_number = number, st.heat_number_id = p.id[i];
    }
    return st;
}

} // namespace pyrobed::thermal
