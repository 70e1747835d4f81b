#pragma once
// Conduction between particles and from the walls over the Verlet list (PHYSICS.md §3.4):
//   contact      q_i = H (T_j − T_i), H = 4 k_i k_j/(k_i + k_j) R_c (Batchelor–O'Brien), R_c
//                from the spring's overlap or, corrected, from the Hertzian overlap of the same
//                force (eq. 34-35)
//   PFP          q_i = G (T_j − T_i), G the Rong–Horio fluid-lens conductance, for every pair
//                whose lens (lens_factor r_k) reaches the other particle, touching or not
//   walls        fixed-temperature plane walls: contact conduction sphere–plane with the wall's
//                conductivity (a rigid wall: E* = E/(1 − ν²)); adiabatic walls exchange nothing
// The laws are symmetric in (i, j) bit for bit (heat_laws.hpp), so the two ranks of a
// cross-rank pair compute exactly opposite heats and Σ q = 0 to round-off on any rank count.
// A pair with T_i == T_j exchanges nothing and costs no law evaluation.
#include "base/vec3.hpp"
#include "particles/neighbor_list.hpp"
#include "particles/particle_store.hpp"
#include "thermal/heat_params.hpp"
#include "thermal/particle_fields.hpp"

#include <vector>

namespace pyrobed::thermal {

/// A plane wall at x[axis] = position whose inside is on the `inward` side (+1: x > position).
struct PlaneWall {
    int axis = 0;
    double position = 0.0;
    int inward = +1;
};

/// The conduction model of a scene, per material and material pair (n × n, row-major).
struct ConductionModel {
    int n_materials = 0;
    std::vector<double> conductivity;     // k per material, W/(m K)
    std::vector<double> stiffness;        // k_n per pair, N/m (corrected contact radius)
    std::vector<double> youngs_star;      // E* per pair, Pa
    std::vector<double> wall_stiffness;   // k_n of each material's wall law, N/m
    std::vector<double> wall_youngs_star; // E/(1 − ν²) per material (rigid wall), Pa
    // the contact model's collision-time limit for light particles (docs/light-particles.md):
    // a pair with m_eff below its limit has the spring k_n = K m_eff, and the corrected contact
    // radius must come from that spring's force. Empty: no limit.
    std::vector<double> mass_limit, stiffness_per_mass;           // per pair: kg, 1/s²
    std::vector<double> wall_mass_limit, wall_stiffness_per_mass; // per material
    /// The spring stiffness of a contact of pair (or wall) entry `ab` at effective mass m_eff.
    static double spring(const std::vector<double>& kn, const std::vector<double>& limit,
                         const std::vector<double>& per_mass, std::size_t ab, double m_eff) {
        return !limit.empty() && m_eff < limit[ab] ? per_mass[ab] * m_eff : kn[ab];
    }
    ContactConduction contact = ContactConduction::none;
    bool pfp = false;
    double lens_factor = 0.0, min_gap_m = 0.0;
    double gas_conductivity = 0.0; // k_f for PFP, W/(m K)
    bool walls_fixed = false;
    double wall_temperature_k = 0.0, wall_conductivity = 0.0;
    /// Largest centre distance beyond r_i + r_j at which a pair exchanges heat (PFP lens), for
    /// the list range: (lens_factor − 1) r_max, 0 without PFP.
    double extra_range(double r_max) const { return pfp ? (lens_factor - 1.0) * r_max : 0.0; }
};

/// Pair stiffness k_n (n × n) and wall stiffness per material come from the contact laws.
ConductionModel make_conduction_model(const HeatParams& heat, std::vector<double> pair_stiffness,
                                      std::vector<double> wall_stiffness, double gas_conductivity);

struct ConductionStats {
    long long contact_pairs = 0; // pairs that conducted through a contact
    long long pfp_pairs = 0;     // pairs that conducted through a fluid lens
};

/// heat_contact and heat_pfp of the owned particles: set to the sums over the list and the
/// walls (ghost temperatures must be current); conductance_sum[i] (owned, W/K) gains Σ H + G.
ConductionStats conduct(particles::ParticleStore& p, const particles::NeighborList& list,
                        const ParticleFields& fields, const ConductionModel& m,
                        const std::vector<PlaneWall>& walls, std::vector<double>& conductance_sum);

} // namespace pyrobed::thermal
