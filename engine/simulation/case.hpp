#pragma once
// Case: the whole validated case file as plain structs. Built by read_case() (case_schema.hpp);
// every module receives only its own section.
#include <string>
#include <vector>

#include "base/vec3.hpp"
#include "chemistry/kinetics.hpp"
#include "chemistry/shrinkage.hpp"
#include "contact/contact_params.hpp"
#include "decomposition/decomposition_params.hpp"
#include "fluid/gas_params.hpp"
#include "grid/grid_geometry.hpp"
#include "particles/feeder.hpp"
#include "particles/particle_params.hpp"
#include "thermal/heat_params.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::simulation {

struct DomainParams {
    Vec3 lo_m{}, hi_m{};
    std::array<bool, 3> periodic{false, false, false}; // per axis; non-periodic faces are walls
    Vec3 gravity_m_s2{};
};

struct TimeParams {
    double dt_s = 0.0;
    std::int64_t steps = 0;
};

struct StabilityParams {
    double tc_ratio_warn = 20.0; // warn when t_c/Δt is below
    double tc_ratio_error = 5.0; // error when below, unless allow_low_tc_ratio
    bool allow_low_tc_ratio = false;
    double overlap_warn = 0.05; // largest overlap / smaller diameter
    double overlap_error = 0.25;
    std::int64_t check_every = 100; // NaN / escape / overlap checks every N steps
    // contacts with t_c < min_tc_steps dt are softened to t_c = min_tc_steps dt, e_n kept
    // (contact::pair_law, docs/light-particles.md); 0 = off
    double min_tc_steps = 0;
};

struct OutputParams {
    std::int64_t thermo_every = 1000; // steps between thermo lines
    std::int64_t vtk_every = 0;       // steps between VTK particle files; 0 = none
    double status_every_s = 5;        // wall seconds between live/status.json updates
};

struct CheckpointParams {
    std::int64_t every_steps = 0; // 0 = no step trigger
    double every_hours = 1.0;     // wall-clock trigger; 0 = none
    int keep = 3;                 // newest checkpoints kept
};

struct AnalysisParams {
    std::int64_t sample_every = 100;         // steps between particle samples
    std::int64_t window_steps = 10000;       // averaging window, a multiple of sample_every
    int height_bins = 40;                    // profiles vs height over the domain height
    int speed_bins = 40;                     // speed histogram
    double speed_max_m_s = 1.0;              // histogram range (overflow counted apart)
    int max_in_flight = 4;                   // record batches in flight per simulation rank
    double bed_surface_solid_fraction = 0.1; // bed_height task (gas scenes)
    int age_bins = 40;                       // residence_profile: ages on [0, age_max_s)
    double age_max_s = 4.0;
    int rtd_bins = 50; // residence_time_distribution: residence at exit on [0, rtd_max_s)
    double rtd_max_s = 10.0;
    /// analysis.tasks as written ([] = the scene's default set; "default" stands for it) and
    /// "file:line:col" of each name; the analysis layer resolves and checks the names
    /// (service::analysis_config()).
    std::vector<std::string> tasks{};
    std::vector<std::string> tasks_where{};
    /// dense_bed_residence (docs/insitu.md): the height (m) above which a particle's centre has
    /// left the dense bed; unset: no dense_bed_exit_time field and no such task
    std::optional<double> dense_bed_height_m;
    int position_bins = 20;                  // exit_position_residence: bins across the domain in x
    int position_rt_bins = 10;               // ... and of the residence time on [0, rtd_max_s)
    std::string feed_position_axis = "auto"; // ... and the axis of its feed-position bins
};

/// [gas]: the gas phase and its coupling (absent: model none).
struct GasCase {
    bool enabled = false;
    grid::Index3 cells{1, 1, 1};
    fluid::GasParams params;
    fluid::GasBoundaryConditions bc;
    std::string drag = "gidaspow";
    int substeps = 1; // DEM steps per fluid step
    /// Start-up ramp of each velocity inlet [axis][side]: the velocity grows linearly from 0
    /// over this time (s; 0 = full velocity at once).
    std::array<std::array<double, 2>, 3> inlet_ramp_s{};
    /// Start-up ramp of each mass-inlet patch (bc.mass_inlets[i]), s; 0 = full flow at once.
    std::vector<double> mass_inlet_ramp_s;
};

/// [chemistry]: pyrolysis of the particles of one material (PHYSICS.md §3.5-3.6;
/// docs/chemistry.md). No physics defaults: the case sets every constant.
struct ChemistryCase {
    bool enabled = false;
    std::string reactive_material; // a [[materials]] name
    int material = -1;             // its index
    chemistry::KineticParams kinetics{};
    /// c_p of the char (J/kg/K); cellulose and active cellulose have the material's c_p
    double char_heat_capacity = 0.0;
    /// [chemistry.tar_cracking]: k4 of the gas phase (for fluid::GasParams::tar_cracking)
    std::optional<chemistry::Arrhenius> tar_cracking;
    /// [chemistry.shrinkage]: a preset (pattern 1..4, 0 = explicit) and its values
    int shrinkage_preset = 0;
    chemistry::ShrinkagePattern shrinkage{};
    /// c_p of the released tar and gas (J/kg/K): their enthalpy at T_p relative to the cell's
    /// temperature, R c_p,k (T_p - T_f), goes to the gas energy (from gas.species_properties)
    double tar_heat_capacity = 0.0, gas_heat_capacity = 0.0;
};

/// A [[removal_boxes]] box: particles whose centre enters it are removed (docs/feeding.md).
struct RemovalBox {
    Vec3 lo_m{}, hi_m{};
    /// x inside the box grown by `margin` (m) on every side.
    bool contains(const Vec3& x, double margin = 0.0) const {
        return x.x >= lo_m.x - margin && x.x <= hi_m.x + margin && x.y >= lo_m.y - margin &&
               x.y <= hi_m.y + margin && x.z >= lo_m.z - margin && x.z <= hi_m.z + margin;
    }
};

/// [removal] and [[removal_boxes]]: where particles leave the domain.
struct RemovalParams {
    /// [axis][0 = lo, 1 = hi]: a gas pressure_outlet face open to particles (removal.outlets):
    /// no particle wall there; a centre beyond it is removed.
    std::array<std::array<bool, 2>, 3> open_face{};
    std::vector<RemovalBox> boxes;
    bool any() const {
        for (const auto& a : open_face)
            if (a[0] || a[1]) return true;
        return !boxes.empty();
    }
};

struct Case {
    std::string file;          // path of the case file as given
    std::string resolved_toml; // the case after --set overrides, as TOML text
    DomainParams domain;
    std::vector<particles::Material> materials;
    std::vector<contact::PairLaw> contact_pairs;
    std::vector<particles::InsertRegion> inserts;
    std::vector<particles::FeederParams> feeders; // [[feeders]] (docs/feeding.md)
    RemovalParams removal;                        // [removal], [[removal_boxes]]
    particles::NeighborParams neighbor;
    TimeParams time;
    StabilityParams stability;
    decomposition::ParallelParams parallel;
    GasCase gas;
    thermal::HeatParams heat;
    ChemistryCase chemistry;
    OutputParams output;
    CheckpointParams checkpoint;
    AnalysisParams analysis;
};

} // namespace pyrobed::simulation
