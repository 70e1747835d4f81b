#pragma once
// Shared set-up for the grid and pressure tests: cell-aligned decompositions with uneven cut
// planes from a particle histogram piled towards the low corner (like a settled bed).
#include "grid/layout.hpp"
#include "support/mpi_world.hpp"

#include <mpi.h>

#include <array>
#include <cstdint>
#include <vector>

namespace pyrobed::grid::test {

/// Every factorisation px * py * pz = P.
inline std::vector<std::array<int, 3>> factorisations(int P) {
    std::vector<std::array<int, 3>> f;
    for (int px = 1; px <= P; ++px)
        for (int py = 1; px * py <= P; ++py)
            if (P % (px * py) == 0) f.push_back({px, py, P / (px * py)});
    return f;
}

/// Deterministic points in the domain, dense near lo (x ~ u², z ~ w³).
inline std::vector<Vec3> piled_points(const GridGeometry& g, int n) {
    std::vector<Vec3> x;
    std::uint64_t s = 0x9E3779B97F4A7C15ull;
    auto next = [&] {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        return static_cast<double>(s >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < n; ++i) {
        const double u = next(), v = next(), w = next();
        x.push_back({g.lo.x + (g.hi.x - g.lo.x) * u * u, g.lo.y + (g.hi.y - g.lo.y) * v,
                     g.lo.z + (g.hi.z - g.lo.z) * w * w * w});
    }
    return x;
}

/// A cell-aligned decomposition of comm with uneven cuts (dims fixed when given).
inline decomposition::Decomposition uneven(const GridGeometry& g, std::array<bool, 3> periodic,
                                           MPI_Comm comm, std::array<int, 3> dims = {0, 0, 0},
                                           int min_block_cells = 3) {
    auto dec = make_decomposition(g, periodic, 0.0, comm, min_block_cells);
    const auto pts = piled_points(g, 20000);
    const auto h = dec.histogram(pts, pts.size(), false); // same points on every rank
    dec.set_cuts(dec.plan(h, dims));
    return dec;
}

using testing::world_rank;
using testing::world_size;

} // namespace pyrobed::grid::test
