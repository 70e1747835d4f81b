#pragma once
// The run service (ARCHITECTURE.md §5-§7): everything around the physics that makes a multi-week
// run safe and watchable. On simulation ranks it drives the Simulation and, after each step,
// streams records to the analysis link, writes checkpoints on their triggers and feeds the live
// status; on analysis ranks it runs the analysis server (records -> results, VTK, status.json).
//
//   RUN/case.toml  log.txt  summary.json
//   RUN/checkpoints/checkpoint_<step>.h5   (newest N kept; emergency_<step>.h5 after a failure)
//   RUN/analysis/analysis.h5 + <task>.csv
//   RUN/vtk/particles.pvd, particles_<step>.pvtp, particles_<step>/piece_<k>.vtp
//   RUN/live/status.json
#include "base/mpi_env.hpp"
#include "simulation/case.hpp"

#include <string>

namespace pyrobed::service {

struct RunOptions {
    std::string run_dir;
    double max_hours = 0; // stop with a checkpoint at 0.99 x this wall time; 0 = no limit
    bool resume = false;  // continue from the newest valid checkpoint in run_dir/checkpoints
    // resume only: drop the checkpoint's analysis state and start the analysis afresh at the
    // resume step (after a change of the analysis configuration); the old results are kept
    // in run_dir/analysis.until_<step>/
    bool restart_analysis = false;
};

enum class RunEnd {
    finished,              // reached time.steps
    stopped_for_checkpoint // signal or --max-hours: checkpoint written, resume to continue
};

/// The analysis tasks the case runs (analysis.tasks resolved against the scene's default set),
/// in the order written (the results follow the registry order). Throws InputError naming the
/// entry's file:line:col for a name that is unknown or does not apply to the scene. Configures the
/// particle record kinds (as run_case()).
std::vector<std::string> analysis_tasks(const simulation::Case& c);

/// Collective over the world (simulation and analysis ranks). Throws InputError,
/// NumericalError (after an emergency checkpoint) or checkpoint::CheckpointError.
RunEnd run_case(const simulation::Case& c, const Comms& comms, const RunOptions& options);

} // namespace pyrobed::service
