#include "chemistry/reactions.hpp"

#include "base/error.hpp"
#include "thermal/heat_laws.hpp"

#include <string>

namespace pyrobed::chemistry {

ReactionTotals react(particles::ParticleStore& p, const ParticleFields& f,
                     std::vector<double>& temperature, const ReactionParams& params, double dt) {
    ReactionTotals tot;
    const auto v = f.view(p);
    const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;
    const double cp_wood = params.heat_capacity, cp_char = params.char_heat_capacity;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        if (p.material[i] != params.material) continue;
        const Masses before{v.cellulose[i], v.active[i], v.char_mass[i]};
        StepResult r{};
        try {
            r = integrate(before, temperature[i], dt, params.kinetics);
        } catch (const NumericalError& e) {
            throw NumericalError("particle " + std::to_string(p.id[i]) + ": " + e.what());
        }
        v.cellulose[i] = r.masses.cellulose;
        v.active[i] = r.masses.active;
        v.char_mass[i] = r.masses.char_mass;
        v.tar_released[i] = r.tar_released;
        v.gas_released[i] = r.gas_released;
        v.rate_primary[i] = r.converted_primary * inv_dt;
        v.rate_tar[i] = r.tar_released * inv_dt;
        v.rate_char_gas[i] = r.converted_char_gas * inv_dt;
        v.reaction_heat[i] = r.reaction_heat_j * inv_dt;
        const double m_old = p.mass[i];
        const double m = r.masses.cellulose + r.masses.active + r.masses.char_mass;
        p.mass[i] = m;
        // Q / C' with the capacity at the end of the step (the heat is the step's, the capacity
        // the one the particle has when the next heat step sees it)
        const double c_before = thermal::composition_heat_capacity(
            before.cellulose, before.active, before.char_mass, cp_wood, cp_char);
        const double c_after = thermal::composition_heat_capacity(
            r.masses.cellulose, r.masses.active, r.masses.char_mass, cp_wood, cp_char);
        tot.mass_loss_enthalpy +=
            (c_before - c_after) * (temperature[i] - params.reference_temperature);
        temperature[i] += r.reaction_heat_j / c_after;
        if (params.shrinkage)
            p.radius[i] = 0.5 * diameter(v.initial_diameter[i], r.masses, v.initial_wood_mass[i],
                                         *params.shrinkage);
        p.derive(i, i + 1);
        tot.tar += r.tar_released;
        tot.gas += r.gas_released;
        tot.char_gain += r.masses.char_mass - before.char_mass;
        tot.solid_loss += m_old - m;
        tot.heat_j += r.reaction_heat_j;
        ++tot.particles;
    }
    return tot;
}

} // namespace pyrobed::chemistry
