#include "simulation/scene_fields.hpp"

namespace pyrobed::simulation {

SceneFields declare_scene_fields(particles::ParticleStore& p, const Case& c) {
    SceneFields f;
    if (c.gas.enabled) f.coupling = coupling::ParticleFields::declare(p);
    if (c.heat.enabled) f.thermal = thermal::ParticleFields::declare(p);
    return f;
}

} // namespace pyrobed::simulation
