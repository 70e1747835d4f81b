#pragma once
// Verlet half list built with linked cells over owned + ghost particles.
// A pair (i, j) is listed once per rank when at least one of the two is owned and
// |x_i - x_j| < r_i + r_j + skin. Pairs of an owned and a ghost particle are listed on both ranks
// that hold them ("newton off" across ranks), so no force is ever summed back.
// Invariant: valid from build() until the next migration or ghost rebuild.
#include "base/vec3.hpp"
#include "particles/particle_store.hpp"

#include <cstdint>
#include <vector>

namespace pyrobed::particles {

class NeighborList {
public:
    /// Build the list for all local particles; `lo`, `hi` bound every local position
    /// (owned and ghosts); `cell_size` >= the largest r_i + r_j + skin.
    void build(const ParticleStore& p, double skin, const Vec3& lo, const Vec3& hi,
               double cell_size);

    /// CSR: neighbours of home particle i are nbr[first[i] .. first[i+1]).
    std::vector<std::int32_t> first;
    std::vector<std::int32_t> nbr;
    std::vector<std::int32_t> home; // home[k]: the row (home particle) of pair k
    std::size_t n_pairs() const { return nbr.size(); }

private:
    std::vector<std::int32_t> m_cell_of;    // cell index of each local particle
    std::vector<std::int32_t> m_cell_start; // CSR of particles per cell
    std::vector<std::int32_t> m_cell_items;
};

} // namespace pyrobed::particles
