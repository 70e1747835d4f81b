#include "thermal/temperature.hpp"

#include "thermal/heat_laws.hpp"

namespace pyrobed::thermal {

TemperatureStep advance_temperature(particles::ParticleStore& p, std::vector<double>& temperature,
                                    std::initializer_list<const std::vector<double>*> rates,
                                    const std::vector<double>& inv_heat_capacity,
                                    const std::vector<double>& conductance_sum, double dt,
                                    const CompositionCapacity* composition) {
    TemperatureStep st;
    const int composed = composition ? composition->material : -1;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        // k = dt / C: dt (1/m)(1/c_p), or dt / C of the composition
        const double k =
            p.material[i] == composed
                ? dt / composition_heat_capacity(
                           (*composition->cellulose)[i], (*composition->active)[i],
                           (*composition->char_mass)[i], composition->wood_heat_capacity,
                           composition->char_heat_capacity)
                : dt * p.inv_mass[i] * inv_heat_capacity[static_cast<std::size_t>(p.material[i])];
        double q = 0.0;
        for (const std::vector<double>* r : rates) q += (*r)[i];
        temperature[i] += k * q;
        const double number = k * conductance_sum[i];
        if (number > st.heat_number) st.heat_number = number, st.heat_number_id = p.id[i];
    }
    return st;
}

} // namespace pyrobed::thermal
