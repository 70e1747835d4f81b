#include "base/agreed_failure.hpp"

#include "base/error.hpp"

#include <cstdlib>
#include <string>

namespace pyrobed {

int failure_vote(MPI_Comm comm, bool failed) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    return failed ? rank : size;
}

void raise_failure_of(MPI_Comm comm, int first_failing, const std::string& local_message) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    if (first_failing >= size) return;
    std::string msg = local_message;
    if (size > 1) {
        int len = static_cast<int>(msg.size());
        MPI_Bcast(&len, 1, MPI_INT, first_failing, comm);
        msg.resize(static_cast<std::size_t>(len));
        MPI_Bcast(msg.data(), len, MPI_CHAR, first_failing, comm);
    }
    throw NumericalError(msg);
}

void agree_failure(MPI_Comm comm, const std::string& local_message) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    int first = failure_vote(comm, !local_message.empty());
    if (size > 1) MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm);
    raise_failure_of(comm, first, local_message);
}

void raise_agreed(MPI_Comm comm, const std::string& local_message, const std::string& fallback) {
    agree_failure(comm, local_message);
    throw NumericalError(fallback);
}

std::int64_t fault_injection_step(std::string_view site, MPI_Comm comm) {
    const char* env = std::getenv("PYROBED_FAULT_INJECT");
    if (env == nullptr || *env == '\0') return -1;
    const std::string spec = env;
    const auto bad = [&] {
        return InputError("PYROBED_FAULT_INJECT = '" + spec +
                          "': expected '<site>:rank=<r>:step=<n>' (test-only fault "
                          "injection, docs/long-runs.md), e.g. 'gas_fraction:rank=1:step=20'");
    };
    const auto c1 = spec.find(':');
    const auto c2 = c1 == std::string::npos ? c1 : spec.find(':', c1 + 1);
    if (c2 == std::string::npos || spec.compare(c1 + 1, 5, "rank=") != 0 ||
        spec.compare(c2 + 1, 5, "step=") != 0)
        throw bad();
    long rank = 0;
    long long step = 0;
    try {
        std::size_t used = 0;
        const std::string r = spec.substr(c1 + 6, c2 - c1 - 6), s = spec.substr(c2 + 6);
        rank = std::stol(r, &used);
        if (used != r.size()) throw bad();
        step = std::stoll(s, &used);
        if (used != s.size() || rank < 0 || step < 0) throw bad();
    } catch (const std::logic_error&) { // std::invalid_argument, std::out_of_range
        throw bad();
    }
    int me = 0;
    MPI_Comm_rank(comm, &me);
    if (spec.compare(0, c1, site) != 0 || rank != me) return -1;
    return step;
}

} // namespace pyrobed
