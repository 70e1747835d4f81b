#pragma once
// Load-balanced Cartesian cut planes (ARCHITECTURE.md §1). Pure functions, no MPI.
// The cost is a histogram on a uniform bin grid over the domain (bins are at least one
// interaction range wide, later the fluid cells: cuts always lie on bin faces). For every
// factorisation P = px*py*pz (or the one requested) the cuts along each axis split the marginal
// histogram into equal quantiles; the factorisation with the lowest max/mean block cost wins,
// ties going to the smaller cut area.
#include <array>
#include <cstdint>
#include <vector>

namespace pyrobed::decomposition {

struct CostHistogram {
    std::array<int, 3> bins{1, 1, 1};
    std::vector<double> cost; // [(z * ny + y) * nx + x]
    double at(int x, int y, int z) const {
        return cost[static_cast<std::size_t>((z * bins[1] + y) * bins[0] + x)];
    }
};

struct BalancedCuts {
    std::array<int, 3> dims{1, 1, 1};
    std::array<std::vector<int>, 3> cut_bins; // per axis dims+1 bin indices: 0 = c0 < ... = n
    double imbalance = 1.0;                   // max / mean block cost
};

/// Cuts along one axis: `parts` contiguous ranges of bins with near-equal cost, each >= min_bins
/// bins (parts * min_bins <= bins).
std::vector<int> quantile_cuts(const std::vector<double>& marginal, int parts, int min_bins = 1);

/// The best balanced decomposition of `ranks` blocks; fixed_dims entries > 0 are imposed.
/// Every block is >= min_bins[d] bins wide along an axis with several parts; factorisations that
/// do not fit are skipped; among those within
/// 2 % of the lowest imbalance the smallest internal cut area wins.
BalancedCuts balance(const CostHistogram& h, int ranks, std::array<int, 3> fixed_dims,
                     const std::array<double, 3>& extent, std::array<int, 3> min_bins = {1, 1, 1});

/// max/mean block cost of given cuts.
double imbalance_of(const CostHistogram& h, const std::array<std::vector<int>, 3>& cut_bins);

} // namespace pyrobed::decomposition
