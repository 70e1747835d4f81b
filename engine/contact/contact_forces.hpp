#pragma once
// Contact forces over the neighbour list and the wall-contact list (the DEM force task).
#include "contact/contact_history.hpp"
#include "contact/contact_params.hpp"
#include "contact/spring_dashpot.hpp"
#include "contact/walls.hpp"
#include "particles/neighbor_list.hpp"
#include "particles/particle_store.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace pyrobed::contact {

/// Contact laws by material pair and material-wall, resolved from the case's [[contact.pairs]].
struct ContactModel {
    int n_materials = 0;
    std::vector<LawCoefficients> pair; // [a * n + b], symmetric
    std::vector<LawCoefficients> wall; // [a]
    std::vector<char> has_pair, has_wall;
    double m_limit_max = 0; // the largest m_limit of the pair laws (0: no collision-time limit)

    /// material_names index the particles' material field. min_tc_s > 0: the collision-time
    /// limit of every law (coefficients(), pair_law(); stability.min_tc_steps × time.dt_s).
    static ContactModel build(const std::vector<std::string>& material_names,
                              const std::vector<PairLaw>& laws, double min_tc_s = 0);
    const LawCoefficients& law(int a, int b) const {
        return pair[static_cast<std::size_t>(a * n_materials + b)];
    }
};

/// Tangential history aligned with the neighbour list: xi[k] for pair k, and a one-byte flag
/// (pair k touched at the last step) so that the loop streams 1 byte, not 24, per idle pair.
struct PairHistory {
    std::vector<Vec3> xi;
    std::vector<std::uint8_t> touching;
};

/// Particles near walls at the last build, with their tangential history.
struct WallContacts {
    std::vector<std::int32_t> particle;
    std::vector<std::int8_t> wall; // index into the wall vector
    std::vector<Vec3> xi;
};

/// Diagnostics gathered by the force loops (this rank only).
struct ContactStats {
    double contacts = 0; // pairs in contact (cross-rank pairs count 1/2 on each rank)
    double wall_contacts = 0;
    double max_overlap_ratio = 0;     // overlap / smaller diameter
    std::uint64_t max_overlap_id = 0; // an owned particle of the deepest contact
    Vec3 max_overlap_x{};
    // its partner (id 0 and material -1: a wall) and both materials, for the guard's message
    std::uint64_t max_overlap_partner_id = 0;
    std::int32_t max_overlap_material = -1, max_overlap_partner_material = -1;
};

/// The particles of one material, radius and mass in a mixed scene (the bed material: sand
/// among the biomass): their pairs take the pair loop's fast path, with r_i + r_j, m_eff and the
/// law as loop constants. material < 0: none. Choose it the same on every rank (both ranks of a
/// cross-rank pair must take the same path to agree bitwise) and only where its law needs no
/// collision-time limit (0.5 mass ≥ ContactModel::m_limit_max).
struct IdenticalParticles {
    int material = -1;
    double radius = 0, mass = 0;
    bool active() const { return material >= 0; }
};

/// Pair forces and torques on all local particles (ghost entries are scratch). shear is aligned
/// with list.nbr. Forces and torques are accumulated (zero them first). uniform: every local
/// particle has the same material, radius and mass (particles::uniform_particles); otherwise
/// the pairs of two `bed` particles take the fast path, the others the general one.
void add_pair_forces(particles::ParticleStore& p, const particles::NeighborList& list,
                     const ContactModel& model, PairHistory& shear, double dt, ContactStats& stats,
                     bool uniform, const IdenticalParticles& bed = {});

/// Wall forces on owned particles listed in wc.
void add_wall_forces(particles::ParticleStore& p, const std::vector<Wall>& walls,
                     const ContactModel& model, WallContacts& wc, double dt, ContactStats& stats);

/// Records of every touching pair / wall contact with an owned particle (ξ != 0).
/// owner_index receives, per record, the local indices of its owned endpoints (-1 if not owned).
void collect_history(const particles::ParticleStore& p, const particles::NeighborList& list,
                     const PairHistory& shear, const std::vector<Wall>& walls,
                     const WallContacts& wc, std::vector<HistoryRecord>& out,
                     std::vector<std::array<std::int32_t, 2>>& owner_index);

/// History for a freshly built list from the table (zero where absent).
void restore_pair_history(const particles::ParticleStore& p, const particles::NeighborList& list,
                          const HistoryTable& table, PairHistory& shear);

/// Rebuild the wall-contact list (owned particles within r + skin of a wall) and its history.
void build_wall_contacts(const particles::ParticleStore& p, const std::vector<Wall>& walls,
                         double skin, const HistoryTable& table, WallContacts& wc);

} // namespace pyrobed::contact
