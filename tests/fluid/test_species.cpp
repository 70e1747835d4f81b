// Gas species N2/tar/gas with tar cracking (fluid/species.hpp): tar cracking in plug flow
// against exp(−k4 L/u) with grid convergence (upwind and van Leer) and, with the paper's molar
// masses, against the variable-density quadrature; the species budget of an open box with
// particle-like tar and gas sources (per step and across steps), the bounds of the mass
// fractions, the cracking heat in the energy budget, rank invariance, a continuation through
// the named fields (what checkpoints and rebalancing move), the mixture viscosity in the
// momentum equation, the live continuity mass source R_f, and bad input.
#include "fluid_test_support.hpp"

#include "base/error.hpp"
#include "chemistry/kinetics.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

constexpr double pi = std::numbers::pi;

double sum_all(double v, MPI_Comm comm) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm);
    return v;
}

/// The thermal N2 of PHYSICS.md §2 with the species table and D(T) of the same section.
GasParams species_gas(double dt, ConvectionScheme scheme, double temperature) {
    GasParams p;
    p.model = GasModel::thermal;
    p.viscosity = 3.58e-5;
    p.molar_mass = 28.013;
    p.heat_capacity = 1121.0;
    p.conductivity = 0.0565;
    p.temperature = temperature;
    p.gravity = {0.0, 0.0, 0.0};
    p.dt = dt;
    p.convection = scheme;
    p.pressure.tolerance = 1e-12;
    p.pressure.max_iterations = 300;
    SpeciesParams sp;
    const auto table = reference_species();
    for (std::size_t k = 0; k < 3; ++k) sp.table[k] = table[k];
    sp.diffusivity = 1.65e-5;
    sp.diffusivity_reference_temperature = 298.2;
    sp.diffusivity_temperature_exponent = 1.75;
    p.species = sp;
    return p;
}

struct PlugResult {
    double outlet_ratio = 0.0; // Y_tar(L) / Y_tar,in
    double exact = 0.0;        // exp(−k4 L/U)
    double worst_budget = 0.0; // max over steps |residual| / (Δt Σ|flows|)
};

