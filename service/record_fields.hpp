#pragma once
// The particle record kinds and VTK columns of a scene, from its particle field registry
// (particles/particle_store.hpp): particle_sample = its core columns (id, material, diameter, x,
// v) + every `recorded` field the core columns do not cover; particle_snapshot = its core (+
// omega) + every `exported` field they do not cover (the VTK point arrays). The core columns
// cover the particle core's id, material, radius (as diameter), position, velocity and, in
// snapshots, angular_velocity. Nothing here names a module's field: a new field reaches the
// records, the live VTK and export-vtk by its declaration alone.
#include "insitu/record.hpp"
#include "particles/particle_store.hpp"
#include "simulation/case.hpp"
#include "simulation/simulation.hpp"

#include <optional>
#include <string>

namespace pyrobed::service {

/// The core column that carries registry field `field` in `kind` (particle_sample or
/// particle_snapshot), or nothing if the field needs an extra column of its own.
std::optional<std::string> core_column(insitu::KindId kind, const std::string& field);

/// The extra columns of the particle kinds for the fields declared in `p`.
insitu::ParticleKindColumns particle_record_columns(const particles::ParticleStore& p);
/// The same for a scene: its fields declared on a scratch store (declare_scene_fields).
insitu::ParticleKindColumns particle_record_columns(const simulation::Case& c);
/// Every rank, once at start: configures the particle kinds for the scene of `c`.
void configure_particle_records(const simulation::Case& c);

/// The extra columns of exit_event for the fields declared in `p`: every recorded double field
/// the exit kind's core columns do not cover (docs/feeding.md).
std::vector<insitu::FieldSpec> exit_record_columns(const particles::ParticleStore& p);
/// One exit_event batch of `events` (at `step`, from simulation rank `source`); the extra
/// columns from ExitEvent::recorded, matched by name against `recorded_names`
/// (Simulation::exit_event_fields()).
insitu::RecordBatch exit_batch(const std::vector<simulation::ExitEvent>& events,
                               const std::vector<std::string>& recorded_names, std::int64_t step,
                               double time, int source);

/// Fills the extra columns (from first_extra on) of `b` (a particle kind, b.size() rows) with the
/// owned particles [0, b.size()) of `p`, generically from the registry (double, Vec3, int32,
/// uint64 fields). InternalError if a column's field is missing or of another type.
void fill_extra_columns(const particles::ParticleStore& p, insitu::RecordBatch& b);

} // namespace pyrobed::service
