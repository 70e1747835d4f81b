#include "base/signals.hpp"

#include <csignal>

namespace pyrobed {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
    g_signal = sig;
}
} // namespace

void install_stop_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART; // MPI and file I/O calls continue after the handler
    sigaction(SIGUSR1, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

int pending_stop_signal() {
    return g_signal;
}

void clear_stop_signal() {
    g_signal = 0;
}

const char* signal_name(int sig) {
    switch (sig) {
    case SIGUSR1:
        return "SIGUSR1";
    case SIGTERM:
        return "SIGTERM";
    case 0:
        return "none";
    default:
        return "signal";
    }
}

} // namespace pyrobed