// Tar-laden N2 (Y_tar = 0.1) enters a channel of length L at U along x (periodic y, z, ε = 1),
// at the temperature of the gas, T = 873 K: k4 = 4.28e6 exp(−108e3/(8.314·873)) = 1.48 1/s,
// k4 L/U = 1.48 (Y_out/Y_in = 0.23). Steady plug flow without diffusion: d(ρ u Y)/dx =
// −k4 ρ Y with ρ u = G, so Y(L) = Y_in exp(−k4 L/u). The test isolates kinetics and
// transport: D = 0 (plug flow), ΔH4 = 0 (the temperature stays uniform: θ = 0 exactly) and
// M_tar = M_gas (= 30 kg/kmol: cracking keeps the molar mass, so at steady state, with
// Y_N2 = 0.9 everywhere, ρ and u = U are uniform). Run to t = 2.5 L/U: the inlet front has
// left 1.5 residence times before, and its numerically diffused tail at the outlet (upwind:
// D_num = U Δx (1 − CFL)/2, erfc(L/(2√(D_num t))) < 1e-4 at N = 20) is below the errors
// measured. Upwind at CFL 0.4 (Δt ∝ Δx; its error O(Δx)), van Leer with
// Δt ∝ Δx² (CFL 0.4 at N = 20): the split cracking step has a steady-state error O(Δt) that
// would otherwise hide the second order in space.
PlugResult plug_flow(int N, ConvectionScheme scheme, MPI_Comm comm,
                     bool paper_molar_masses = false) {
    int P = 1;
    MPI_Comm_size(comm, &P);
    constexpr double L = 0.1, U = 0.1, T = 873.0, Y0 = 0.1;
    const bool up = scheme == ConvectionScheme::upwind;
    const double dx = L / N;
    const double dt = up ? 0.4 * dx / U : 0.4 * (L / 20) / U * (20.0 / N) * (20.0 / N);
    const auto geom = test::box({L, 0.009, 0.009}, {N, 3, 3});
    const auto lay = test::layout(geom, {false, true, true}, comm, {P, 1, 1});
    GasParams prm = species_gas(dt, scheme, T);
    prm.species->diffusivity = 0.0;
    if (!paper_molar_masses) prm.species->table[1].molar_mass = 30.0;
    // the uniform plug flow has no shear and no temperature gradient: μ and k do not enter,
    // small values keep the explicit viscous and conduction limits above the convective one
    prm.viscosity = 1e-7;
    prm.conductivity = 0.0;
    for (GasSpecies& g : prm.species->table) {
        g.viscosity = prm.viscosity;
        g.conductivity = 0.0;
    }
    prm.pressure.tolerance = 1e-10;
    chemistry::Arrhenius k4 = chemistry::hu2019_tar_cracking();
    k4.enthalpy_j_per_kg = 0.0;
    prm.tar_cracking = k4;
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(0, -1) = test::inlet(U);
    bc.at(0, -1).temperature = T;
    bc.at(0, -1).mass_fractions = {Y0, 0.0};
    bc.at(0, +1) = test::outlet(101325.0);
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(1.0, 101325.0);
    REQUIRE(solver.check_time_step(s).ok());
    const int steps = static_cast<int>(std::lround(2.5 * L / U / dt));
    PlugResult r;
    for (int n = 0; n < steps; ++n) {
        const GasStepReport rep = solver.step(s);
        const SpeciesBudget& b = rep.species;
        for (std::size_t k = 0; k < 2; ++k) {
            const double scale = std::abs(b.boundary_convection[k]) +
                                 std::abs(b.boundary_diffusion[k]) + std::abs(b.cracking) +
                                 std::abs(b.particle_source[k]);
            if (scale > 0.0)
                r.worst_budget = std::max(r.worst_budget, std::abs(b.residual(k)) / (dt * scale));
        }
    }
    // the outlet face carries the last cell's value (zero gradient at the outlet)
    const grid::Field& yt = SpeciesTransport::mass_fraction(s, 0);
    double y_out = -1.0;
    grid::Field::for_each(yt.owned(), [&](int i, int j, int k) {
        if (i == N - 1) y_out = std::max(y_out, yt(i, j, k));
    });
    r.outlet_ratio = test::max_all(y_out, comm) / Y0;
    const double k = chemistry::arrhenius_rate(k4, T);
    r.exact = std::exp(-k * L / U);
    if (paper_molar_masses) {
        // tar (100 kg/kmol) → gas (30): the gas expands along the channel. With G = ρ_in U,
        // Y_tar + Y_gas = Y0, 1/M(y) = (1 − Y0)/M_N2 + y/M_tar + (Y0 − y)/M_gas and
        // G dy/dx = −k ρ(y) y, ρ = p M/(R T):  x(y) = G R T/(k p) ∫_y^{Y0} dy'/(M(y') y')
        //   = G R T/(k p) [((1 − Y0)/M_N2 + Y0/M_gas) ln(Y0/y) + (1/M_tar − 1/M_gas)(Y0 − y)];
        // Y(L) by Newton on x(y) = L (x decreasing in y)
        const auto& t = prm.species->table;
        const double a = (1.0 - Y0) / t[0].molar_mass + Y0 / t[2].molar_mass;
        const double b = 1.0 / t[1].molar_mass - 1.0 / t[2].molar_mass;
        const double m_in = 1.0 / (a + b * Y0);
        const double G = prm.p_thermo * m_in / (universal_gas_constant * T) * U;
        const double c = G * universal_gas_constant * T / (k * prm.p_thermo);
        double y = Y0 * r.exact;
        for (int it = 0; it < 50; ++it) {
            const double f = c * (a * std::log(Y0 / y) + b * (Y0 - y)) - L;
            const double df = c * (-a / y - b);
            y -= f / df;
        }
        r.exact = y / Y0;
    }
    return r;
}

} // namespace

