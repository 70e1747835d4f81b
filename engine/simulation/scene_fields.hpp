#pragma once
// The per-particle fields of a scene: the particle core's (ParticleStore) plus those each module
// of the scene declares in the store's registry (coupling with a gas phase, thermal with heat,
// chemistry with pyrolysis: its particles change mass and size, so a reactive scene sends the
// core fields radius and mass to the ghosts every step).
// Every rank, simulation or analysis, can call declare_scene_fields() on a store of its own to
// learn the scene's fields (the analysis records and VTK columns follow from it).
#include "chemistry/particle_fields.hpp"
#include "coupling/particle_fields.hpp"
#include "particles/particle_store.hpp"
#include "simulation/case.hpp"
#include "thermal/particle_fields.hpp"

#include <optional>

namespace pyrobed::simulation {

struct SceneFields {
    std::optional<coupling::ParticleFields> coupling;   // scenes with a gas phase
    std::optional<thermal::ParticleFields> thermal;     // scenes with heat transfer
    std::optional<chemistry::ParticleFields> chemistry; // reactive scenes ([chemistry])
    /// birth_time (s), the time a particle entered the domain: scenes with feeders or removal
    /// (docs/feeding.md); 0 for the initial particles and in checkpoints that predate it.
    std::optional<particles::FieldId<double>> birth_time;
    /// feed_x, feed_y, feed_z (m): the centre at insertion (fed particles: at the port;
    /// initial ones: where they started); NaN in checkpoints that predate the fields; with
    /// birth_time.
    std::optional<particles::FieldId<double>> feed_x, feed_y, feed_z;
    /// dense_bed_exit_time (s): the time its centre first rose above analysis.dense_bed_height_m,
    /// -1 until then; with birth_time when that key is set (docs/feeding.md).
    std::optional<particles::FieldId<double>> dense_bed_exit_time;
};

SceneFields declare_scene_fields(particles::ParticleStore& p, const Case& c);

} // namespace pyrobed::simulation
