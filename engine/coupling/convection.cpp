#include "coupling/convection.hpp"

#include "thermal/heat_laws.hpp"

#include <cmath>
#include <numbers>

namespace pyrobed::coupling {

void convect(particles::ParticleStore& p, const ParticleFields& gas_fields,
             const thermal::ParticleFields& heat_fields, const GasHeatProperties& gas,
             const std::vector<double>* gas_temperature, double uniform_temperature, double dt_heat,
             std::vector<double>* heat_to_gas, std::vector<double>& conductance_sum) {
    const auto g = gas_fields.view(p);
    const auto h = heat_fields.view(p);
    const double pr = gas.heat_capacity * gas.viscosity / gas.conductivity;
    const double inv_mu = 1.0 / gas.viscosity;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        const double d = 2.0 * p.radius[i];
        const double eps = g.gas_volume_fraction[i];
        const double re = eps * g.gas_density[i] * d * norm(g.gas_velocity[i] - p.v[i]) * inv_mu;
        const double nu = thermal::gunn_nusselt(eps, re, pr);
        const double hA = thermal::convective_conductance(nu, gas.conductivity, d); // h π d²
        const double tf = gas_temperature ? (*gas_temperature)[i] : uniform_temperature;
        const double q = hA * (tf - h.temperature[i]);
        h.heat_convection[i] = q;
        conductance_sum[i] += hA;
        if (heat_to_gas) (*heat_to_gas)[i] -= q * dt_heat;
    }
}

} // namespace pyrobed::coupling