TEST_CASE("tar cracking in plug flow converges to exp(-k4 L/u)",
          "[verification][species][plug_flow]") {
    const int ns[3] = {20, 40, 80};
    for (ConvectionScheme scheme : {ConvectionScheme::upwind, ConvectionScheme::van_leer}) {
        const bool up = scheme == ConvectionScheme::upwind;
        PlugResult r[3];
        double e[3];
        for (int q = 0; q < 3; ++q) {
            r[q] = plug_flow(ns[q], scheme, MPI_COMM_WORLD);
            e[q] = std::abs(r[q].outlet_ratio - r[q].exact) / r[q].exact;
        }
        const double o1 = std::log2(e[0] / e[1]), o2 = std::log2(e[1] / e[2]);
        if (grid::test::world_rank() == 0)
            std::printf("plug-flow tar cracking %s: Y_out/Y_in %.6f %.6f %.6f (exact %.6f), "
                        "relative errors %.3e %.3e %.3e, orders %.3f %.3f, worst budget %.1e\n",
                        up ? "upwind" : "van Leer", r[0].outlet_ratio, r[1].outlet_ratio,
                        r[2].outlet_ratio, r[0].exact, e[0], e[1], e[2], o1, o2,
                        std::max({r[0].worst_budget, r[1].worst_budget, r[2].worst_budget}));
        // the orders of the schemes (asymptotic: upwind 1, van Leer 2 on this smooth,
        // monotone profile where the limiter is inactive), with the spread of a pre-asymptotic
        // range
        if (up) {
            CHECK(o1 > 0.85);
            CHECK(o1 < 1.15);
            CHECK(o2 > 0.9);
            CHECK(o2 < 1.1);
            // the first-order error: the upwind balance of a cell, Y_i = Y_{i−1}/(1 + k4 Δx/U),
            // gives N ln(1 + k4 Δx/U) − k4 L/U ≈ ½ (k4 L/U)(k4 Δx/U) = 1.4 % at N = 80, and
            // the split cracking adds O(k4 Δt) of the same sign (measured 1.56 %,
            // orders 1.01, 1.00)
            CHECK(e[2] < 0.02);
        } else {
            // second order (measured 1.98, 2.00; 5.9e-4 at N = 80)
            CHECK(o1 > 1.7);
            CHECK(o2 > 1.8);
            CHECK(e[2] < 1e-3);
        }
        for (const PlugResult& x : r) CHECK(x.worst_budget < 1e-12);
    }
    // the paper's molar masses: the cracking expands the gas (u grows along the channel);
    // van Leer at N = 80 against the quadrature of the variable-density plug flow, within
    // 2.5 times the error of the constant-density case at the same grid (5.9e-4)
    const PlugResult v = plug_flow(80, ConvectionScheme::van_leer, MPI_COMM_WORLD, true);
    const double ev = std::abs(v.outlet_ratio - v.exact) / v.exact;
    if (grid::test::world_rank() == 0)
        std::printf("plug-flow tar cracking, paper molar masses, van Leer N = 80: Y_out/Y_in "
                    "%.6f (exact %.6f, constant-u estimate %.6f), relative error %.3e\n",
                    v.outlet_ratio, v.exact,
                    std::exp(-chemistry::arrhenius_rate(chemistry::hu2019_tar_cracking(), 873.0) *
                             0.1 / 0.1),
                    ev);
    CHECK(v.exact > std::exp(-chemistry::arrhenius_rate(chemistry::hu2019_tar_cracking(), 873.0)));
    CHECK(ev < 1.5e-3);
    CHECK(v.worst_budget < 1e-12);
}

