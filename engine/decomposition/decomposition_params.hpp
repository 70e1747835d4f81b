#pragma once
#include <array>

namespace pyrobed::decomposition {

/// Load balancing of the Cartesian decomposition ([parallel]).
struct ParallelParams {
    double rebalance_threshold = 1.1; // recompute cut planes when max/mean cost exceeds it
    long rebalance_check_every = 10;  // check every N neighbour rebuilds
    std::array<int, 3> ranks_per_axis{0, 0, 0}; // 0 = chosen automatically
};

} // namespace pyrobed::decomposition
