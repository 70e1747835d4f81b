#pragma once
// Stop requests from the batch system (ARCHITECTURE.md §6): SIGUSR1 and SIGTERM set a flag that
// the run loop polls at step boundaries (the handler itself only stores the signal number).
// mpirun forwards SIGUSR1 to every rank; it answers SIGTERM by killing the job after a short
// grace period, so SIGUSR1 is the signal to use (docs/long-runs.md).
namespace pyrobed {

/// Install the handlers for SIGUSR1 and SIGTERM (idempotent).
void install_stop_signal_handlers();
/// The signal received since the last clear (0 = none).
int pending_stop_signal();
void clear_stop_signal();
/// "SIGUSR1", "SIGTERM" or the number.
const char* signal_name(int sig);

} // namespace pyrobed