namespace {

struct BoxRun {
    GasState state;
    double worst_budget = 0.0;       // |residual| / (Δt Σ|flows|), per step and species
    double worst_continuation = 0.0; // |mass_before(n+1) − mass_after(n)| / mass
    double worst_mass = 0.0;         // |species_mass(s) − mass_after| / mass
    double worst_heat = 0.0;         // energy budget residual / (Δt Σ|heat|)
    // the gas enthalpy across steps: |enthalpy_before(n+1) − enthalpy_after(n)| and
    // |gas_enthalpy(s) − enthalpy_after| after each step, / (Δt Σ|heat|)
    double worst_heat_continuation = 0.0, worst_enthalpy = 0.0;
    double reaction_heat_vs_cracking = 0.0;
    double y_min = 1.0, y_sum_max = 0.0;
    double tar = 0.0, gas = 0.0, cracking = 0.0, outflow_tar = 0.0; // net: outlet − patch
};

// An open box (inlet of pure N2 at 773 K below, outlet above, no-slip walls, a mass-inlet
// patch bringing tar-laden N2 at 800 K through a side wall), the particles' production of tar
// and gas as a smooth field S_tar, S_gas (R_f = S_tar + S_gas), a travelling ε_f field, tar
// cracking with the paper's constants at a raised A (so that cracking shows in 20 steps),
// ΔH4 = −42 kJ/kg, D(T) of PHYSICS.md, van Leer, the paper's molar masses (the mixture's
// density changes).
BoxRun box_run(MPI_Comm comm, const grid::GridGeometry& geom, int steps) {
    const auto lay = test::layout(geom, {false, false, false}, comm);
    GasParams prm = species_gas(1e-4, ConvectionScheme::van_leer, 773.0);
    prm.gravity = {0.0, 0.0, -9.81};
    chemistry::Arrhenius k4 = chemistry::hu2019_tar_cracking();
    k4.pre_exponential_per_s *= 1e3; // k4(773 K) ≈ 200 1/s: 2 % of the tar per step
    prm.tar_cracking = k4;
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.3);
    bc.at(2, -1).temperature = 773.0;
    bc.at(2, +1) = test::outlet(101325.0);
    MassInletPatch patch{0, +1, {0.002, 0.003}, {0.004, 0.006}, 1.2e-6, 800.0};
    patch.mass_fractions = {0.3, 0.05};
    bc.mass_inlets.push_back(patch);
    GasSolver solver(lay, prm, bc);
    BoxRun r{solver.make_state(1.0, 101325.0)};
    GasState& s = r.state;
    auto eps_at = [&](int i, int j, int k, double t) {
        const double x = geom.centre(0, i) / geom.hi[0], y = geom.centre(1, j) / geom.hi[1],
                     z = geom.centre(2, k) / geom.hi[2];
        return 0.65 + 0.2 * std::sin(2 * pi * (x + 0.3 * y)) * std::cos(pi * (z - 50.0 * t)) *
                          (1.0 - 0.5 * z);
    };
    std::vector<grid::Field> src(2, grid::Field(lay, grid::Stagger::cell, 0.0));
    grid::Field mass(lay, grid::Stagger::cell, 0.0);
    grid::Field::for_each(mass.owned(), [&](int i, int j, int k) {
        const double x = geom.centre(0, i) / geom.hi[0], z = geom.centre(2, k) / geom.hi[2];
        const double blob = std::exp(-20.0 * ((x - 0.4) * (x - 0.4) + (z - 0.3) * (z - 0.3)));
        src[0](i, j, k) = 2.0 * blob; // kg/m³/s: pyrolysis-like tar release
        src[1](i, j, k) = 0.7 * blob;
        mass(i, j, k) = src[0](i, j, k) + src[1](i, j, k);
    });
    CouplingInputs in;
    in.mass_source = &mass;
    in.species_source = &src;
    double last_after[2] = {0.0, 0.0}, last_enthalpy = 0.0;
    for (int n = 0; n <= steps; ++n) {
        grid::Field& e = n == 0 ? s.eps_f_prev : s.eps_f;
        grid::Field::for_each(e.owned(), [&](int i, int j, int k) {
            e(i, j, k) = eps_at(i, j, k, n * prm.dt);
            if (n == 0) s.eps_f(i, j, k) = e(i, j, k);
        });
        if (n == 0) continue;
        const GasStepReport rep = solver.step(s, in);
        const SpeciesBudget& b = rep.species;
        for (std::size_t q = 0; q < 2; ++q) {
            const double flows = std::abs(b.particle_source[q]) +
                                 std::abs(b.boundary_convection[q]) +
                                 std::abs(b.boundary_diffusion[q]) + std::abs(b.cracking);
            r.worst_budget = std::max(r.worst_budget, std::abs(b.residual(q)) / (b.dt * flows));
            const double m = solver.species_mass(s, q);
            r.worst_mass = std::max(r.worst_mass, std::abs(m - b.mass_after[q]) / m);
            if (n > 1)
                r.worst_continuation =
                    std::max(r.worst_continuation,
                             std::abs(b.mass_before[q] - last_after[q]) / last_after[q]);
            last_after[q] = b.mass_after[q];
        }
        const GasHeatBudget& h = rep.heat;
        const double heat = std::abs(h.heat_source) + std::abs(h.boundary_convection) +
                            std::abs(h.boundary_conduction) + std::abs(h.boundary_diffusion) +
                            std::abs(h.mass_source_enthalpy) + std::abs(h.reaction_heat) +
                            std::abs(h.composition_heat);
        r.worst_heat = std::max(r.worst_heat, std::abs(h.residual()) / (h.dt * heat));
        if (n > 1)
            r.worst_heat_continuation =
                std::max(r.worst_heat_continuation,
                         std::abs(h.enthalpy_before - last_enthalpy) / (h.dt * heat));
        last_enthalpy = h.enthalpy_after;
        r.worst_enthalpy = std::max(
            r.worst_enthalpy, std::abs(solver.gas_enthalpy(s) - h.enthalpy_after) / (h.dt * heat));
        r.reaction_heat_vs_cracking =
            std::max(r.reaction_heat_vs_cracking,
                     std::abs(h.reaction_heat - b.cracking_heat) / std::abs(b.cracking_heat));
        r.cracking = b.cracking;
        r.outflow_tar = b.outflow(0);
    }
    const grid::Field& yt = SpeciesTransport::mass_fraction(s, 0);
    const grid::Field& yg = SpeciesTransport::mass_fraction(s, 1);
    double ymin = 1.0, ysum = 0.0;
    grid::Field::for_each(yt.owned(), [&](int i, int j, int k) {
        ymin = std::min({ymin, yt(i, j, k), yg(i, j, k)});
        ysum = std::max(ysum, yt(i, j, k) + yg(i, j, k));
    });
    r.y_min = -test::max_all(-ymin, comm);
    r.y_sum_max = test::max_all(ysum, comm);
    r.tar = solver.species_mass(s, 0);
    r.gas = solver.species_mass(s, 1);
    return r;
}

} // namespace

