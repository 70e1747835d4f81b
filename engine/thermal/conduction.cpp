#include "thermal/conduction.hpp"

#include "base/error.hpp"
#include "thermal/heat_laws.hpp"

#include <cmath>

namespace pyrobed::thermal {

ConductionModel make_conduction_model(const HeatParams& heat, std::vector<double> pair_stiffness,
                                      std::vector<double> wall_stiffness, double gas_conductivity) {
    ConductionModel m;
    const auto n = heat.materials.size();
    PYROBED_VERIFY(pair_stiffness.size() == n * n && wall_stiffness.size() == n,
                   "conduction model: stiffness tables of " << n << " materials");
    m.n_materials = static_cast<int>(n);
    m.stiffness = std::move(pair_stiffness);
    m.wall_stiffness = std::move(wall_stiffness);
    for (const auto& a : heat.materials) {
        m.conductivity.push_back(a.conductivity);
        m.wall_youngs_star.push_back(a.youngs_modulus / (1.0 - a.poisson_ratio * a.poisson_ratio));
        for (const auto& b : heat.materials)
            m.youngs_star.push_back(effective_youngs_modulus(a.youngs_modulus, a.poisson_ratio,
                                                             b.youngs_modulus, b.poisson_ratio));
    }
    m.contact = heat.contact;
    m.pfp = heat.pfp;
    m.lens_factor = heat.lens_factor;
    m.min_gap_m = heat.min_gap_m;
    m.gas_conductivity = gas_conductivity;
    m.walls_fixed = heat.walls == WallThermal::fixed;
    m.wall_temperature_k = heat.wall_temperature_k;
    m.wall_conductivity = heat.wall_conductivity_w_m_k;
    return m;
}

namespace {

/// Contact radius of a sphere of radius r pressed δ into a plane; corrected: the Hertzian
/// overlap δ_0 = (k_n δ / K_H)^(2/3), K_H = 4/3 E* sqrt(r), of the same force.
double wall_contact_radius(double r, double mass, double delta, const ConductionModel& m, int mat) {
    if (m.contact == ContactConduction::batchelor_obrien_corrected) {
        const double kh =
            4.0 / 3.0 * m.wall_youngs_star[static_cast<std::size_t>(mat)] * std::sqrt(r);
        const double kn =
            ConductionModel::spring(m.wall_stiffness, m.wall_mass_limit, m.wall_stiffness_per_mass,
                                    static_cast<std::size_t>(mat), mass);
        delta = std::cbrt(std::pow(kn * delta / kh, 2.0));
    }
    delta = std::min(delta, r);
    return std::sqrt(delta * (2.0 * r - delta));
}

} // namespace

ConductionStats conduct(particles::ParticleStore& p, const particles::NeighborList& list,
                        const ParticleFields& fields, const ConductionModel& m,
                        const std::vector<PlaneWall>& walls, std::vector<double>& conductance_sum) {
    std::vector<double>& G = conductance_sum;
    const auto f = fields.view(p);
    const std::size_t n_owned = p.n_owned();
    std::fill(f.heat_contact.begin(), f.heat_contact.begin() + static_cast<std::ptrdiff_t>(n_owned),
              0.0);
    std::fill(f.heat_pfp.begin(), f.heat_pfp.begin() + static_cast<std::ptrdiff_t>(n_owned), 0.0);
    ConductionStats st;
    const bool contact = m.contact != ContactConduction::none;
    const bool corrected = m.contact == ContactConduction::batchelor_obrien_corrected;
    const auto nm = static_cast<std::size_t>(m.n_materials);
    const std::vector<double>& T = f.temperature;
    // Home rows cover owned particles and the ghosts that have owned neighbours; a pair's heat
    // goes to each of its particles that this rank owns.
    const std::size_t rows = list.first.size() - 1;
    for (std::size_t i = 0; i < rows; ++i) {
        const auto mi = static_cast<std::size_t>(p.material[i]);
        const double ri = p.radius[i];
        for (std::int32_t k = list.first[i]; k < list.first[i + 1]; ++k) {
            const auto j = static_cast<std::size_t>(list.nbr[static_cast<std::size_t>(k)]);
            const double dT = T[j] - T[i];
            if (dT == 0.0)
                continue; // nothing to exchange: no law evaluation (and no stability
                          // contribution; the next step that differs counts it)
            const double rj = p.radius[j];
            const Vec3 d = p.x[j] - p.x[i];
            const double l2 = dot(d, d);
            const double touch = ri + rj;
            const double reach = m.pfp ? pfp_range(ri, rj, m.lens_factor) : touch;
            if (!(l2 < reach * reach)) continue;
            const double l = std::sqrt(l2);
            const auto mj = static_cast<std::size_t>(p.material[j]);
            double h_contact = 0.0, g_pfp = 0.0;
            // touching: the centre distance of the real (Hertzian) spheres under the same
            // force when corrected, used by both mechanisms (as MFiX-DEM does)
            double lc = l;
            if (corrected && l < touch) {
                const double m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
                const double kn = ConductionModel::spring(
                    m.stiffness, m.mass_limit, m.stiffness_per_mass, mi * nm + mj, m_eff);
                lc = soft_spring_distance(ri, rj, l, kn, m.youngs_star[mi * nm + mj]);
            }
            if (contact && l < touch) {
                h_contact = contact_conductance(m.conductivity[mi], m.conductivity[mj],
                                                contact_radius(ri, rj, lc));
                ++st.contact_pairs;
            }
            if (m.pfp) {
                g_pfp = pfp_conductance(ri, rj, lc, m.gas_conductivity, m.lens_factor, m.min_gap_m);
                ++st.pfp_pairs;
            }
            const double q_contact = h_contact * dT, q_pfp = g_pfp * dT;
            if (i < n_owned) {
                f.heat_contact[i] += q_contact, f.heat_pfp[i] += q_pfp;
                G[i] += h_contact + g_pfp;
            }
            if (j < n_owned) {
                f.heat_contact[j] -= q_contact, f.heat_pfp[j] -= q_pfp;
                G[j] += h_contact + g_pfp;
            }
        }
    }
    if (m.walls_fixed && contact)
        for (std::size_t i = 0; i < n_owned; ++i)
            for (const PlaneWall& w : walls) {
                const double r = p.radius[i];
                const double delta = r - w.inward * (p.x[i][w.axis] - w.position);
                if (!(delta > 0.0)) continue;
                const double rc = wall_contact_radius(r, p.mass[i], delta, m, p.material[i]);
                const auto mi = static_cast<std::size_t>(p.material[i]);
                const double h = contact_conductance(m.conductivity[mi], m.wall_conductivity, rc);
                f.heat_contact[i] += h * (m.wall_temperature_k - T[i]);
                G[i] += h;
            }
    return st;
}

} // namespace pyrobed::thermal
