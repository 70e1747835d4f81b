#include "grid/redistribute.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <array>
#include <mpi.h>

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

/// Calls row(j, k, length) for every x-row (j, k) of box b (none for an empty box).
template <class Row> void for_each_row(const CellBox& b, Row row) {
    if (b.cells() == 0) return;
    for (int k = b.lo[2]; k < b.hi[2]; ++k)
        for (int j = b.lo[1]; j < b.hi[1]; ++j) row(j, k, static_cast<std::size_t>(b.extent(0)));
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
    // this rank's own part is copied directly, the rest goes through one MPI_Alltoallv; both
    // copy whole x-rows
    int me = 0;
    MPI_Comm_rank(comm, &me);
    const auto self = static_cast<std::size_t>(me);
    for (std::size_t q = 0; q < nf; ++q) {
        const CellBox b = intersect(from[q]->owned(), to[q]->owned());
        const Field& src = *from[q];
        Field& dst = *to[q];
        for_each_row(b, [&](int j, int k, std::size_t n) {
            const double* in = src.data() + src.index(b.lo[0], j, k);
            std::copy(in, in + n, dst.data() + dst.index(b.lo[0], j, k));
        });
    }
    std::vector<int> send_count(ranks, 0), recv_count(ranks, 0), send_off(ranks + 1, 0),
        recv_off(ranks + 1, 0);
    std::size_t total = 0;
    for (std::size_t r = 0; r < ranks; ++r)
        for (std::size_t q = 0; q < nf; ++q)
            if (r != self)
                total +=
                    static_cast<std::size_t>(intersect(from[q]->owned(), box(r, q, true)).cells());
    std::vector<double> send;
    send.reserve(total);
    for (std::size_t r = 0; r < ranks; ++r) {
        for (std::size_t q = 0; q < nf; ++q) {
            if (r == self) continue;
            const Field& f = *from[q];
            const CellBox b = intersect(f.owned(), box(r, q, true));
            for_each_row(b, [&](int j, int k, std::size_t n) {
                const double* row = f.data() + f.index(b.lo[0], j, k);
                send.insert(send.end(), row, row + n);
            });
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
        if (r == self) continue;
        const double* at = recv.data() + recv_off[r];
        for (std::size_t q = 0; q < nf; ++q) {
            Field& f = *to[q];
            const CellBox b = intersect(box(r, q, false), f.owned());
            for_each_row(b, [&](int j, int k, std::size_t n) {
                std::copy(at, at + n, f.data() + f.index(b.lo[0], j, k));
                at += n;
            });
        }
    }
}

} // namespace pyrobed::grid
