#include "simulation/case_check.hpp"

#include "chemistry/kinetics.hpp"
#include "contact/walls.hpp"
#include "coupling/dpvm.hpp"
#include "decomposition/load_balance.hpp"
#include "grid/layout.hpp"
#include "simulation/particle_check.hpp"
#include "simulation/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pyrobed::simulation {

namespace {

/// The gas section of `check`: grid and cell size against the largest particle, fluid step and
/// sub-steps, the inlets and the time-step numbers for a gas at the inlet velocity. Returns 2 when
/// the cells are smaller than the particles or an explicit limit the run checks at the start (an
/// inlet's CFL number, the viscous and thermal diffusion numbers) is exceeded.
int check_gas(const Case& c, double d_max, std::ostream& out) {
    char line[256];
    const auto& g = c.gas;
    const Vec3 L = c.domain.hi_m - c.domain.lo_m;
    double h[3], inv_h2 = 0;
    for (int a = 0; a < 3; ++a) {
        h[a] = L[a] / g.cells[static_cast<std::size_t>(a)];
        inv_h2 += 1 / (h[a] * h[a]);
    }
    out << "\ngas phase (" << (g.params.thermal() ? "thermal" : "isothermal") << ", drag " << g.drag
        << ")\n";
    std::snprintf(line, sizeof line, "  grid %d x %d x %d cells of %.4g x %.4g x %.4g mm\n",
                  g.cells[0], g.cells[1], g.cells[2], 1e3 * h[0], 1e3 * h[1], 1e3 * h[2]);
    out << line;
    const auto cell =
        coupling::check_cell_size(grid::GridGeometry{c.domain.lo_m, c.domain.hi_m, g.cells}, d_max);
    int status = cell.status == coupling::CellSizeStatus::error ? 2 : 0;
    std::snprintf(line, sizeof line, "  smallest cell / largest diameter %.3g (%s)\n",
                  cell.cell_size / d_max,
                  cell.status == coupling::CellSizeStatus::ok
                      ? "ok, >= 1.6 advised"
                      : (cell.status == coupling::CellSizeStatus::warning ? "warning" : "ERROR"));
    out << line;
    if (!cell.message.empty()) out << "  " << gas_cells_context(c) << ": " << cell.message << "\n";
    std::snprintf(line, sizeof line,
                  "  fluid step %.4g s = %d DEM steps, gas density %.4g kg/m^3\n", g.params.dt,
                  g.substeps, g.params.density());
    out << line;
    const double nu = g.params.viscosity / g.params.density();
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
            const auto& bc = g.bc.face[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)];
            if (bc.type != fluid::GasBcType::velocity_inlet) continue;
            const double ramp =
                g.inlet_ramp_s[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)];
            char ramp_text[64] = "";
            if (ramp > 0) std::snprintf(ramp_text, sizeof ramp_text, " after a ramp of %g s", ramp);
            std::snprintf(line, sizeof line,
                          "  inlet %c_%s: %.4g m/s%s; CFL of that velocity %.3g (limit %.3g)\n",
                          "xyz"[a], side == 0 ? "lo" : "hi", bc.velocity, ramp_text,
                          std::fabs(bc.velocity) * g.params.dt / h[a], g.params.cfl_max);
            out << line;
            // the run's start-up check sees this velocity on the inlet face's cells
            // (GasSolver::check_time_step)
            if (!(std::fabs(bc.velocity) * g.params.dt / h[a] <= g.params.cfl_max)) {
                out << "  ERROR: the inlet's CFL number is above the limit; the run stops at the "
                       "start: a smaller gas.dt_s\n";
                status = 2;
            }
        }
    const double viscous = 2 * nu * g.params.dt * inv_h2;
    std::snprintf(line, sizeof line,
                  "  viscous number 2 nu dt sum 1/dx^2 = %.3g (limit 1); the run checks both "
                  "limits on the actual gas velocities\n",
                  viscous);
    out << line;
    // the explicit limits the run checks at the start (GasSolver::check_time_step) on the
    // initial gas: ν = μ/ρ and α = k/(ρ c_p) of the carrier gas, which the initial gas is
    const auto limit_error = [&](const char* what, double number) {
        if (number <= 1) return;
        std::snprintf(line, sizeof line,
                      "  ERROR: the %s number is above 1; the run stops at the start: gas.dt_s "
                      "at most %.4g s\n",
                      what, g.params.dt / number);
        out << line;
        status = 2;
    };
    limit_error("viscous", viscous);
    if (g.params.thermal()) {
        double alpha = g.params.conductivity / (g.params.density() * g.params.heat_capacity);
        // species diffuse under the same limit: the larger of α and D(T) of the initial gas
        if (g.params.species)
            alpha = std::max(alpha, g.params.species->diffusivity_at(g.params.temperature));
        const double thermal = 2 * alpha * g.params.dt * inv_h2;
        std::snprintf(line, sizeof line,
                      "  thermal diffusion number 2 alpha dt sum 1/dx^2 = %.3g (limit 1)\n",
                      thermal);
        out << line;
        limit_error("thermal diffusion", thermal);
    }
    return status;
}

