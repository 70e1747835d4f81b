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
        p.set_ghost_mode("radius", particles::GhostMode::every_step);
        p.set_ghost_mode("mass", particles::GhostMode::every_step);
    }
    return f;
}

} // namespace pyrobed::simulation
