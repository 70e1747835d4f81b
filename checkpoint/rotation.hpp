#pragma once
// Checkpoint rotation and discovery. Files are DIR/checkpoint_<step, 12 digits>.h5; a Writer
// writes DIR/checkpoint_<step>.h5.tmp and renames it on commit, so a file with the final name is
// complete unless damaged later. ".tmp" files are never candidates for a restart.
#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::checkpoint {

struct CheckpointFile {
    std::filesystem::path path;
    std::int64_t step = 0;
};

/// DIR/checkpoint_000000001000.h5 for step 1000 (more digits if the step needs them).
std::filesystem::path checkpoint_path(const std::filesystem::path& dir, std::int64_t step);

/// The step of a file named like checkpoint_path() produces, or nullopt (also for ".tmp").
std::optional<std::int64_t> checkpoint_step(const std::filesystem::path& file);

/// Local: the checkpoint files of `dir`, newest (highest step) first; none if `dir` is missing.
std::vector<CheckpointFile> list_checkpoints(const std::filesystem::path& dir);

/// Collective (rank 0 works, the others wait): removes all but the newest `keep_n` checkpoint
/// files and every stale checkpoint_*.h5.tmp. Call after a commit, never while a Writer on the
/// same directory is open. Returns the removed paths (on every rank). keep_n >= 1.
std::vector<std::filesystem::path> prune(const std::filesystem::path& dir, int keep_n,
                                         MPI_Comm comm);

struct SkippedCheckpoint {
    std::filesystem::path path;
    std::string reason;
};

struct NewestValid {
    std::optional<CheckpointFile> found;    ///< nullopt: no checkpoint verifies
    std::vector<SkippedCheckpoint> skipped; ///< newer files that failed, newest first
};

/// Collective: tries the checkpoints of `dir` newest first (listed on rank 0) with Reader and
/// Reader::verify(); returns the first that verifies and the reasons for those skipped.
NewestValid find_newest_valid(const std::filesystem::path& dir, MPI_Comm comm);

} // namespace pyrobed::checkpoint
