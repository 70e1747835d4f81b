#include "grid/halo.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <vector>

namespace pyrobed::grid {
namespace {

constexpr int tag_base = 7300; // 7300 + 2 axis + (0: travels down, 1: travels up)

/// The slab of `f` along axis a: [lo, hi) on a, the whole stored range on the other axes.
CellBox slab(const Field& f, int a, int lo, int hi) {
    CellBox b = f.allocated();
    b.lo[static_cast<std::size_t>(a)] = lo;
    b.hi[static_cast<std::size_t>(a)] = hi;
    return b;
}

// Slabs along axis a (owned cells [lo, hi), ghost width g, s = 1 for faces normal to a).
struct Slabs {
    CellBox inner_low, inner_high, ghost_low, ghost_high;
};
Slabs slabs(const Field& f, int a) {
    const auto& own = f.layout().owned_cells();
    const int lo = own.lo[static_cast<std::size_t>(a)], hi = own.hi[static_cast<std::size_t>(a)];
    const int g = f.ghost_width(), s = f.normal_axis() == a ? 1 : 0;
    return {slab(f, a, lo, lo + g + s), slab(f, a, hi - g, hi), slab(f, a, lo - g, lo),
            slab(f, a, hi, hi + g + s)};
}

void pack(const Field& f, const CellBox& b, std::vector<double>& buf) {
    buf.resize(static_cast<std::size_t>(b.cells()));
    std::size_t n = 0;
    for (int k = b.lo[2]; k < b.hi[2]; ++k)
        for (int j = b.lo[1]; j < b.hi[1]; ++j) {
            const double* row = f.data() + f.index(b.lo[0], j, k);
            std::copy(row, row + b.extent(0), buf.data() + n);
            n += static_cast<std::size_t>(b.extent(0));
        }
}

template <bool add> void unpack(Field& f, const CellBox& b, const std::vector<double>& buf) {
    std::size_t n = 0;
    for (int k = b.lo[2]; k < b.hi[2]; ++k)
        for (int j = b.lo[1]; j < b.hi[1]; ++j) {
            double* row = f.data() + f.index(b.lo[0], j, k);
            for (int i = 0; i < b.extent(0); ++i) {
                if constexpr (add)
                    row[i] += buf[n++];
                else
                    row[i] = buf[n++];
            }
        }
}

void zero(Field& f, const CellBox& b) {
    Field::for_each(b, [&](int i, int j, int k) { f(i, j, k) = 0.0; });
}

/// One stage along axis a: send[0] to the lower neighbour, send[1] to the upper one; receive
/// into recv[1] from the upper neighbour and recv[0] from the lower one.
template <bool add>
void stage(Field& f, int a, const std::array<CellBox, 2>& send, const std::array<CellBox, 2>& recv,
           bool zero_sent) {
    const Layout& L = f.layout();
    const int down = L.neighbor(a, -1), up = L.neighbor(a, +1);
    if (down < 0 && up < 0) return;
    std::array<std::vector<double>, 2> sbuf, rbuf;
    std::array<MPI_Request, 4> req{};
    int nreq = 0;
    // A message that travels down carries tag +0 and is received from the upper neighbour.
    if (up >= 0) {
        rbuf[1].resize(static_cast<std::size_t>(recv[1].cells()));
        MPI_Irecv(rbuf[1].data(), static_cast<int>(rbuf[1].size()), MPI_DOUBLE, up,
                  tag_base + 2 * a, L.comm(), &req[static_cast<std::size_t>(nreq++)]);
    }
    if (down >= 0) {
        rbuf[0].resize(static_cast<std::size_t>(recv[0].cells()));
        MPI_Irecv(rbuf[0].data(), static_cast<int>(rbuf[0].size()), MPI_DOUBLE, down,
                  tag_base + 2 * a + 1, L.comm(), &req[static_cast<std::size_t>(nreq++)]);
    }
    if (down >= 0) {
        pack(f, send[0], sbuf[0]);
        MPI_Isend(sbuf[0].data(), static_cast<int>(sbuf[0].size()), MPI_DOUBLE, down,
                  tag_base + 2 * a, L.comm(), &req[static_cast<std::size_t>(nreq++)]);
    }
    if (up >= 0) {
        pack(f, send[1], sbuf[1]);
        MPI_Isend(sbuf[1].data(), static_cast<int>(sbuf[1].size()), MPI_DOUBLE, up,
                  tag_base + 2 * a + 1, L.comm(), &req[static_cast<std::size_t>(nreq++)]);
    }
    if (zero_sent) {
        if (down >= 0) zero(f, send[0]);
        if (up >= 0) zero(f, send[1]);
    }
    MPI_Waitall(nreq, req.data(), MPI_STATUSES_IGNORE);
    if (up >= 0) unpack<add>(f, recv[1], rbuf[1]);
    if (down >= 0) unpack<add>(f, recv[0], rbuf[0]);
}

} // namespace

void exchange(Field& f) {
    for (int a = 0; a < 3; ++a) {
        const Slabs s = slabs(f, a);
        stage<false>(f, a, {s.inner_low, s.inner_high}, {s.ghost_low, s.ghost_high}, false);
    }
}

void reverse_sum(Field& f) {
    for (int a = 2; a >= 0; --a) {
        const Slabs s = slabs(f, a);
        stage<true>(f, a, {s.ghost_low, s.ghost_high}, {s.inner_low, s.inner_high}, true);
    }
}

} // namespace pyrobed::grid
