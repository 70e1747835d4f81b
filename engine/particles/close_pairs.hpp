#pragma once
// Overlapping pairs of a particle list on a cell list (O(N)): the start-up check of the initial
// particles (`pyrobed check` and `run`, simulation/particle_check.hpp). Independent of the
// neighbour list, which needs a decomposition and a ParticleStore.
#include "base/vec3.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace pyrobed::particles {

/// Two particles a < b (indices into the list) at centre distance d (minimum image on periodic
/// axes) with overlap δ = r_a + r_b − d; ratio = δ / (2 min(r_a, r_b)), the measure of the run's
/// overlap guard (contact::ContactStats::max_overlap_ratio).
struct OverlapPair {
    std::size_t a = 0, b = 0;
    double distance_m = 0, overlap_ratio = 0;
};

/// The domain the particles live in: on periodic axes distances are minimum images over the
/// period hi − lo; on the others the box only sizes the cell list (particles outside it count).
struct PairBox {
    Vec3 lo{}, hi{};
    std::array<bool, 3> periodic{false, false, false};
};

/// Every pair with overlap_ratio > min_ratio (min_ratio >= 0; coincident centres, d = 0, have
/// ratio >= 1 and are always in), sorted by (a, b). Particles with skip[i] != 0 (when skip is
/// given) are left out. Cells of width >= 2 r_max hold every partner in the 27 cells around a
/// particle; along each axis at most 2^20 cells (wider ones beyond that) and particles outside
/// the box on a non-periodic axis share the boundary cells, so the cost stays O(N) for any
/// placement inside the box.
std::vector<OverlapPair> find_overlapping_pairs(const std::vector<Vec3>& x,
                                                const std::vector<double>& radius,
                                                const PairBox& box, double min_ratio,
                                                const std::vector<char>* skip = nullptr);

/// The same by testing every pair (O(N²)), the reference of the unit test.
std::vector<OverlapPair> find_overlapping_pairs_brute_force(const std::vector<Vec3>& x,
                                                            const std::vector<double>& radius,
                                                            const PairBox& box, double min_ratio);

} // namespace pyrobed::particles
