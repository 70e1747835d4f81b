#include "coupling/particle_fields.hpp"

namespace pyrobed::coupling {

ParticleFields ParticleFields::declare(particles::ParticleStore& p) {
    using particles::FieldInfo;
    using particles::GhostMode;
    // migrates, no ghosts, checkpointed; not exported or recorded (the coupling's inner state)
    const auto field = [](const char* name, const char* unit) {
        return FieldInfo{name, unit, true, GhostMode::none, true, false, false, {}, "coupling"};
    };
    ParticleFields f;
    f.gas_velocity = p.declare<Vec3>(field("gas_velocity", "m/s"));
    f.gas_pressure_gradient = p.declare<Vec3>(field("gas_pressure_gradient", "Pa/m"));
    f.gas_volume_fraction = p.declare<double>(field("gas_volume_fraction", "-"));
    f.gas_density = p.declare<double>(field("gas_density", "kg/m3"));
    f.gas_drag_law = p.declare<Vec3>(field("gas_drag_law", "kg/s, kg/m, s/m"));
    f.drag_coefficient_sum = p.declare<double>(field("drag_coefficient_sum", "kg/s"));
    f.drag_momentum_sum = p.declare<Vec3>(field("drag_momentum_sum", "N"));
    // for looking (analysis records, VTK): migrates (a rebuild between the force and the
    // records keeps it with its particle), no ghosts, not checkpointed (every step rewrites it)
    f.drag = p.declare<Vec3>(
        FieldInfo{"drag_force", "N", true, GhostMode::none, false, true, true, {}, "coupling"});
    return f;
}

ParticleFields ParticleFields::of(const particles::ParticleStore& p) {
    ParticleFields f;
    f.gas_velocity = p.id_of<Vec3>("gas_velocity");
    f.gas_pressure_gradient = p.id_of<Vec3>("gas_pressure_gradient");
    f.gas_volume_fraction = p.id_of<double>("gas_volume_fraction");
    f.gas_density = p.id_of<double>("gas_density");
    f.gas_drag_law = p.id_of<Vec3>("gas_drag_law");
    f.drag_coefficient_sum = p.id_of<double>("drag_coefficient_sum");
    f.drag_momentum_sum = p.id_of<Vec3>("drag_momentum_sum");
    f.drag = p.id_of<Vec3>("drag_force");
    return f;
}

} // namespace pyrobed::coupling
