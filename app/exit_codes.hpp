#pragma once
// Exit codes of `pyrobed` (docs/exit-codes.md).
namespace pyrobed::app {
inline constexpr int exit_ok = 0;          // finished
inline constexpr int exit_usage = 1;       // bad command line (CLI11)
inline constexpr int exit_input_error = 2; // bad case file, --set, input data or check failed
inline constexpr int exit_numerical = 3;   // numerical failure (NaN, overlap, escape)
inline constexpr int exit_internal = 4;    // internal error (a bug: please report)
inline constexpr int exit_checkpointed =
    5; // stopped with a checkpoint (signal, --max-hours): resume
inline constexpr int exit_checkpoint_failed = 6; // a checkpoint could not be written or read
} // namespace pyrobed::app