TEST_CASE("species: the tar and gas budget closes per step and across steps",
          "[verification][mpi][species]") {
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const BoxRun r = box_run(MPI_COMM_WORLD, geom, 20);
    if (grid::test::world_rank() == 0)
        std::printf("species box: tar %.4e kg, gas %.4e kg, cracking %.3e kg/s, tar outflow "
                    "%.3e kg/s; budget residual %.1e, across steps %.1e, mass vs budget %.1e, "
                    "heat residual %.1e, across steps %.1e, state's enthalpy vs budget %.1e, "
                    "reaction heat vs cracking %.1e, min Y %.2e, max Y_tar + Y_gas %.4f\n",
                    r.tar, r.gas, r.cracking, r.outflow_tar, r.worst_budget, r.worst_continuation,
                    r.worst_mass, r.worst_heat, r.worst_heat_continuation, r.worst_enthalpy,
                    r.reaction_heat_vs_cracking, r.y_min, r.y_sum_max);
    CHECK(r.tar > 0.0);
    CHECK(r.gas > 0.0);
    CHECK(r.cracking > 0.0);    // the cracking ran
    CHECK(r.outflow_tar < 0.0); // in 2 ms the patch brings more tar than the outlet removes
    // round-off: per cell a handful of products of magnitude ~ the cell's flows, summed over
    // 576 cells: ~1e-14 of Σ|flows|
    CHECK(r.worst_budget < 1e-12);
    // across steps: the next step's mass is Σ (ε ρ)^{n+1} Y^{n+1} V, the same products as
    // the budget's mass_after up to one division and multiplication per cell
    CHECK(r.worst_continuation < 1e-13);
    CHECK(r.worst_mass < 1e-13);
    CHECK(r.worst_heat < 1e-12);
    // the gas enthalpy across steps (the energy corrector's mass and c_p are the state's):
    // the next step's enthalpy_before is the cracked composition's m c_p(Y') θ less the
    // composition heat, the state's a sum of m c_p(Y) θ: equal up to a few roundings per
    // cell of |m c_p θ| (measured 8.6e-14 at 1-4 ranks)
    CHECK(r.worst_heat_continuation < 1e-12);
    CHECK(r.worst_enthalpy < 1e-12);
    CHECK(r.reaction_heat_vs_cracking < 1e-12);
    // bounds: 0 <= Y_k and Y_tar + Y_gas <= 1 (N2 = 1 − Y_tar − Y_gas >= 0): the scheme is a
    // convex combination at CFL < 1 up to the continuity residual (1e-12 relative)
    CHECK(r.y_min > -1e-12);
    CHECK(r.y_sum_max < 1.0);
    CHECK(r.y_sum_max > 0.01); // the patch's tar-laden gas did enter
}

