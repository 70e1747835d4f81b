#include "particles/close_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace pyrobed::particles {
namespace {

/// Separation of b from a along axis d, the minimum image on a periodic axis of length L.
double separation(double xa, double xb, bool periodic, double L) {
    double s = xb - xa;
    if (periodic && L > 0) s -= L * std::nearbyint(s / L);
    return s;
}

/// The pair (a, b) when its overlap ratio exceeds min_ratio (coincident: always).
bool test_pair(const std::vector<Vec3>& x, const std::vector<double>& r, const PairBox& box,
               std::size_t a, std::size_t b, double min_ratio, OverlapPair& out) {
    double d2 = 0;
    for (int d = 0; d < 3; ++d) {
        const double s = separation(x[a][d], x[b][d], box.periodic[static_cast<std::size_t>(d)],
                                    box.hi[d] - box.lo[d]);
        d2 += s * s;
    }
    const double reach = r[a] + r[b];
    if (!(d2 < reach * reach)) return false;
    const double dist = std::sqrt(d2);
    const double ratio = (reach - dist) / (2 * std::min(r[a], r[b]));
    if (!(ratio > min_ratio) && dist > 0) return false;
    out = {std::min(a, b), std::max(a, b), dist, ratio};
    return true;
}

void sort_pairs(std::vector<OverlapPair>& pairs) {
    std::sort(pairs.begin(), pairs.end(), [](const OverlapPair& p, const OverlapPair& q) {
        return p.a != q.a ? p.a < q.a : p.b < q.b;
    });
}

} // namespace

