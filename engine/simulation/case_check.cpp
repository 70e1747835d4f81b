#include "simulation/case_check.hpp"

#include "contact/walls.hpp"
#include "decomposition/load_balance.hpp"
#include "simulation/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pyrobed::simulation {

int check_case(const Case& c, int ranks, std::ostream& out) {
    char line[256];
    const auto names = material_names(c);
    const auto ps = generate_case_particles(c);
    const auto model = contact::ContactModel::build(names, c.contact_pairs);
    const bool walls = !contact::box_walls(c.domain.lo_m, c.domain.hi_m, c.domain.periodic).empty();
    int status = 0;

    out << "case " << c.file << ": valid\n\nparticles\n";
    std::vector<double> min_mass(names.size(), std::numeric_limits<double>::infinity());
    std::vector<long> count(names.size(), 0);
    double rmax = 0, volume = 0;
    for (const auto& p : ps) {
        const auto m = static_cast<std::size_t>(p.material);
        min_mass[m] = std::min(min_mass[m], p.mass);
        ++count[m];
        rmax = std::max(rmax, p.radius);
        volume += 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
    }
    for (std::size_t m = 0; m < names.size(); ++m) {
        std::snprintf(line, sizeof line, "  %-16s %10ld\n", names[m].c_str(), count[m]);
        out << line;
    }
    const Vec3 L = c.domain.hi_m - c.domain.lo_m;
    std::snprintf(line, sizeof line, "  %-16s %10zu   (solid volume fraction of the box %.4f)\n",
                  "total", ps.size(), volume / (L.x * L.y * L.z));
    out << line;

    // memory: the field table (~16 doubles), list (~8 neighbours x (4 + 24) bytes), ghosts ~15 %
    const double bytes_per_particle = 16 * 8 + 8 * 28;
    std::snprintf(line, sizeof line,
                  "\nmemory estimate  %.3g MB in total, %.3g MB per rank at %d ranks\n",
                  bytes_per_particle * 1.15 * static_cast<double>(ps.size()) / 1e6,
                  bytes_per_particle * 1.15 * static_cast<double>(ps.size()) / ranks / 1e6, ranks);
    out << line;

    out << "\ncollision times (smallest of each pair present), time.dt_s = " << c.time.dt_s
        << " s\n";
    for (const auto& ct : collision_times(model, names, min_mass, walls, c.time.dt_s)) {
        const char* verdict = "ok";
        if (ct.ratio < c.stability.tc_ratio_error) {
            verdict = c.stability.allow_low_tc_ratio ? "ERROR overridden (allow_low_tc_ratio)"
                                                     : "ERROR: below stability.tc_ratio_error";
            if (!c.stability.allow_low_tc_ratio) status = 2;
        } else if (ct.ratio < c.stability.tc_ratio_warn) {
            verdict = "warning: below stability.tc_ratio_warn";
        }
        std::snprintf(line, sizeof line, "  %-22s t_c = %-10.4g s  t_c/dt = %-8.3g %s\n",
                      ct.pair.c_str(), ct.tc_s, ct.ratio, verdict);
        out << line;
    }

    // decomposition
    const double range = 2 * rmax + c.neighbor.skin_m;
    decomposition::CostHistogram h;
    for (int d = 0; d < 3; ++d)
        h.bins[static_cast<std::size_t>(d)] =
            std::max(1, static_cast<int>(std::floor(L[d] / range)));
    h.cost.assign(static_cast<std::size_t>(h.bins[0]) * h.bins[1] * h.bins[2], 0.0);
    for (const auto& p : ps) {
        int b[3];
        for (int d = 0; d < 3; ++d)
            b[d] = std::clamp(static_cast<int>((p.x[d] - c.domain.lo_m[d]) / L[d] *
                                               h.bins[static_cast<std::size_t>(d)]),
                              0, h.bins[static_cast<std::size_t>(d)] - 1);
        h.cost[static_cast<std::size_t>((b[2] * h.bins[1] + b[1]) * h.bins[0] + b[0])] += 1;
    }
    out << "\ndecomposition for " << ranks << " simulation rank(s)\n";
    if (h.bins[0] * h.bins[1] * h.bins[2] < ranks) {
        out << "  ERROR: at most " << h.bins[0] * h.bins[1] * h.bins[2]
            << " blocks of width >= 2 r_max + skin fit in the domain\n";
        return 2;
    }
    const auto bc = decomposition::balance(h, ranks, c.parallel.ranks_per_axis, {L.x, L.y, L.z});
    std::snprintf(line, sizeof line,
                  "  blocks %d x %d x %d, load imbalance (max/mean particles) %.3f\n", bc.dims[0],
                  bc.dims[1], bc.dims[2], bc.imbalance);
    out << line;
    for (int d = 0; d < 3; ++d) {
        if (bc.dims[static_cast<std::size_t>(d)] == 1) continue;
        out << "  cuts along "
            << "xyz"[d] << " (m):";
        for (int cb : bc.cut_bins[static_cast<std::size_t>(d)])
            out << " " << c.domain.lo_m[d] + L[d] * cb / h.bins[static_cast<std::size_t>(d)];
        out << "\n";
    }
    return status;
}

} // namespace pyrobed::simulation
