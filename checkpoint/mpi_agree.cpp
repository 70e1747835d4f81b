#include "checkpoint/mpi_agree.hpp"

#include <climits>
#include <cstdint>

namespace pyrobed::checkpoint {

std::optional<std::string> agree_on_error(MPI_Comm comm, const std::string& local_error) {
    int rank = 0;
    int size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const int mine = local_error.empty() ? INT_MAX : rank;
    int first = INT_MAX;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
    if (first == INT_MAX) return std::nullopt;
    std::string message = broadcast_string(comm, local_error, first);
    if (size > 1) message += " (reported by rank " + std::to_string(first) + ")";
    return message;
}

std::string broadcast_string(MPI_Comm comm, const std::string& text, int root) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::uint64_t n = rank == root ? text.size() : 0;
    MPI_Bcast(&n, 1, MPI_UINT64_T, root, comm);
    std::string out = rank == root ? text : std::string(n, '\0');
    if (n > 0) MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, root, comm);
    return out;
}

std::vector<std::string> allgather_strings(MPI_Comm comm, const std::vector<std::string>& items) {
    // Each string as <length><bytes>: no separator that could occur in a message.
    std::string packed;
    for (const std::string& s : items) {
        const std::uint64_t n = s.size();
        packed.append(reinterpret_cast<const char*>(&n), sizeof n);
        packed += s;
    }
    int size = 1;
    MPI_Comm_size(comm, &size);
    const int mine = static_cast<int>(packed.size());
    std::vector<int> counts(static_cast<std::size_t>(size));
    MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    std::vector<int> displs(counts.size(), 0);
    std::int64_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
        displs[r] = static_cast<int>(total);
        total += counts[r];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(packed.data(), mine, MPI_CHAR, all.data(), counts.data(), displs.data(),
                   MPI_CHAR, comm);
    std::vector<std::string> out;
    for (std::size_t pos = 0; pos + sizeof(std::uint64_t) <= all.size();) {
        std::uint64_t n = 0;
        all.copy(reinterpret_cast<char*>(&n), sizeof n, pos);
        pos += sizeof n;
        out.push_back(all.substr(pos, n));
        pos += n;
    }
    return out;
}

} // namespace pyrobed::checkpoint