TEST_CASE("species: the mass fractions do not depend on the rank count",
          "[mpi][rank_invariance][species]") {
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const BoxRun par = box_run(MPI_COMM_WORLD, geom, 20);
    const BoxRun ser = box_run(MPI_COMM_SELF, geom, 20);
    double dmax = 0.0, ymax = 0.0;
    long long cells = 0;
    for (std::size_t q = 0; q < 2; ++q) {
        const grid::Field& a = SpeciesTransport::mass_fraction(par.state, q);
        const grid::Field& b = SpeciesTransport::mass_fraction(ser.state, q);
        grid::Field::for_each(a.owned(), [&](int i, int j, int k) {
            dmax = std::max(dmax, std::abs(a(i, j, k) - b(i, j, k)));
            ymax = std::max(ymax, b(i, j, k));
            ++cells;
        });
    }
    dmax = test::max_all(dmax, MPI_COMM_WORLD);
    ymax = test::max_all(ymax, MPI_COMM_WORLD);
    const double total = sum_all(static_cast<double>(cells), MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("species rank invariance at %d ranks: max Y %.3e, max |Y - Y_serial| %.2e\n",
                    grid::test::world_size(), ymax, dmax);
    CHECK(total == 2.0 * 8.0 * 6.0 * 12.0);
    CHECK(ymax > 0.01);
    // the species step is the same arithmetic on any partition; the velocities differ by the
    // PCG tolerance (1e-12), so Y by ~1e-12 of its range at most (as T, test_energy.cpp)
    CHECK(dmax < 1e-9 * ymax);
}

TEST_CASE("species: a state copied through its named fields continues bit for bit",
          "[mpi][species]") {
    // what checkpoints (service/gas_state_section.cpp) and rebalancing (GasPhase::take_state)
    // move: every field of named_fields(), the species among them
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const auto lay = test::layout(geom, {false, false, false}, MPI_COMM_WORLD);
    GasParams prm = species_gas(1e-4, ConvectionScheme::van_leer, 773.0);
    prm.tar_cracking = chemistry::hu2019_tar_cracking();
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.3);
    // a cold inlet, as the paper's 300 K N2 into the 773 K bed: the Dirichlet ghost
    // 2 T_in − T_c is negative, and D must come from the face temperature
    bc.at(2, -1).temperature = 300.0;
    bc.at(2, -1).mass_fractions = {0.2, 0.1};
    bc.at(2, +1) = test::outlet(101325.0);
    GasSolver solver(lay, prm, bc);
    GasState a = solver.make_state(1.0, 101325.0);
    for (int n = 0; n < 5; ++n) solver.step(a);
    GasState b = solver.make_state(1.0, 101325.0);
    const auto from = named_fields(std::as_const(a));
    const auto to = named_fields(b);
    REQUIRE(from.size() == to.size());
    REQUIRE(from.size() == 14); // 11 isothermal + temperature + Y_tar + Y_gas
    CHECK(from[12].first == "Y_tar");
    CHECK(from[13].first == "Y_gas");
    for (std::size_t q = 0; q < from.size(); ++q) {
        REQUIRE(from[q].first == to[q].first);
        grid::Field::for_each(from[q].second->owned(), [&](int i, int j, int k) {
            (*to[q].second)(i, j, k) = (*from[q].second)(i, j, k);
        });
    }
    b.time = a.time;
    b.step = a.step;
    solver.complete_ghosts(b);
    for (int n = 0; n < 5; ++n) {
        solver.step(a);
        solver.step(b);
    }
    double diff = 0.0, ymax = 0.0, bad = 0.0;
    for (std::size_t q = 0; q < 2; ++q) {
        const grid::Field& ya = SpeciesTransport::mass_fraction(a, q);
        const grid::Field& yb = SpeciesTransport::mass_fraction(b, q);
        grid::Field::for_each(ya.owned(), [&](int i, int j, int k) {
            diff = std::max(diff, std::abs(ya(i, j, k) - yb(i, j, k)));
            ymax = std::max(ymax, ya(i, j, k));
            if (!std::isfinite(ya(i, j, k)) || !std::isfinite(yb(i, j, k))) bad += 1.0;
        });
    }
    CHECK(sum_all(bad, MPI_COMM_WORLD) == 0.0);
    CHECK(test::max_all(ymax, MPI_COMM_WORLD) > 0.05); // the inlet's tar entered
    CHECK(test::max_all(diff, MPI_COMM_WORLD) == 0.0);
}

namespace {

/// Net outflow of an open box (inlet U below, outlet above, walls) with a uniform mass source
/// R_f, after 10 steps: {outflow − inflow, ∫R_f dV, continuity residual}.
std::array<double, 3> source_box(bool thermal, MPI_Comm comm) {
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const auto lay = test::layout(geom, {false, false, false}, comm);
    GasParams prm = test::air(1e-4);
    if (thermal) {
        prm = species_gas(1e-4, ConvectionScheme::van_leer, 773.0);
        prm.species.reset(); // N2: the released gas does not change the molar mass
    }
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.2);
    bc.at(2, -1).temperature = prm.temperature;
    bc.at(2, +1) = test::outlet(101325.0);
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(1.0, 101325.0);
    constexpr double R = 0.5; // kg/m³/s
    grid::Field mass(lay, grid::Stagger::cell, 0.0);
    grid::Field::for_each(mass.owned(), [&](int i, int j, int k) { mass(i, j, k) = R; });
    CouplingInputs in;
    in.mass_source = &mass;
    GasStepReport rep;
    for (int n = 0; n < 10; ++n) rep = solver.step(s, in);
    // net_outflow: Σ over the domain faces, the inlet's flux counted negative
    return {rep.net_outflow, R * geom.hi[0] * geom.hi[1] * geom.hi[2], rep.continuity_residual};
}

} // namespace

