#include "decomposition/load_balance.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace pyrobed::decomposition {

std::vector<int> quantile_cuts(const std::vector<double>& marginal, int parts, int min_bins) {
    const int n = static_cast<int>(marginal.size());
    PYROBED_VERIFY(parts >= 1 && min_bins >= 1 && parts * min_bins <= n,
                   "parts " << parts << " of >= " << min_bins << " bins, " << n << " bins");
    std::vector<double> prefix(marginal.size() + 1, 0.0);
    for (std::size_t i = 0; i < marginal.size(); ++i) prefix[i + 1] = prefix[i] + marginal[i];
    const double total = prefix.back();
    std::vector<int> cuts(static_cast<std::size_t>(parts) + 1);
    cuts[0] = 0;
    cuts[static_cast<std::size_t>(parts)] = n;
    for (int k = 1; k < parts; ++k) {
        const double target = total * k / parts;
        // nearest bin face to the target, keeping >= min_bins per part on both sides
        int c = static_cast<int>(std::lower_bound(prefix.begin(), prefix.end(), target) -
                                 prefix.begin());
        if (c > 0 && target - prefix[static_cast<std::size_t>(c - 1)] <
                         prefix[static_cast<std::size_t>(c)] - target)
            --c;
        if (total <= 0) c = static_cast<int>(static_cast<long>(n) * k / parts);
        c = std::clamp(c, cuts[static_cast<std::size_t>(k - 1)] + min_bins,
                       n - (parts - k) * min_bins);
        cuts[static_cast<std::size_t>(k)] = c;
    }
    return cuts;
}

double imbalance_of(const CostHistogram& h, const std::array<std::vector<int>, 3>& cb) {
    const int px = static_cast<int>(cb[0].size()) - 1, py = static_cast<int>(cb[1].size()) - 1,
              pz = static_cast<int>(cb[2].size()) - 1;
    std::vector<double> block(static_cast<std::size_t>(px * py * pz), 0.0);
    // block index of every bin along each axis
    std::array<std::vector<int>, 3> owner;
    for (int d = 0; d < 3; ++d) {
        owner[static_cast<std::size_t>(d)].resize(static_cast<std::size_t>(h.bins[d]));
        const auto& c = cb[static_cast<std::size_t>(d)];
        for (std::size_t b = 0; b + 1 < c.size(); ++b)
            for (int i = c[b]; i < c[b + 1]; ++i)
                owner[static_cast<std::size_t>(d)][static_cast<std::size_t>(i)] =
                    static_cast<int>(b);
    }
    double total = 0;
    for (int z = 0; z < h.bins[2]; ++z)
        for (int y = 0; y < h.bins[1]; ++y)
            for (int x = 0; x < h.bins[0]; ++x) {
                const double c = h.at(x, y, z);
                total += c;
                block[static_cast<std::size_t>((owner[2][static_cast<std::size_t>(z)] * py +
                                                owner[1][static_cast<std::size_t>(y)]) *
                                                   px +
                                               owner[0][static_cast<std::size_t>(x)])] += c;
            }
    if (total <= 0) return 1.0;
    const double mean = total / static_cast<double>(block.size());
    return *std::max_element(block.begin(), block.end()) / mean;
}

BalancedCuts balance(const CostHistogram& h, int ranks, std::array<int, 3> fixed,
                     const std::array<double, 3>& extent, std::array<int, 3> min_bins) {
    std::array<std::vector<double>, 3> marginal;
    for (int d = 0; d < 3; ++d)
        marginal[static_cast<std::size_t>(d)].assign(static_cast<std::size_t>(h.bins[d]), 0.0);
    for (int z = 0; z < h.bins[2]; ++z)
        for (int y = 0; y < h.bins[1]; ++y)
            for (int x = 0; x < h.bins[0]; ++x) {
                const double c = h.at(x, y, z);
                marginal[0][static_cast<std::size_t>(x)] += c;
                marginal[1][static_cast<std::size_t>(y)] += c;
                marginal[2][static_cast<std::size_t>(z)] += c;
            }
    // all candidates, then: the smallest cut area among those within 2 % of the best imbalance
    // (bin granularity makes exact ties rare; a thin axis must not win by a hair)
    std::vector<std::pair<BalancedCuts, double>> candidates;
    for (int px = 1; px <= ranks; ++px) {
        if (ranks % px) continue;
        for (int py = 1; py <= ranks / px; ++py) {
            if ((ranks / px) % py) continue;
            const int pz = ranks / px / py;
            const std::array<int, 3> dims{px, py, pz};
            bool ok = true;
            for (std::size_t d = 0; d < 3; ++d) {
                if (fixed[d] > 0 && fixed[d] != dims[d]) ok = false;
                if (dims[d] > 1 && dims[d] * min_bins[d] > h.bins[d]) ok = false;
            }
            if (!ok) continue;
            BalancedCuts c;
            c.dims = dims;
            for (std::size_t d = 0; d < 3; ++d)
                c.cut_bins[d] = quantile_cuts(marginal[d], dims[d], dims[d] > 1 ? min_bins[d] : 1);
            c.imbalance = imbalance_of(h, c.cut_bins);
            const double area = (px - 1) * extent[1] * extent[2] +
                                (py - 1) * extent[0] * extent[2] + (pz - 1) * extent[0] * extent[1];
            candidates.emplace_back(c, area);
        }
    }
    const bool found = !candidates.empty();
    double best_imbalance = std::numeric_limits<double>::infinity();
    for (const auto& c : candidates) best_imbalance = std::min(best_imbalance, c.first.imbalance);
    BalancedCuts best;
    double best_area = std::numeric_limits<double>::infinity();
    for (const auto& [c, area] : candidates)
        if (c.imbalance <= best_imbalance * 1.02 + 1e-12 && area < best_area) {
            best = c;
            best_area = area;
        }
    if (!found)
        throw InputError("no decomposition of " + std::to_string(ranks) +
                         " simulation ranks into blocks fits the bin grid " +
                         std::to_string(h.bins[0]) + " x " + std::to_string(h.bins[1]) + " x " +
                         std::to_string(h.bins[2]) +
                         " (each block at least 2 r_max + skin wide and, with a gas, 3 cells): "
                         "run on another number of ranks, or on a finer gas grid");
    return best;
}

} // namespace pyrobed::decomposition
