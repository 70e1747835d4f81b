#include "simulation/scene_fields.hpp"

#include <limits>

namespace pyrobed::simulation {

namespace {
/// The residence-position fields of scenes with feeders or removal (docs/feeding.md): migrate,
/// no ghosts, checkpointed, not exported, recorded (so they reach the exit events and samples).
void declare_feeding_position_fields(particles::ParticleStore& p, const Case& c, SceneFields& f) {
    const double unknown = std::numeric_limits<double>::quiet_NaN();
    auto field = [&](const char* name, const char* unit, double restart_default) {
        return p.declare<double>(particles::FieldInfo{name, unit, true, particles::GhostMode::none,
                                                      true, false, true, restart_default,
                                                      "feeding"});
    };
    f.feed_x = field("feed_x", "m", unknown);
    f.feed_y = field("feed_y", "m", unknown);
    f.feed_z = field("feed_z", "m", unknown);
    // a checkpoint without it: the particles then present count as not yet out of the bed
    if (c.analysis.dense_bed_height_m)
        f.dense_bed_exit_time = field("dense_bed_exit_time", "s", -1.0);
}
} // namespace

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
        declare_feeding_position_fields(p, c, f);
    }
    return f;
}

} // namespace pyrobed::simulation