/// The heat-transfer part of the report: mechanisms, cadences, each material's lumped time
/// constant against the heat steps.
void check_heat(const Case& c, std::ostream& out) {
    const auto& h = c.heat;
    char line[256];
    const char* contact = h.contact == thermal::ContactConduction::none ? "none"
                          : h.contact == thermal::ContactConduction::batchelor_obrien
                              ? "Batchelor-O'Brien"
                              : "Batchelor-O'Brien, soft-spring corrected";
    out << "\nheat transfer\n  convection " << (h.convection ? "Gunn, every fluid step" : "none")
        << (h.convection && c.gas.enabled && !c.gas.params.thermal()
                ? " (the isothermal gas is a bath)"
                : "")
        << "\n  contact conduction " << contact << "\n  gas-lens conduction "
        << (h.pfp ? "Rong-Horio" : "none");
    if (h.pfp) {
        std::snprintf(line, sizeof line, " (lens %.3g r, s_min %.3g m)", h.lens_factor,
                      h.min_gap_m);
        out << line;
    }
    std::snprintf(line, sizeof line, "\n  conduction every %lld DEM step(s) (%.4g s); walls %s\n",
                  h.every_steps, static_cast<double>(h.every_steps) * c.time.dt_s,
                  h.walls == thermal::WallThermal::fixed ? "fixed" : "adiabatic");
    out << line;
}

void check_chemistry(const Case& c, std::ostream& out) {
    const auto& ch = c.chemistry;
    char line[256];
    const double every =
        c.gas.enabled ? c.gas.params.dt : static_cast<double>(c.heat.every_steps) * c.time.dt_s;
    out << "\npyrolysis of " << ch.reactive_material << " (docs/chemistry.md)\n";
    std::snprintf(line, sizeof line,
                  "  reaction step %.4g s (%s), char yield %.3g, char c_p %.4g J/kg/K\n", every,
                  c.gas.enabled ? "every fluid step" : "every conduction step",
                  ch.kinetics.char_yield, ch.char_heat_capacity);
    out << line;
    for (const double T : {673.0, 773.0}) {
        const auto k = chemistry::rates(T, ch.kinetics);
        std::snprintf(line, sizeof line,
                      "  at %.0f K: k1 = %.4g, k2 = %.4g, k3 = %.4g 1/s (k1 x step = %.3g)\n", T,
                      k.k1, k.k2, k.k3, k.k1 * every);
        out << line;
    }
    const auto& sp = ch.shrinkage;
    std::snprintf(
        line, sizeof line,
        "  shrinkage %s: alpha %.3g, beta %.3g, gamma %.3g, V_w0/V_0 %.3g, V_gi/V_0 %.3g\n",
        ch.shrinkage_preset > 0 ? ("pattern " + std::to_string(ch.shrinkage_preset)).c_str()
                                : "explicit",
        sp.alpha, sp.beta, sp.gamma, sp.solid_fraction, sp.pore_fraction);
    out << line;
}

// ---- feeders and removal (docs/feeding.md, "What check prints")

/// "x_lo" etc. of a face (axis 0..2, side -1 lo / +1 hi).
std::string face_name(int axis, int side) {
    return std::string(1, "xyz"[axis]) + (side < 0 ? "_lo" : "_hi");
}

} // namespace

