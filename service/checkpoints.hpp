#pragma once
// Writing and reading whole checkpoints (ARCHITECTURE.md §6, docs/checkpoint-format.md): one HDF5
// file per checkpoint in RUN/checkpoints/, every registered section, the resolved case, written
// atomically and rotated; reading takes the newest file that verifies.
#include "service/state_registry.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace pyrobed::service {

struct CheckpointWrite {
    std::filesystem::path path;
    double seconds = 0;
    std::uintmax_t bytes = 0;
    std::vector<std::filesystem::path> removed; // rotated out
};

/// Collective over the simulation ranks: writes checkpoint_<step>.h5 in `dir` from every section,
/// then keeps the newest `keep`. A failure throws checkpoint::CheckpointError on every rank and
/// leaves the older checkpoints untouched.
CheckpointWrite write_checkpoint(const std::filesystem::path& dir, std::int64_t step, double time,
                                 const StateRegistry& registry, const std::string& case_toml,
                                 int keep, MPI_Comm comm);

/// Collective: loads `file` into every section (the file must verify: see find_newest_valid).
void read_checkpoint(const std::filesystem::path& file, const StateRegistry& registry,
                     MPI_Comm comm);

/// The resolved case text stored in a checkpoint (local read on every rank, collective open).
std::string checkpoint_case_text(const std::filesystem::path& file, MPI_Comm comm);

} // namespace pyrobed::service
