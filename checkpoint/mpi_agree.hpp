#pragma once
// Collective agreement on failures, and string exchange. Every function here is collective over
// `comm` and never throws from inside an MPI call, so a failure seen by one rank becomes the same
// exception on every rank instead of a hang in the next collective.
#include <mpi.h>

#include <optional>
#include <string>
#include <vector>

namespace pyrobed::checkpoint {

/// All ranks pass their local error ("" = none). Returns the message of the lowest failing rank
/// on every rank, or nullopt if no rank failed.
std::optional<std::string> agree_on_error(MPI_Comm comm, const std::string& local_error);

/// `text` of rank `root`, on every rank.
std::string broadcast_string(MPI_Comm comm, const std::string& text, int root = 0);

/// The concatenation of every rank's `items`, in rank order, on every rank.
std::vector<std::string> allgather_strings(MPI_Comm comm, const std::vector<std::string>& items);

} // namespace pyrobed::checkpoint