PortOccupancy port_occupancy(const particles::FeederParams& f) {
    PortOccupancy o;
    o.particle_mass_kg = f.particle_mass();
    o.particles_per_s = f.mass_flow_kg_s / o.particle_mass_kg;
    o.area_m2 = (f.hi_m[0] - f.lo_m[0]) * (f.hi_m[1] - f.lo_m[1]);
    o.occupancy = o.particles_per_s * f.diameter_m / f.velocity_m_s;
    o.capacity = o.area_m2 / (f.diameter_m * f.diameter_m);
    return o;
}

namespace {

/// The feeders' section of `check`: per feeder material, size, mass flow, particles per second,
/// port and entry, start, and the port's occupancy against what it holds (a warning above
/// port_occupancy_limit); then the removal (outlet faces and boxes).
void check_feeding(const Case& c, std::ostream& out) {
    char line[512];
    if (!c.feeders.empty()) out << "\nfeeders (docs/feeding.md)\n";
    for (std::size_t n = 0; n < c.feeders.size(); ++n) {
        const auto& f = c.feeders[n];
        const PortOccupancy o = port_occupancy(f);
        const int t0 = f.axis == 0 ? 1 : 0, t1 = f.axis == 2 ? 1 : 2; // the port's two axes
        std::snprintf(line, sizeof line,
                      "  feeder %zu (%s): %s, d = %.4g mm, mass flow %.4g kg/s = %.4g g/h, "
                      "%.4g particles/s (particle mass %.4g kg)\n",
                      n + 1, f.where.c_str(), f.material.c_str(), 1e3 * f.diameter_m,
                      f.mass_flow_kg_s, 3.6e6 * f.mass_flow_kg_s, o.particles_per_s,
                      o.particle_mass_kg);
        out << line;
        std::snprintf(line, sizeof line,
                      "    port %s: %c %.4g to %.4g m, %c %.4g to %.4g m, area %.4g m^2; entry "
                      "%.4g m/s along %c%c",
                      face_name(f.axis, f.side).c_str(), "xyz"[t0], f.lo_m[0], f.hi_m[0], "xyz"[t1],
                      f.lo_m[1], f.hi_m[1], o.area_m2, f.velocity_m_s, f.side < 0 ? '+' : '-',
                      "xyz"[f.axis]);
        out << line;
        if (c.heat.enabled) {
            std::snprintf(line, sizeof line, " at %.4g K", f.temperature_k);
            out << line;
        }
        std::snprintf(line, sizeof line, ", from t = %.4g s\n", f.start_time_s);
        out << line;
        const double fraction = o.occupancy / o.capacity;
        std::snprintf(line, sizeof line,
                      "    port occupancy: %.4g particles in transit (rate x d/v, d/v = %.4g s) of "
                      "%.4g the port holds (area/d^2): %.3g %s\n",
                      o.occupancy, f.diameter_m / f.velocity_m_s, o.capacity, fraction,
                      fraction > port_occupancy_limit
                          ? "WARNING: above 0.5, the port blocks: a faster entry or a larger port"
                          : "(ok, <= 0.5)");
        out << line;
    }
    if (!c.removal.any()) return;
    out << "\nremoval (docs/feeding.md)\n  outlets:";
    bool any_face = false;
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side)
            if (c.removal.open_face[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)]) {
                out << " " << face_name(a, side == 0 ? -1 : +1);
                any_face = true;
            }
    out << (any_face ? " (open to particles: a centre beyond the face is removed)\n" : " none\n");
    for (std::size_t b = 0; b < c.removal.boxes.size(); ++b) {
        const auto& box = c.removal.boxes[b];
        std::snprintf(line, sizeof line,
                      "  removal box %zu: (%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g) m\n", b + 1,
                      box.lo_m.x, box.lo_m.y, box.lo_m.z, box.hi_m.x, box.hi_m.y, box.hi_m.z);
        out << line;
    }
}