std::vector<OverlapPair> find_overlapping_pairs(const std::vector<Vec3>& x,
                                                const std::vector<double>& radius,
                                                const PairBox& box, double min_ratio,
                                                const std::vector<char>* skip) {
    std::vector<OverlapPair> pairs;
    const std::size_t n = x.size();
    double rmax = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!(skip && (*skip)[i])) rmax = std::max(rmax, radius[i]);
    if (!(rmax > 0)) return pairs;
    // cells along each axis: width >= 2 r_max (the largest contact distance), at most 2^20
    constexpr std::int64_t max_cells = std::int64_t{1} << 20;
    std::array<std::int64_t, 3> cells{};
    std::array<double, 3> width{};
    for (int d = 0; d < 3; ++d) {
        const auto a = static_cast<std::size_t>(d);
        const double L = box.hi[d] - box.lo[d];
        const double want = std::max(2 * rmax, L / static_cast<double>(max_cells));
        cells[a] =
            std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(L / want)), 1, max_cells);
        width[a] = L > 0 ? L / static_cast<double>(cells[a]) : want;
    }
    // cell coordinate along axis d: periodic axes wrap into [0, cells); the others clamp to
    // [-1, cells] (everything beyond the box in one layer of boundary cells)
    const auto cell_of = [&](const Vec3& p, int d) {
        const auto a = static_cast<std::size_t>(d);
        const double u = (p[d] - box.lo[d]) / width[a];
        if (box.periodic[a]) {
            const double c = std::floor(u);
            const double m =
                c - static_cast<double>(cells[a]) * std::floor(c / static_cast<double>(cells[a]));
            return std::clamp<std::int64_t>(static_cast<std::int64_t>(m), 0, cells[a] - 1);
        }
        if (!(u >= 0)) return std::int64_t{-1}; // below, or NaN
        if (u >= static_cast<double>(cells[a])) return cells[a];
        return static_cast<std::int64_t>(u);
    };
    // 22 bits per axis (coordinates -1 .. 2^20 shifted by one)
    const auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
        return static_cast<std::uint64_t>(i + 1) | (static_cast<std::uint64_t>(j + 1) << 22) |
               (static_cast<std::uint64_t>(k + 1) << 44);
    };
    // the cells' index: dense (counting sort into cell ranges) when there are not many more
    // cells than particles, else a hash map of the occupied cells' ranges
    std::array<std::int64_t, 3> ext{}; // cells per axis including the boundary layers
    for (std::size_t a = 0; a < 3; ++a) ext[a] = box.periodic[a] ? cells[a] : cells[a] + 2;
    const auto dense_index = [&](const std::array<std::int64_t, 3>& c) {
        std::array<std::int64_t, 3> u{};
        for (std::size_t a = 0; a < 3; ++a) u[a] = box.periodic[a] ? c[a] : c[a] + 1;
        return static_cast<std::size_t>((u[2] * ext[1] + u[1]) * ext[0] + u[0]);
    };
    std::vector<std::array<std::int64_t, 3>> coords(n);
    std::vector<std::size_t> members;
    members.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (skip && (*skip)[i]) continue;
        for (int d = 0; d < 3; ++d) coords[i][static_cast<std::size_t>(d)] = cell_of(x[i], d);
        members.push_back(i);
    }
    const double total_cells =
        static_cast<double>(ext[0]) * static_cast<double>(ext[1]) * static_cast<double>(ext[2]);
    const bool dense = total_cells <= 8.0 * static_cast<double>(members.size()) + 65536.0;
    std::vector<std::size_t> order(members.size()), start; // dense: cell c holds
    std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> range; // order[...]
    if (dense) {
        start.assign(static_cast<std::size_t>(total_cells) + 1, 0);
        for (const std::size_t i : members) ++start[dense_index(coords[i]) + 1];
        for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
        std::vector<std::size_t> fill(start.begin(), start.end() - 1);
        for (const std::size_t i : members) order[fill[dense_index(coords[i])]++] = i;
    } else {
        std::vector<std::uint64_t> keys(n);
        for (const std::size_t i : members) keys[i] = key(coords[i][0], coords[i][1], coords[i][2]);
        order = members;
        std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
            return keys[p] != keys[q] ? keys[p] < keys[q] : p < q;
        });
        range.reserve(order.size());
        for (std::size_t s = 0; s < order.size();) {
            std::size_t e = s + 1;
            while (e < order.size() && keys[order[e]] == keys[order[s]]) ++e;
            range.emplace(keys[order[s]], std::make_pair(s, e));
            s = e;
        }
    }
    const auto cell_range = [&](const std::array<std::int64_t, 3>& c) {
        if (dense) {
            const std::size_t k = dense_index(c);
            return std::make_pair(start[k], start[k + 1]);
        }
        const auto it = range.find(key(c[0], c[1], c[2]));
        return it == range.end() ? std::make_pair(std::size_t{0}, std::size_t{0}) : it->second;
    };
    // every particle against the particles of higher index in its 27 cells: per axis the
    // distinct neighbour coordinates (wrapped on periodic axes, where fewer than 3 cells repeat;
    // none beyond the boundary layers of the others)
    for (const std::size_t i : members) {
        std::array<std::array<std::int64_t, 3>, 3> around{};
        std::array<int, 3> count{};
        for (std::size_t a = 0; a < 3; ++a)
            for (std::int64_t o = -1; o <= 1; ++o) {
                std::int64_t c = coords[i][a] + o;
                if (box.periodic[a])
                    c = ((c % cells[a]) + cells[a]) % cells[a];
                else if (c < -1 || c > cells[a])
                    continue;
                const auto end_a = around[a].begin() + count[a];
                if (std::find(around[a].begin(), end_a, c) == end_a)
                    around[a][static_cast<std::size_t>(count[a]++)] = c;
            }
        for (int k = 0; k < count[2]; ++k)
            for (int j = 0; j < count[1]; ++j)
                for (int l = 0; l < count[0]; ++l) {
                    const auto [s0, s1] = cell_range({around[0][static_cast<std::size_t>(l)],
                                                      around[1][static_cast<std::size_t>(j)],
                                                      around[2][static_cast<std::size_t>(k)]});
                    for (std::size_t s = s0; s < s1; ++s) {
                        const std::size_t jj = order[s];
                        OverlapPair p;
                        if (jj > i && test_pair(x, radius, box, i, jj, min_ratio, p))
                            pairs.push_back(p);
                    }
                }
    }
    sort_pairs(pairs);
    return pairs;
}

std::vector<OverlapPair> find_overlapping_pairs_brute_force(const std::vector<Vec3>& x,
                                                            const std::vector<double>& radius,
                                                            const PairBox& box, double min_ratio) {
    std::vector<OverlapPair> pairs;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j) {
            OverlapPair p;
            if (test_pair(x, radius, box, i, j, min_ratio, p)) pairs.push_back(p);
        }
    sort_pairs(pairs);
    return pairs;
}

} // namespace pyrobed::particles
