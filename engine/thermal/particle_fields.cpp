#include "thermal/particle_fields.hpp"

namespace pyrobed::thermal {

ParticleFields ParticleFields::declare(particles::ParticleStore& p) {
    using particles::FieldInfo;
    using G = particles::GhostMode;
    ParticleFields f;
    //                                   name, unit, migrates, ghost, ckpt, VTK, records, default
    f.temperature = p.declare<double>(
        FieldInfo{"temperature", "K", true, G::when_changed, true, true, true, {}, "thermal"});
    const auto rate = [](const char* name) {
        return FieldInfo{name, "W", true, G::none, true, true, true, 0.0, "thermal"};
    };
    f.heat_convection = p.declare<double>(rate("heat_convection"));
    f.heat_contact = p.declare<double>(rate("heat_contact"));
    f.heat_pfp = p.declare<double>(rate("heat_pfp"));
    return f;
}

ParticleFields ParticleFields::of(const particles::ParticleStore& p) {
    return {p.id_of<double>("temperature"), p.id_of<double>("heat_convection"),
            p.id_of<double>("heat_contact"), p.id_of<double>("heat_pfp")};
}

} // namespace pyrobed::thermal