/// The initial particles against the domain and each other, the test `run` applies at the start
/// (particle_check.hpp). Returns 2 when it found a problem; `degenerate` when a particle has no
/// positive finite radius or mass.
int check_particles(const Case& c, const std::vector<particles::NewParticle>& ps, std::ostream& out,
                    bool& degenerate) {
    const auto problems = check_initial_particles(c, ps);
    degenerate = problems.degenerate > 0;
    if (!problems.any()) {
        out << "  inside the domain, no coincident pair, no overlap above "
               "stability.overlap_error\n";
        return 0;
    }
    out << "  ERROR: " << problems.report() << "\n";
    return 2;
}

} // namespace

int check_case(const Case& c, int ranks, std::ostream& out) {
    char line[256];
    const auto names = material_names(c);
    const auto ps = generate_case_particles(c);
    const auto model = contact_model(c);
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
    // the particles the feeders will bring: their t_c/dt is checked as the run does before the
    // first one arrives (Simulation::collision_times)
    for (const auto& f : c.feeders) {
        auto& fm = min_mass[static_cast<std::size_t>(f.material_index)];
        fm = std::min(fm, f.particle_mass());
    }
    for (std::size_t m = 0; m < names.size(); ++m) {
        std::snprintf(line, sizeof line, "  %-16s %10ld\n", names[m].c_str(), count[m]);
        out << line;
    }
    const Vec3 L = c.domain.hi_m - c.domain.lo_m;
    std::snprintf(line, sizeof line, "  %-16s %10zu   (solid volume fraction of the box %.4f)\n",
                  "total", ps.size(), volume / (L.x * L.y * L.z));
    out << line;
    bool degenerate = false;
    if (check_particles(c, ps, out, degenerate) != 0) status = 2;
    // particles of no size: the collision times, the gas grid against d_max and the
    // decomposition have nothing to work with
    if (degenerate) return status;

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
        if (ct.limited()) {
            std::snprintf(line, sizeof line,
                          "  %-22s (softened by stability.min_tc_steps from t_c = %.4g s, "
                          "t_c/dt = %.3g)\n",
                          "", ct.tc_law_s, ct.tc_law_s / c.time.dt_s);
            out << line;
        }
    }

    if (c.gas.enabled && !ps.empty() && check_gas(c, 2 * rmax, out) != 0) status = 2;
    if (c.heat.enabled) check_heat(c, out);
    if (c.chemistry.enabled) check_chemistry(c, out);
    check_feeding(c, out);

    // decomposition
    const double range = 2 * rmax + c.neighbor.skin_m;
    decomposition::CostHistogram h;
    for (int d = 0; d < 3; ++d)
        h.bins[static_cast<std::size_t>(d)] =
            std::max(1, static_cast<int>(std::floor(L[d] / range)));
    h.cost.assign(static_cast<std::size_t>(h.bins[0]) * h.bins[1] * h.bins[2], 0.0);
    for (const auto& p : ps) {
        int b[3];
        // the bin clamped as a double: a particle far outside (reported above) casts no huge value
        for (int d = 0; d < 3; ++d) {
            const double n = h.bins[static_cast<std::size_t>(d)];
            b[d] = static_cast<int>(std::clamp((p.x[d] - c.domain.lo_m[d]) / L[d] * n, 0.0, n - 1));
        }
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
    if (c.gas.enabled) {
        out << "  (with the gas phase the particles' cuts lie on bins of whole gas cells, at "
               "least 3 per block and axis, so they differ slightly)\n";
        const grid::GridGeometry geom{c.domain.lo_m, c.domain.hi_m, c.gas.cells};
        const auto gas = grid::balanced_cell_cuts(geom, c.domain.periodic, ranks);
        if (gas.cells[0].empty()) {
            out << "  ERROR: the gas grid has too few cells for " << ranks
                << " blocks of at least 3 cells per axis\n";
            return 2;
        }
        std::snprintf(line, sizeof line,
                      "  gas solver: its own blocks %d x %d x %d balanced by cell count "
                      "(max/mean cells %.3f), cuts in cells:",
                      gas.dims[0], gas.dims[1], gas.dims[2], gas.imbalance);
        out << line;
        for (int d = 0; d < 3; ++d) {
            if (gas.dims[static_cast<std::size_t>(d)] == 1) continue;
            out << " "
                << "xyz"[d];
            for (int cell : gas.cells[static_cast<std::size_t>(d)]) out << " " << cell;
        }
        out << "\n";
    }
    return status;
}

} // namespace pyrobed::simulation
