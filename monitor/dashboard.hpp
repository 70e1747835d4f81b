#pragma once
// The terminal dashboard of `pyrobed monitor RUN`: a pure text frame from a LiveStatus (plain
// ASCII, no ncurses; the caller clears the screen) and the polling loop around it.
#include "monitor/live_status.hpp"

#include <optional>
#include <ostream>
#include <string>

namespace pyrobed::monitor {

/// One frame, every line at most `width` columns (clamped to [40, 400]): header with case, state,
/// step and time; progress bar with % and ETA; speed; particle counts; imbalance and overlap;
/// analysis waits; T_p per material (heat transfer); the yields per kg converted with the
/// converted, fed and exited mass (scenes with a budget); the RTD mean per material and the
/// exit count (feeders or removal); latest checkpoint; each task's scalars and its profile as a
/// horizontal bar chart (at most 16 rows; longer profiles are averaged in groups). `age_seconds`:
/// how long ago the status was written (shown, and flagged when a running job has not updated for 2
/// min).
std::string render_dashboard(const LiveStatus& status, int width,
                             std::optional<double> age_seconds = std::nullopt);

/// "45s", "2m 05s", "1h 02m", "3d 04h"; "--" for negative or non-finite values.
std::string format_duration(double seconds);

/// RUN/live/status.json
std::string status_path(const std::string& run_dir);

/// Columns of the terminal on stdout (TIOCGWINSZ), else $COLUMNS, else 100.
int terminal_width();

/// `pyrobed monitor RUN [--once] [--refresh S]`. once: prints one frame and returns 0, or prints
/// "no status yet: PATH" and returns 1. Otherwise clears the screen (ANSI) and redraws every
/// `refresh_seconds` until the state is final, then returns 0; a missing file is waited for, an
/// unreadable one is shown and polled again. InputError for refresh_seconds <= 0, and (once)
/// for a malformed status file. A run under a Slurm job chain (RUN/chain.json, monitor/chain.hpp)
/// gets the chain's lines below each frame (jobs, exit codes, squeue states), and the loop ends
/// only when the chain has ended too.
int run_monitor(const std::string& run_dir, bool once, double refresh_seconds, std::ostream& out);

} // namespace pyrobed::monitor
