#pragma once
// Shared helpers of the checkpoint tests: a per-test directory on every rank, and raw-file
// surgery (byte flips, truncation) done by rank 0 between barriers.
#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace pyrobed::checkpoint::test {

/// A fresh directory, the same path on every rank; removed (by rank 0) at scope exit.
class TempDir {
public:
    explicit TempDir(MPI_Comm comm = MPI_COMM_WORLD);
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::string operator/(const std::string& name) const { return (m_path / name).string(); }

private:
    MPI_Comm m_comm;
    std::filesystem::path m_path;
};

int world_rank();
int world_size();

/// File offset of the middle of chunk `chunk` of `dataset` (rank 0 only; serial HDF5 open).
std::uint64_t chunk_middle_offset(const std::string& file, const std::string& dataset,
                                  unsigned chunk);
/// XOR of one byte at `offset` (rank 0 only).
void flip_byte(const std::string& file, std::uint64_t offset);

} // namespace pyrobed::checkpoint::test
