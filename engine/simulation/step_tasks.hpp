#pragma once
// The step as a table of tasks (ARCHITECTURE.md §3). Simulation builds the table for its scene
// once (Simulation::build_tasks: one line per task, in the order they run); step() runs the due
// ones in order, each under its timer. A scene without gas, heat or walls has no such tasks, and
// the log prints the scene's table at the start of a run.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pyrobed::simulation {

enum class Cadence {
    every_step,    // every DEM step
    at_list_build, // when the step's vote asks for a neighbour-list rebuild
    every_n_steps, // when the step count (after this step) is a multiple of `every`
};

struct StepTask {
    std::string name; // what it does, e.g. "drag", "pressure"
    Cadence cadence = Cadence::every_step;
    std::int64_t every = 1;   // every_n_steps
    std::string cadence_name; // "every step", "every fluid step (10 steps)", ...
    std::string needs;        // the scene feature that brings it: "particles", "gas", "heat", ...
    int timer = -1;           // TaskTimers id; -1: untimed (the clock)
    std::function<void()> run;
};

/// The table as the log shows it: one line per task, name, cadence, timer and feature.
std::string describe_tasks(const std::vector<StepTask>& tasks,
                           const std::vector<std::string>& timer_names);

} // namespace pyrobed::simulation
