#include "simulation/scene.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>

namespace pyrobed::simulation {

std::string gas_cells_context(const Case& c) {
    const auto& n = c.gas.cells;
    return c.file + ": gas.cells = [" + std::to_string(n[0]) + ", " + std::to_string(n[1]) + ", " +
           std::to_string(n[2]) + "]";
}

std::vector<std::string> material_names(const Case& c) {
    std::vector<std::string> names;
    for (const auto& m : c.materials) names.push_back(m.name);
    return names;
}

std::vector<particles::NewParticle> generate_case_particles(const Case& c) {
    const auto names = material_names(c);
    std::vector<particles::NewParticle> all;
    for (const auto& reg : c.inserts) {
        const auto it = std::find(names.begin(), names.end(), reg.material);
        PYROBED_VERIFY(it != names.end(), "material " << reg.material);
        const auto mat = static_cast<std::size_t>(it - names.begin());
        particles::InsertRegion r = reg;
        for (int d = 0; d < 3; ++d)
            if (c.domain.periodic[static_cast<std::size_t>(d)])
                r.period[d] = c.domain.hi_m[d] - c.domain.lo_m[d],
                r.period_lo[d] = c.domain.lo_m[d];
        auto ps = particles::generate(r, static_cast<int>(mat), c.materials[mat].density_kg_m3, all,
                                      all.size() + 1);
        for (auto& q : ps) q.region = static_cast<int>(&reg - c.inserts.data());
        all.insert(all.end(), ps.begin(), ps.end());
    }
    return all;
}

std::vector<CollisionTime> collision_times(const contact::ContactModel& model,
                                           const std::vector<std::string>& names,
                                           const std::vector<double>& min_mass, bool walls,
                                           double dt) {
    // t_c grows with m_eff, and m_eff with either mass: the smallest masses give the shortest
    // t_c of each pair, with the limit too (t_c = max(t_c of the law, t_min))
    std::vector<CollisionTime> out;
    const auto nm = names.size();
    const auto entry = [&](std::string pair, const contact::LawCoefficients& law, double ma,
                           double mb) {
        const double meff = mb > 0 ? ma * mb / (ma + mb) : ma;
        const double tc = contact::collision_time(law, meff);
        out.push_back(
            {std::move(pair), tc, tc / dt, contact::law_collision_time(law, meff), ma, mb});
    };
    for (std::size_t a = 0; a < nm; ++a) {
        const double ma = min_mass[a];
        if (!std::isfinite(ma)) continue;
        for (std::size_t b = a; b < nm; ++b) {
            const double mb = min_mass[b];
            if (!std::isfinite(mb)) continue;
            entry(names[a] + "-" + names[b], model.law(static_cast<int>(a), static_cast<int>(b)),
                  ma, mb);
        }
        if (walls) entry(names[a] + "-wall", model.wall[a], ma, 0.0);
    }
    return out;
}

contact::ContactModel contact_model(const Case& c) {
    return contact::ContactModel::build(material_names(c), c.contact_pairs,
                                        c.stability.min_tc_steps * c.time.dt_s);
}

double gas_conductivity(const Case& c) {
    return c.gas.enabled ? c.gas.params.conductivity : 0.0;
}

} // namespace pyrobed::simulation
