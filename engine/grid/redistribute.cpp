#include "grid/redistribute.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <array>

namespace pyrobed::grid {

namespace {

CellBox intersect(const CellBox& a, const CellBox& b) {
    CellBox c;
    for (std::size_t d = 0; d < 3; ++d) {
        c.lo[d] = std::max(a.lo[d], b.lo[d]);
        c.hi[d] = std::max(c.lo[d], std::min(a.hi[d], b.hi[d]));
    }
    return c;
}

} // namespace

void redistribute(const std::vector<const Field*>& from, const std::vector<Field*>& to) {
    PYROBED_VERIFY(from.size() == to.size(),
                   "redistribute: " << from.size() << " fields to " << to.size());
    if (from.empty()) return;
    const MPI_Comm comm = from[0]->layout().comm();
    int size = 1;
    MPI_Comm_size(comm, &size);
    const std::size_t nf = from.size(), ranks = static_cast<std::size_t>(size);
    // every rank's old and new owned box of every field: 12 ints per field
    std::vector<int> mine(12 * nf), all(12 * nf * ranks);
    for (std::size_t q = 0; q < nf; ++q) {
        PYROBED_VERIFY(from[q]->stagger() == to[q]->stagger() &&
                           from[q]->layout().geometry().n == to[q]->layout().geometry().n,
                       "redistribute: field " << q << " changes its grid or staggering");
        for (std::size_t d = 0; d < 3; ++d) {
            mine[12 * q + d] = from[q]->owned().lo[d];
            mine[12 * q + 3 + d] = from[q]->owned().hi[d];
            mine[12 * q + 6 + d] = to[q]->owned().lo[d];
            mine[12 * q + 9 + d] = to[q]->owned().hi[d];
        }
    }
    MPI_Allgather(mine.data(), static_cast<int>(mine.size()), MPI_INT, all.data(),
                  static_cast<int>(mine.size()), MPI_INT, comm);
    auto box = [&](std::size_t r, std::size_t q, bool new_box) {
        CellBox b;
        const std::size_t o = 12 * (nf * r + q) + (new_box ? 6 : 0);
        for (std::size_t d = 0; d < 3; ++d) b.lo[d] = all[o + d], b.hi[d] = all[o + 3 + d];
        return b;
    };
    std::vector<int> send_count(ranks, 0), recv_count(ranks, 0), send_off(ranks + 1, 0),
        recv_off(ranks + 1, 0);
    std::vector<double> send;
    for (std::size_t r = 0; r < ranks; ++r) {
        for (std::size_t q = 0; q < nf; ++q) {
            const Field& f = *from[q];
            Field::for_each(intersect(f.owned(), box(r, q, true)),
                            [&](int i, int j, int k) { send.push_back(f(i, j, k)); });
            recv_count[r] += static_cast<int>(intersect(box(r, q, false), to[q]->owned()).cells());
        }
        send_off[r + 1] = static_cast<int>(send.size());
        send_count[r] = send_off[r + 1] - send_off[r];
        recv_off[r + 1] = recv_off[r] + recv_count[r];
    }
    std::vector<double> recv(static_cast<std::size_t>(recv_off[ranks]));
    MPI_Alltoallv(send.data(), send_count.data(), send_off.data(), MPI_DOUBLE, recv.data(),
                  recv_count.data(), recv_off.data(), MPI_DOUBLE, comm);
    for (std::size_t r = 0; r < ranks; ++r) {
        std::size_t at = static_cast<std::size_t>(recv_off[r]);
        for (std::size_t q = 0; q < nf; ++q) {
            Field& f = *to[q];
            Field::for_each(intersect(box(r, q, false), f.owned()),
                            [&](int i, int j, int k) { f(i, j, k) = recv[at++]; });
        }
    }
}

} // namespace pyrobed::grid
