#pragma once
// Failures that every rank agrees on. A check that only one rank can make (a cell of its block,
// a particle it owns) must not throw in the middle of collective code: the other ranks would
// wait for it in the next halo exchange or reduction and the job would hang. Such a check
// records its problem in a LocalFailure (the first message wins), lets the rank go on through
// the collectives of its phase with safe values, and the phase ends at an agreement point:
// agree_failure(), one collective that throws NumericalError on every rank, carrying the
// message of the lowest failing rank, when any rank has a problem. Every NumericalError that
// leaves the engine is therefore raised on every simulation rank at the same point
// (docs/long-runs.md, "Failures").
//
// Test-only fault injection (docs/long-runs.md): the environment variable
// PYROBED_FAULT_INJECT="<site>:rank=<r>:step=<n>" makes rank r of the simulation fail at the
// check named <site> at the first occasion at or after DEM step n. Read once; unset, it costs
// one integer comparison where a site is checked.
#include <mpi.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace pyrobed {

/// A rank-local numerical problem waiting for the next agreement point.
class LocalFailure {
public:
    /// Keep the first problem only (later ones are usually its consequences).
    void record(std::string message) {
        if (m_message.empty())
            m_message = message.empty() ? "numerical failure" : std::move(message);
    }
    bool failed() const { return !m_message.empty(); }
    const std::string& message() const { return m_message; }
    void clear() { m_message.clear(); }

private:
    std::string m_message;
};

/// Collective over comm: when some rank passes a non-empty local_message, throws NumericalError
/// on every rank with the message of the lowest such rank; otherwise returns. Cost without a
/// failure: one MPI_Allreduce of one int (nothing on a 1-rank comm); with one, two MPI_Bcast
/// more.
void agree_failure(MPI_Comm comm, const std::string& local_message);
inline void agree_failure(MPI_Comm comm, const LocalFailure& f) {
    agree_failure(comm, f.message());
}

/// The piggyback form: a rank's vote in an MPI_MIN reduction that the caller already makes
/// (its rank when it failed, the comm size otherwise) ...
int failure_vote(MPI_Comm comm, bool failed);
/// ... and, on every rank, with the reduced vote: returns when nobody failed, otherwise throws
/// NumericalError with the message of rank `first_failing` (two MPI_Bcast). Collective when
/// first_failing < comm size.
void raise_failure_of(MPI_Comm comm, int first_failing, const std::string& local_message);

/// The failure path of a check whose outcome every rank already knows (a reduced count, a
/// global norm): throws NumericalError on every rank with the lowest non-empty local message,
/// or `fallback` when no rank has one. Collective.
[[noreturn]] void raise_agreed(MPI_Comm comm, const std::string& local_message,
                               const std::string& fallback);

/// Test-only fault injection at the check named `site` (see above): the DEM step from which
/// this rank of comm fails there, or -1 (the variable is unset, names another site or another
/// rank). A malformed variable is an InputError naming it.
std::int64_t fault_injection_step(std::string_view site, MPI_Comm comm);

} // namespace pyrobed
