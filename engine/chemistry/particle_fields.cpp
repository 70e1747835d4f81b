#include "chemistry/particle_fields.hpp"

namespace pyrobed::chemistry {

ParticleFields ParticleFields::declare(particles::ParticleStore& p) {
    using particles::FieldInfo;
    using G = particles::GhostMode;
    ParticleFields f;
    // name, unit, migrates, ghost, ckpt, VTK, records, restart default
    const auto state = [](const char* name, const char* unit) {
        return FieldInfo{name, unit, true, G::none, true, true, true, {}, "chemistry"};
    };
    const auto rate = [](const char* name, const char* unit) {
        return FieldInfo{name, unit, true, G::none, true, true, true, 0.0, "chemistry"};
    };
    const auto scratch = [](const char* name) {
        return FieldInfo{name, "kg", true, G::none, false, false, false, {}, "chemistry"};
    };
    f.cellulose = p.declare<double>(state("cellulose_mass", "kg"));
    f.active = p.declare<double>(state("active_mass", "kg"));
    f.char_mass = p.declare<double>(state("char_mass", "kg"));
    f.initial_diameter = p.declare<double>(state("initial_diameter", "m"));
    f.initial_wood_mass = p.declare<double>(state("initial_wood_mass", "kg"));
    f.rate_primary = p.declare<double>(rate("rate_primary", "kg/s"));
    f.rate_tar = p.declare<double>(rate("rate_tar", "kg/s"));
    f.rate_char_gas = p.declare<double>(rate("rate_char_gas", "kg/s"));
    f.reaction_heat = p.declare<double>(rate("reaction_heat", "W"));
    f.tar_released = p.declare<double>(scratch("tar_released"));
    f.gas_released = p.declare<double>(scratch("gas_released"));
    return f;
}

ParticleFields ParticleFields::of(const particles::ParticleStore& p) {
    ParticleFields f;
    f.cellulose = p.id_of<double>("cellulose_mass");
    f.active = p.id_of<double>("active_mass");
    f.char_mass = p.id_of<double>("char_mass");
    f.initial_diameter = p.id_of<double>("initial_diameter");
    f.initial_wood_mass = p.id_of<double>("initial_wood_mass");
    f.rate_primary = p.id_of<double>("rate_primary");
    f.rate_tar = p.id_of<double>("rate_tar");
    f.rate_char_gas = p.id_of<double>("rate_char_gas");
    f.reaction_heat = p.id_of<double>("reaction_heat");
    f.tar_released = p.id_of<double>("tar_released");
    f.gas_released = p.id_of<double>("gas_released");
    return f;
}

void init_new_particle(particles::ParticleStore& p, const ParticleFields& f, std::size_t i,
                       bool reactive) {
    const auto v = f.view(p);
    v.cellulose[i] = reactive ? p.mass[i] : 0.0;
    v.active[i] = 0.0;
    v.char_mass[i] = 0.0;
    v.initial_diameter[i] = reactive ? 2.0 * p.radius[i] : 0.0;
    v.initial_wood_mass[i] = reactive ? p.mass[i] : 0.0;
    for (auto* r : {&v.rate_primary, &v.rate_tar, &v.rate_char_gas, &v.reaction_heat,
                    &v.tar_released, &v.gas_released})
        (*r)[i] = 0.0;
}

} // namespace pyrobed::chemistry
