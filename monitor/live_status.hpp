#pragma once
// The live status of a run: a plain struct that analysis rank 0 (or the single rank) fills every
// few seconds and writes to RUN/live/status.json atomically; `pyrobed monitor RUN` reads it.
// Field meanings and units: docs/monitoring.md. JSON keys are the member names.
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pyrobed::monitor {

/// A task's curve, e.g. RTD: x = residence time [s], y = PDF [1/s]; x.size() == y.size().
struct Profile {
    std::string x_label; // with unit, e.g. "residence time [s]"
    std::string y_label;
    std::vector<double> x, y;
    friend bool operator==(const Profile&, const Profile&) = default;
};

/// One analysis task's summary: pre-formatted scalars (value with unit) and an optional profile.
struct TaskSummary {
    std::string name;
    std::vector<std::pair<std::string, std::string>> scalars; // ("mean residence", "1.23 s")
    std::optional<Profile> profile;
    friend bool operator==(const TaskSummary&, const TaskSummary&) = default;
};

struct ParticleCounts {
    std::int64_t total = 0;
    std::map<std::string, std::int64_t> by_material; // material name -> count
    friend bool operator==(const ParticleCounts&, const ParticleCounts&) = default;
};

/// Mean and range of the particle temperature T_p of one material (K), over the latest closed
/// analysis window (the temperature_profile task).
struct MaterialTemperature {
    std::string material;     // material name
    std::int64_t samples = 0; // particle-samples in the window
    double mean = 0.0, min = 0.0, max = 0.0;
    friend bool operator==(const MaterialTemperature&, const MaterialTemperature&) = default;
};

/// The running mass budget of a scene with chemistry, feeders or removal: the budget.csv line
/// of the latest thermo line (simulation::ReactiveBudget; docs/chemistry.md, "Budget"). The
/// yields are budget.csv's, per kg of the basis (initial solids + fed of the tracked material):
/// char, tar, gas and unconverted add up to 1; per kg converted they are yield / (1 −
/// unconverted) (what the dashboard and `pyrobed report` show).
struct Yields {
    std::int64_t step = 0;                                     // the budget line's step
    double time = 0.0;                                         // s
    double yield_char = 0.0, yield_tar = 0.0, yield_gas = 0.0; // [-] of the basis
    double unconverted = 0.0;                                  // [-] of the basis
    double initial_solid_kg = 0.0, fed_kg = 0.0;               // the basis: their sum
    double exited_kg = 0.0;                                    // solids removed, cumulative
    double converted_kg = 0.0;                                 // basis × (1 − unconverted)
    double tar_out_kg = 0.0, gas_out_kg = 0.0; // through the domain faces, cumulative
    // the outlet fluxes over the interval to the budget line before (NaN: no line before)
    double tar_out_kg_s = 0.0, gas_out_kg_s = 0.0;
    friend bool operator==(const Yields&, const Yields&) = default;
};

/// The mean residence time at exit of one material over the closed analysis windows (the
/// residence_time_distribution task).
struct MaterialResidence {
    std::string material;
    double mean_s = 0.0;
    friend bool operator==(const MaterialResidence&, const MaterialResidence&) = default;
};

/// The newest checkpoint that was written and verified; empty path: none yet.
struct CheckpointRef {
    std::string path; // relative to the run directory
    std::int64_t step = -1;
    friend bool operator==(const CheckpointRef&, const CheckpointRef&) = default;
};

struct LiveStatus {
    std::string case_name;              // case file stem, e.g. "demo"
    std::string state = "running";      // "running", "finished", "stopped for checkpoint",
                                        // "failed: <reason>"
    std::int64_t step = 0;              // DEM steps done
    double time = 0.0;                  // simulated time [s]
    double end_time = 0.0;              // simulated time at the end of the run [s]
    double wall_seconds = 0.0;          // wall-clock time since this run (job) started [s]
    double particle_steps_per_s = 0.0;  // recent throughput, all simulation ranks [1/s]
    std::optional<double> eta_seconds;  // wall-clock time to end_time [s]; none: unknown
    ParticleCounts particles;           // owned particles, summed over ranks
    double imbalance = 1.0;             // max/mean cost over simulation ranks [-]
    double max_overlap_ratio = 0.0;     // largest contact overlap / smaller diameter [-]
    std::int64_t analysis_waits = 0;    // sends that blocked on a full analysis queue
    double analysis_wait_seconds = 0.0; // wall time spent in those waits [s]
    CheckpointRef latest_checkpoint;    //
    std::vector<MaterialTemperature> particle_temperature; // scenes with heat transfer [K]
    std::optional<Yields> yields;                          // scenes with a budget
    std::vector<MaterialResidence> residence;              // RTD mean per material [s]
    std::optional<std::int64_t> exited_particles;          // scenes with feeders or removal
    int simulation_ranks = 0;                              // 0: not reported
    int analysis_ranks = 0;                                //
    std::vector<TaskSummary> tasks;                        // in case-file order
    friend bool operator==(const LiveStatus&, const LiveStatus&) = default;
};

/// The JSON version written in "version"; readers accept this and older versions. Keys that
/// only add information stay within a version (readers take defaults for missing keys and
/// ignore unknown ones): `yields`, `residence` and `exited_particles` were added within 1.
inline constexpr int status_format_version = 1;

/// "finished", "stopped..." and "failed..." end a run: the monitor exits on them.
bool is_final_state(std::string_view state);

// nlohmann::json conversions (ADL). Non-finite doubles are written as null and read back as NaN.
// from_json requires "version" and "state" and takes defaults for other missing keys, so older
// and newer writers stay readable; wrong types and inconsistent profiles throw.
void to_json(nlohmann::json& j, const LiveStatus& s);
void from_json(const nlohmann::json& j, LiveStatus& s);

std::string to_json_text(const LiveStatus& s); // pretty-printed, newline at the end
LiveStatus parse_status(const std::string& text, const std::string& name); // InputError naming it

/// Writes PATH.tmp, fsyncs it, renames it over PATH (creating the parent directory): readers see
/// the old or the new file, never half of one. Throws std::runtime_error naming the path.
void write_status_atomic(const std::string& path, const LiveStatus& status);

/// The status in `path`; std::nullopt if the file does not exist. InputError naming the file if
/// it exists but is not a valid status file.
std::optional<LiveStatus> read_status(const std::string& path);

} // namespace pyrobed::monitor
