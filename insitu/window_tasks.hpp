#pragma once
// Windowed analysis tasks. A task declares the record kind it consumes and the size of its
// accumulator (a flat vector of exact integers per window); accumulate() adds one batch of one
// sample step into it. Reduction, checkpointing and history are generic (window.hpp); from the
// closed windows a task builds its HDF5 group, its CSV text and a short status summary.
//
// Adding a task: a class here (or in its own file), one line in the registry table in
// window_tasks.cpp, a section in docs/insitu.md.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "insitu/analysis_config.hpp"
#include "insitu/record.hpp"
#include "insitu/result_file.hpp"
#include "insitu/window.hpp"

namespace pyrobed::insitu {

/// Mean and range of a particle quantity of one material (index) over a window, for the status.
struct MaterialRange {
    int material = 0;
    std::int64_t samples = 0; // particle-samples
    double mean = 0, min = 0, max = 0;
};

/// A mean per material of the closed windows (residence_time_distribution: the RTD mean).
struct MaterialMean {
    int material = 0;
    std::int64_t count = 0; // events (exits)
    double mean = 0;
};

/// For the live status: a few scalars (as text) and one profile for a text plot.
struct TaskSummary {
    std::string name;
    std::vector<std::pair<std::string, std::string>> scalars;
    std::string plot_x_label, plot_y_label;
    std::vector<double> plot_x, plot_y;
    /// T_p per material (K) of the latest closed window: filled by temperature_profile.
    std::vector<MaterialRange> temperature{};
    /// Residence time at exit per material (s) of the closed windows: filled by
    /// residence_time_distribution.
    std::vector<MaterialMean> residence{};
};

class WindowTask {
public:
    virtual ~WindowTask() = default;
    virtual std::string name() const = 0;
    virtual KindId consumes() const = 0;
    virtual std::size_t accumulator_size() const = 0;
    /// Adds one batch; slot = index of the batch's sample step inside its window.
    virtual void accumulate(const RecordBatch& b, std::int64_t slot,
                            std::span<Exact> acc) const = 0;
    /// Merges a partial accumulator `from` into `into` (same size; both from accumulate() and
    /// merge() of zero accumulators). Must be exact, commutative and associative, with the zero
    /// accumulator as identity. Default: addition (counts and sums).
    virtual void merge(std::span<Exact> into, std::span<const Exact> from) const {
        for (std::size_t i = 0; i < into.size(); ++i) into[i] += from[i];
    }
    /// The task's HDF5 group from the closed windows; `task` is this task's index in Window::acc.
    virtual ResultGroup results(std::span<const Window> windows, std::size_t task) const = 0;
    virtual std::string csv(std::span<const Window> windows, std::size_t task) const = 0;
    /// Summary of the latest closed window (windows may be empty).
    virtual TaskSummary summary(std::span<const Window> windows, std::size_t task) const = 0;
};

/// The registry's names, in order.
std::vector<std::string> window_task_names();
/// The names of the tasks that consume gas_sample records (they need a gas phase).
std::vector<std::string> gas_task_names();
/// The tasks that need particle fields beyond the core columns in particle_sample records
/// (temperature_profile: temperature; heat_rates: heat_convection, heat_contact, heat_pfp).
std::vector<std::string> thermal_task_names();
/// The particle_sample columns `task` needs that the configured kind lacks (empty: it can run).
std::vector<std::string> missing_sample_fields(const std::string& task);
/// Whether the configured tasks consume gas_sample records (then every simulation rank sends
/// one at every sample step, after its particle_sample).
bool samples_gas(const AnalysisConfig& c);
/// The tasks named in c.tasks, in registry order (the order of Window::acc).
std::vector<std::unique_ptr<WindowTask>> make_window_tasks(const AnalysisConfig& c);

} // namespace pyrobed::insitu
