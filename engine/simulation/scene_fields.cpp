#include "simulation/scene_fields.hpp"

namespace pyrobed::simulation {

SceneFields declare_scene_fields(particles::ParticleStore& p, const Case& c) {
    SceneFields f;
    if (c.gas.enabled) f.coupling = coupling::ParticleFields::declare(p);
    if (c.heat.enabled) f.thermal = thermal::ParticleFields::declare(p);
    if (c.chemistry.enabled) {
        f.chemistry = chemistry::ParticleFields::declare(p);
        // masses change every reaction step and radii with shrinkage: both ranks of a
        // cross-rank pair must see the same values (contact forces use both)
        p.set_ghost_mode("radius", particles::GhostMode::when_changed);
        p.set_ghost_mode("mass", particles::GhostMode::when_changed);
    }
    if (!c.feeders.empty() || c.removal.any()) {
        // migrates, no ghosts, checkpointed, exported, recorded; the initial particles (and
        // those of a checkpoint written before feeding existed) were all there at t = 0
        particles::FieldInfo info{
            "birth_time", "s", true, particles::GhostMode::none, true, true, true, 0.0, "feeding"};
        f.birth_time = p.declare<double>(std::move(info));
    }
    return f;
}

} // namespace pyrobed::simulation
