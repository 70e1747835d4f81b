#pragma once
// AnalysisConfig: the plain parameters of in-situ analysis, filled by the integrator from the
// case file (section [analysis]); validate() names the key, the value and the allowed range.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::insitu {

struct AnalysisConfig {
    // Sampling: particle_sample records at steps with step % sample_every == 0; windows are
    // [w * window_steps, (w + 1) * window_steps), window_steps a multiple of sample_every.
    std::int64_t sample_every = 10;
    std::int64_t window_steps = 1000;

    /// Windowed tasks to run, by name (the particle tasks by default): particle_count,
    /// height_profile, speed_histogram; with a gas phase also bed_pressure_drop, bed_height,
    /// gas_fraction_field (they consume gas_sample records); when the particle_sample records
    /// carry the thermal fields (configure_particle_kinds()) also temperature_profile and
    /// heat_rates; when they carry the chemistry fields residence_profile; in scenes with
    /// feeders or removal exits and residence_time_distribution.
    std::vector<std::string> tasks = {"particle_count", "height_profile", "speed_histogram"};

    // particle_count: materials 0 .. material_count-1; other ids are counted as "other".
    int material_count = 1;

    // height_profile: bins of equal height between z_min and z_max (m); the solid fraction
    // divides by cross_section_area (m^2) x bin height.
    int height_bins = 50;
    double z_min = 0.0;
    double z_max = 1.0;
    double cross_section_area = 1.0;

    // speed_histogram: speed_bins bins on [0, speed_max) m/s, plus an overflow count.
    int speed_bins = 50;
    double speed_max = 1.0;

    /// The gas grid (gas tasks): cells per axis over the box [lo, hi] (m); gas_sample records
    /// are sent at the particle sample steps when a gas task is configured.
    struct GasGrid {
        bool enabled = false;
        std::array<int, 3> cells{1, 1, 1};
        std::array<double, 3> lo{0, 0, 0}, hi{1, 1, 1};
    } gas;
    // bed_height: the bed surface is where the layer-mean solid fraction falls below this.
    double bed_surface_solid_fraction = 0.1;

    // residence_profile (reacting particles): age_bins bins of the age t - birth_time on
    // [0, age_max_s) s, plus an overflow bin.
    int age_bins = 40;
    double age_max_s = 4.0;
    // residence_time_distribution (exit events): rtd_bins bins on [0, rtd_max_s) s + overflow.
    int rtd_bins = 50;
    double rtd_max_s = 10.0;
    // dense_bed_residence (exit events; residence_tasks.hpp): the height (m) of the dense bed's
    // surface (case key analysis.dense_bed_height_m); unset: the task is not available
    std::optional<double> dense_bed_height_m;
    // dense_bed_escapes: the DEM time step (s; 0 = unknown: the task is not available)
    double dt_s = 0.0;
    // exit_position_residence (exit events): position_bins bins of x on [x_min, x_max) (m, the
    // domain), position_rt_bins bins of the residence time on [0, rtd_max_s) + overflow
    int position_bins = 20;
    int position_rt_bins = 10;
    double x_min = 0.0;
    double x_max = 1.0;
    // ... and its feed-position bins: position_bins bins of the feed coordinate on axis feed_axis
    // (0, 1, 2 = x, y, z) over [feed_min, feed_max) (m; the feeders' ports along it)
    int feed_axis = 0;
    double feed_min = 0.0;
    double feed_max = 1.0;

    /// particle_snapshot records (for VTK) every vtk_every steps; 0 = never.
    std::int64_t vtk_every = 0;

    /// Outstanding MPI_Isend per simulation rank before send() blocks (back-pressure "block").
    int max_in_flight = 4;

    /// Directory for analysis.h5 and <task>.csv (usually RUN/analysis); "" = keep results in
    /// memory only.
    std::string output_dir;
};

/// Throws InputError "analysis.<key> = <value>: <reason>, allowed <range>" for the first bad key.
void validate(const AnalysisConfig& c);

/// Why task `name` cannot run with c ("" = it can): an unknown name (with a did-you-mean and
/// the allowed names), a gas task without a gas phase, or a task whose particle fields the
/// configured particle_sample kind lacks (naming the case setting that provides them).
std::string task_problem(const std::string& name, const AnalysisConfig& c);

/// The tasks to run from analysis.tasks as written: [] = `defaults`; the entry "default" stands
/// for `defaults`; a name listed twice (also through "default") is kept once. Throws InputError
/// "<where[i]>: analysis.tasks[i] = \"name\": <task_problem>" for the first bad name; `where`
/// holds the position of each entry (or is empty).
std::vector<std::string> resolve_tasks(const std::vector<std::string>& requested,
                                       const std::vector<std::string>& where,
                                       const std::vector<std::string>& defaults,
                                       const AnalysisConfig& c);

/// The task names that apply: the particle tasks, the gas tasks when c.gas.enabled, and the
/// thermal tasks when the configured particle_sample kind has their columns.
std::vector<std::string> default_tasks(const AnalysisConfig& c);

/// The keys that fix the meaning of accumulators (a restored state must match them).
std::string fingerprint(const AnalysisConfig& c);

} // namespace pyrobed::insitu