TEST_CASE("the continuity mass source R_f raises the outflow by its integral",
          "[verification][mpi][species]") {
    for (bool thermal : {false, true}) {
        const auto [extra, integral, residual] = source_box(thermal, MPI_COMM_WORLD);
        if (grid::test::world_rank() == 0)
            std::printf("mass source R_f (%s): outflow - inflow %.10e kg/s, integral of R_f "
                        "%.10e kg/s, relative difference %.2e, continuity residual %.1e\n",
                        thermal ? "thermal" : "isothermal", extra, integral,
                        std::abs(extra - integral) / integral, residual);
        // ρ stays uniform and constant (isothermal; thermal: the released N2 enters at the
        // cell's temperature, which stays the inlet's), so ∂(ερ)/∂t = 0 and the discrete
        // continuity gives outflow − inflow = ∫R dV to the pressure solver's residual: PCG at
        // 1e-12 relative on a right-hand side ~ R, i.e. ~1e-12 of ∫R dV; 1e-9 leaves room for
        // the sum over 576 cells and the inlet's flux.
        CHECK(residual < 1e-9);
        CHECK(std::abs(extra - integral) < 1e-9 * integral);
    }
}

TEST_CASE("bad gas species input is rejected with clear messages", "[unit][bad_input][species]") {
    const auto geom = test::box({0.01, 0.01, 0.01}, {4, 4, 4});
    const std::array<bool, 3> np{false, false, false};
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.1);
    bc.at(2, -1).temperature = 773.0;
    bc.at(2, +1) = test::outlet(101325.0);
    auto message = [&](const GasParams& p, const GasBoundaryConditions& b) {
        try {
            validate(p, b, geom, np);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    using Catch::Matchers::Contains;
    const GasParams good = species_gas(1e-5, ConvectionScheme::upwind, 773.0);
    CHECK(message(good, bc).empty());

    GasParams neg = good;
    neg.species->table[1].molar_mass = -100.0;
    CHECK_THAT(message(neg, bc), Contains("tar") && Contains("molar mass") && Contains("-100") &&
                                     Contains("kg/kmol"));

    GasBoundaryConditions yb = bc;
    yb.at(2, -1).mass_fractions = {1.2, 0.0};
    CHECK_THAT(message(good, yb),
               Contains("z-lo") && Contains("Y_tar") && Contains("1.2") && Contains("[0, 1]"));
    yb.at(2, -1).mass_fractions = {0.6, 0.6};
    CHECK_THAT(message(good, yb), Contains("exceed 1"));
    GasBoundaryConditions pb = bc;
    MassInletPatch patch{0, +1, {0.002, 0.002}, {0.006, 0.006}, 1e-6, 800.0};
    patch.mass_fractions = {0.1, -0.1};
    pb.mass_inlets.push_back(patch);
    CHECK_THAT(message(good, pb), Contains("patch 0") && Contains("Y_gas") && Contains("-0.1"));

    GasParams iso = good;
    iso.model = GasModel::isothermal;
    CHECK_THAT(message(iso, bc), Contains("thermal"));

    GasParams carrier = good;
    carrier.species->table[0].molar_mass = 29.0;
    CHECK_THAT(message(carrier, bc), Contains("carrier"));

    GasParams crack_only = test::air(1e-5);
    crack_only.tar_cracking = chemistry::hu2019_tar_cracking();
    CHECK_THAT(message(crack_only, bc), Contains("tar cracking") && Contains("species"));

    GasParams bad_a = good;
    bad_a.tar_cracking = chemistry::hu2019_tar_cracking();
    bad_a.tar_cracking->pre_exponential_per_s = -1.0;
    CHECK_THAT(message(bad_a, bc), Contains("pre-exponential") && Contains("1/s"));

    GasParams bad_d = good;
    bad_d.species->diffusivity = -1e-5;
    CHECK_THAT(message(bad_d, bc), Contains("diffusivity") && Contains("m²/s"));

    GasBoundaryConditions no_species = bc;
    no_species.at(2, -1).mass_fractions = {0.1, 0.0};
    GasParams n2 = good;
    n2.species.reset();
    CHECK_THAT(message(n2, no_species), Contains("need the gas species"));
}

TEST_CASE("species: the momentum equation uses the mixture viscosity",
          "[verification][mpi][species]") {
    // A shear wave u_x = A cos(π z/L_z) in a box periodic in x and y between a free-slip wall
    // (z-lo) and an outlet (z-hi; both: zero gradient of u_x, so the cosine is an eigenvector
    // of the discrete Laplacian), of uniform composition (Y_tar = 0.5, Y_gas = 0.2) and
    // temperature: no convection (u_x does not vary along x), no pressure (∇·u = 0), so the
    // explicit step is u ← u (1 − ν Δt λ) with λ = (2 − 2 cos(k Δz))/Δz², k = π/L_z, and
    // ν = μ_mix/ρ_mix, μ_mix = 0.3 μ_N2
    // + 0.5 μ_tar + 0.2 μ_gas = 3.174e-5 Pa s (N2: 3.58e-5). After 40 steps the amplitude
    // factor is (1 − ν Δt λ)^40 to round-off; the carrier's μ would give 0.03 less.
    const auto geom = test::box({0.004, 0.003, 0.012}, {4, 3, 12});
    const auto lay = test::layout(geom, {true, true, false}, MPI_COMM_WORLD);
    // Δt: viscous number 2 ν Δt Σ 1/Δx² = 0.5, ν Δt λ = 0.0086 per step
    GasParams prm = species_gas(2.5e-3, ConvectionScheme::van_leer, 773.0);
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(2, -1) = {GasBcType::free_slip_wall, 0.0, 0.0};
    bc.at(2, +1) = test::outlet(101325.0);
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(1.0, 101325.0);
    constexpr double A = 0.05, yt = 0.5, yg = 0.2;
    grid::Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        SpeciesTransport::mass_fraction(s, 0)(i, j, k) = yt;
        SpeciesTransport::mass_fraction(s, 1)(i, j, k) = yg;
    });
    const double kz = pi / geom.hi[2];
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) {
        s.u[0](i, j, k) = A * std::cos(kz * geom.centre(2, k));
    });
    // ρ of the mixture at the uniform T (the state's ρ follows after the first energy step)
    const auto& t = prm.species->table;
    const double m_mix = mixture_molar_mass(t, yt, yg);
    const double rho = prm.p_thermo * m_mix / (universal_gas_constant * prm.temperature);
    grid::Field::for_each(s.rho_f.owned(), [&](int i, int j, int k) {
        s.rho_f(i, j, k) = rho;
        s.rho_f_prev(i, j, k) = rho;
    });
    solver.complete_ghosts(s);
    const double mu_mix =
        (1.0 - yt - yg) * t[0].viscosity + yt * t[1].viscosity + yg * t[2].viscosity;
    const double dz = geom.spacing(2);
    const double lambda = (2.0 - 2.0 * std::cos(kz * dz)) / (dz * dz);
    constexpr int steps = 40;
    for (int n = 0; n < steps; ++n) solver.step(s);
    const double g = std::pow(1.0 - mu_mix / rho * prm.dt * lambda, steps);
    const double g_n2 = std::pow(1.0 - t[0].viscosity / rho * prm.dt * lambda, steps);
    double err = 0.0;
    long long n_faces = 0;
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) {
        err = std::max(err, std::abs(s.u[0](i, j, k) - A * g * std::cos(kz * geom.centre(2, k))));
        ++n_faces;
    });
    err = test::max_all(err, MPI_COMM_WORLD) / A;
    if (grid::test::world_rank() == 0)
        std::printf("mixture viscosity: amplitude factor %.6f (carrier's μ: %.6f), max error / A "
                    "%.2e\n",
                    g, g_n2, err);
    CHECK(sum_all(static_cast<double>(n_faces), MPI_COMM_WORLD) == 4.0 * 3.0 * 12.0);
    CHECK(g - g_n2 > 0.01); // the test can tell the two viscosities apart
    // round-off of 20 explicit steps of u ~ 0.05 m/s: ~1e-15 relative; the pressure
    // correction of a right-hand side of round-off only
    CHECK(err < 1e-10);
}
