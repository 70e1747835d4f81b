#pragma once
// The residence tasks (docs/insitu.md, "Tasks") of scenes with feeders or removal, from their
// exit_event records (dense_bed_escapes: particle_sample):
// - dense_bed_residence (Hu et al. 2019, Table 5): per material the time each exited particle
//   spent in the dense bed before its centre first rose above analysis.dense_bed_height_m,
//   dense_bed_exit_time - birth_time: histogram (rtd_bins on [0, rtd_max_s) + overflow), count,
//   mean and variance, and the count of exited particles that never left the dense bed.
//   Available only when the case sets analysis.dense_bed_height_m (the simulation then keeps the
//   per-particle field dense_bed_exit_time, docs/feeding.md).
// - dense_bed_escapes: the same quantity from the particle_sample records, each particle
//   counted at the first sample at or after its crossing (so also the particles that have
//   left the dense bed but not yet the reactor); needs c.dt_s.
// - exit_position_residence (Fig. 7): per material the residence time at exit against the exit
//   x and against the feed position along c.feed_axis (the feed_x/y/z field): per position bin
//   (position_bins across the domain, and across [feed_min, feed_max)) the count, mean and
//   variance, and the 2D histogram (position bin, residence bin: position_rt_bins on
//   [0, rtd_max_s) + overflow).
// All keep exact fixed-point sums per window (exact.hpp), and report the totals over all closed
// windows besides the windows.
#include "insitu/window_tasks.hpp"

#include <memory>
#include <string>
#include <vector>

namespace pyrobed::insitu {

std::unique_ptr<WindowTask> make_dense_bed_residence(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_dense_bed_escapes(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_exit_position_residence(const AnalysisConfig& c);

/// The exit_event columns each task reads beyond the core ones.
inline constexpr const char* dense_bed_exit_column = "dense_bed_exit_time";
/// The feed-position column of axis 0, 1, 2: feed_x, feed_y, feed_z.
inline const char* feed_column(int axis) {
    return axis == 1 ? "feed_y" : (axis == 2 ? "feed_z" : "feed_x");
}

/// The residence tasks that apply by default (scenes with exit events): exit_position_residence
/// when the exit events carry the feed column of c.feed_axis, dense_bed_residence when
/// c.dense_bed_height_m is set too, and dense_bed_escapes when also the samples carry the field and
/// c.dt_s > 0.
std::vector<std::string> residence_default_tasks(const AnalysisConfig& c);
/// validate()'s part for these tasks: the keys, and the task without the key or the columns.
void validate_residence_keys(const AnalysisConfig& c);
/// fingerprint()'s part: the keys that fix the meaning of these tasks' accumulators.
std::string residence_fingerprint(const AnalysisConfig& c);

} // namespace pyrobed::insitu
