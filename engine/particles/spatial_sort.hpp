#pragma once
// Spatial sorting: owned particles reordered by cell (z, y, x) so that neighbours are close in
// memory (fewer cache misses in the pair loop). Stable counting sort: deterministic.
#include "particles/particle_store.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pyrobed::particles {

inline std::vector<std::size_t> spatial_order(const ParticleStore& p, const Vec3& lo,
                                              const Vec3& hi, double cell) {
    int nc[3];
    for (int d = 0; d < 3; ++d)
        nc[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / cell)));
    const std::size_t n = p.n_owned();
    std::vector<std::size_t> key(n);
    const std::size_t ncell = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
    std::vector<std::size_t> count(ncell + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        int c[3];
        for (int d = 0; d < 3; ++d)
            c[d] = std::clamp(static_cast<int>((p.x[i][d] - lo[d]) / (hi[d] - lo[d]) * nc[d]), 0,
                              nc[d] - 1);
        key[i] = static_cast<std::size_t>((c[2] * nc[1] + c[1]) * nc[0] + c[0]);
        ++count[key[i] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[count[key[i]]++] = i;
    return order;
}

} // namespace pyrobed::particles
