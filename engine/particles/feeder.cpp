#include "particles/feeder.hpp"

#include "base/error.hpp"
#include "particles/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pyrobed::particles {

double FeederParams::particle_mass() const {
    return density_kg_m3 * std::numbers::pi * diameter_m * diameter_m * diameter_m / 6.0;
}

std::int64_t particles_due(const FeederParams& f, double t_s) {
    if (!(t_s > f.start_time_s)) return 0;
    // N = floor(ṁ (t − t0) / m_p), with a relative slack against rounding at exact multiples
    const double n = f.mass_flow_kg_s * (t_s - f.start_time_s) / f.particle_mass();
    return static_cast<std::int64_t>(std::floor(n * (1.0 + 1e-12)));
}

Vec3 candidate_position(const FeederParams& f, std::int64_t k, std::int64_t a, const Vec3& lo,
                        const Vec3& hi, const std::array<bool, 3>& periodic) {
    const double r = f.radius();
    Vec3 x{};
    // normal coordinate: touching the wall plane from inside
    x[f.axis] = f.side < 0 ? lo[f.axis] + r : hi[f.axis] - r;
    const int tangential[2] = {f.axis == 0 ? 1 : 0, f.axis == 2 ? 1 : 2};
    // one counter per (particle number, attempt, coordinate): 4 a + e leaves room for both axes
    const auto seed = static_cast<std::uint64_t>(f.seed) ^ 0x5EEDF00Dull;
    for (int e = 0; e < 2; ++e) {
        const int d = tangential[e];
        double a_lo = f.lo_m[static_cast<std::size_t>(e)] + r;
        double a_hi = f.hi_m[static_cast<std::size_t>(e)] - r;
        if (!periodic[static_cast<std::size_t>(d)]) {
            a_lo = std::max(a_lo, lo[d] + r);
            a_hi = std::min(a_hi, hi[d] - r);
        }
        const std::uint64_t counter =
            (static_cast<std::uint64_t>(k) << 24) ^
            (static_cast<std::uint64_t>(a) * 4 + static_cast<unsigned>(e));
        if (a_hi > a_lo) {
            x[d] = a_lo + (a_hi - a_lo) * uniform01(seed, counter);
        } else {
            // a port narrower than the particle: its centre, kept one radius from a side wall
            x[d] =
                0.5 * (f.lo_m[static_cast<std::size_t>(e)] + f.hi_m[static_cast<std::size_t>(e)]);
            if (!periodic[static_cast<std::size_t>(d)])
                x[d] = std::clamp(x[d], std::min(lo[d] + r, 0.5 * (lo[d] + hi[d])),
                                  std::max(hi[d] - r, 0.5 * (lo[d] + hi[d])));
        }
    }
    return x;
}

Vec3 entry_velocity(const FeederParams& f) {
    Vec3 v{};
    v[f.axis] = f.side < 0 ? f.velocity_m_s : -f.velocity_m_s;
    return v;
}

double largest_overlap(const Vec3& xc, double rc, std::span<const Vec3> xs,
                       std::span<const double> rs, const Vec3& period) {
    PYROBED_VERIFY(xs.size() == rs.size(), "positions vs radii");
    double worst = 0.0;
    for (std::size_t j = 0; j < xs.size(); ++j) {
        Vec3 dx = xc - xs[j];
        for (int d = 0; d < 3; ++d)
            if (period[d] > 0) dx[d] -= period[d] * std::round(dx[d] / period[d]);
        const double reach = rc + rs[j];
        const double d2 = dot(dx, dx);
        if (d2 >= reach * reach) continue;
        worst = std::max(worst, reach - std::sqrt(d2));
    }
    return worst;
}

std::vector<FeedCandidate> feed_candidates(std::span<const FeederParams> feeders,
                                           std::span<const FeederState> states, double t_s,
                                           int max_per_build, int attempts, const Vec3& lo,
                                           const Vec3& hi, const std::array<bool, 3>& periodic) {
    PYROBED_VERIFY(feeders.size() == states.size(), "feeders vs states");
    std::vector<FeedCandidate> out;
    for (std::size_t f = 0; f < feeders.size(); ++f) {
        const std::int64_t due = particles_due(feeders[f], t_s) - states[f].inserted;
        const std::int64_t n = std::min<std::int64_t>(due, max_per_build);
        for (std::int64_t i = 0; i < n; ++i) {
            const std::int64_t number = states[f].inserted + i;
            const std::int64_t first = i == 0 ? states[f].head_attempts : 0;
            for (std::int64_t j = 0; j < attempts; ++j)
                out.push_back(
                    {static_cast<int>(f), number, first + j,
                     candidate_position(feeders[f], number, first + j, lo, hi, periodic)});
        }
    }
    return out;
}

std::vector<FeedChoice> choose_candidates(std::span<const FeederParams> feeders,
                                          std::span<FeederState> states,
                                          std::span<const FeedCandidate> candidates,
                                          std::span<const char> free_of_scene, int attempts,
                                          const Vec3& period) {
    PYROBED_VERIFY(candidates.size() == free_of_scene.size(), "candidates vs flags");
    PYROBED_VERIFY(attempts > 0 && candidates.size() % static_cast<std::size_t>(attempts) == 0,
                   "candidates come in groups of `attempts`");
    std::vector<FeedChoice> chosen;
    std::vector<Vec3> xs;
    std::vector<double> rs;
    std::vector<char> stopped(feeders.size(), 0);
    const auto per = static_cast<std::size_t>(attempts);
    for (std::size_t g = 0; g < candidates.size(); g += per) {
        const auto f = static_cast<std::size_t>(candidates[g].feeder);
        if (stopped[f]) continue;
        const double r = feeders[f].radius();
        bool placed = false;
        for (std::size_t j = g; j < g + per && !placed; ++j) {
            if (!free_of_scene[j]) continue;
            if (!is_free(largest_overlap(candidates[j].x, r, xs, rs, period))) continue;
            chosen.push_back({candidates[j].feeder, candidates[j].number, candidates[j].attempt,
                              candidates[j].x});
            xs.push_back(candidates[j].x);
            rs.push_back(r);
            placed = true;
        }
        auto& s = states[f];
        if (placed) {
            ++s.inserted;
            s.head_attempts = 0;
        } else {
            s.head_attempts = candidates[g + per - 1].attempt + 1;
            stopped[f] = 1;
        }
    }
    return chosen;
}

} // namespace pyrobed::particles
