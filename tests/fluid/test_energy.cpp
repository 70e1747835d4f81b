// The thermal gas (GasModel::thermal, fluid/gas_energy.hpp): 1-D advection–diffusion of the
// gas temperature against the analytic erfc solution (orders of convergence, upwind and van
// Leer), the per-step heat budget in a closed adiabatic box with a heat source and with a
// fixed-temperature wall, rank invariance of T, the mixture rules, the state's named fields.
#include "fluid_test_support.hpp"

#include "fluid/gas_mixture.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

constexpr double pi = std::numbers::pi;

/// N2 at 773 K with the PHYSICS.md §2 properties.
GasParams nitrogen(double dt, ConvectionScheme scheme) {
    GasParams p;
    p.model = GasModel::thermal;
    p.viscosity = 3.58e-5;
    p.molar_mass = 28.013;
    p.heat_capacity = 1121.0;
    p.conductivity = 0.0565;
    p.temperature = 773.0;
    p.gravity = {0.0, 0.0, 0.0};
    p.dt = dt;
    p.convection = scheme;
    p.pressure.tolerance = 1e-12;
    p.pressure.max_iterations = 300;
    return p;
}

double sum_all(double v, MPI_Comm comm) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm);
    return v;
}

struct ErfcResult {
    double l1 = 0.0, max = 0.0, worst_budget = 0.0;
};

// Uniform flow U along x through a channel (inlet x-lo at T_in, outlet x-hi, periodic y and z,
// ε_f = 1), initially at T0: T = T0 + ΔT/2 [erfc((x − Ut)/(2√(αt))) + exp(Ux/α)
// erfc((x + Ut)/(2√(αt)))], α = k/(ρ c_p), the semi-infinite solution with T(0, t) = T_in.
// ΔT = T_in − T0 = 0.01 K: the density then varies by ΔT/T = 1.3e-5, so the flow stays uniform
// (u = U to 1.3e-5, a front shift of 1.3e-5 U t) and α constant, far below the discretisation
// errors measured (> 1e-4 ΔT); round-off (1e-13 K at 773 K) is 1e-11 of ΔT. The full solver
// runs (variable density on), nothing is held fixed.
// Δt ∝ Δx² (diffusion number 0.46, CFL 0.4 at N = 25): the forward-Euler error O(Δt) is
// O(Δx²), so the measured order is the spatial one.
ErfcResult erfc_case(int N, ConvectionScheme scheme, MPI_Comm comm) {
    int P = 1;
    MPI_Comm_size(comm, &P);
    constexpr double L = 0.05, U = 0.02, T0 = 773.0, dT = 0.01, t_end = 0.2;
    const double dt = 8e-3 * (25.0 / N) * (25.0 / N);
    const auto geom = test::box({L, 0.04, 0.04}, {N, 4, 4});
    const auto lay = test::layout(geom, {false, true, true}, comm, {P, 1, 1});
    GasParams prm = nitrogen(dt, scheme);
    prm.temperature = T0;
    // the pressure right-hand side is only the expansion of the 0.01 K front (||b|| ~ 1e-4
    // kg/m³/s against flux terms of ~20): 1e-12 of it is below their round-off
    prm.pressure.tolerance = 1e-8;
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(0, -1) = test::inlet(U);
    bc.at(0, -1).temperature = T0 + dT;
    bc.at(0, +1) = test::outlet(101325.0);
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(1.0, 101325.0);
    REQUIRE(solver.check_time_step(s).ok());
    const int steps = static_cast<int>(std::lround(t_end / dt));
    ErfcResult r;
    for (int n = 0; n < steps; ++n) {
        const GasStepReport rep = solver.step(s);
        // the budget with inflow and outflow: ΔH = Δt (convection in + conduction in)
        const double scale =
            std::abs(rep.heat.boundary_convection) + std::abs(rep.heat.boundary_conduction);
        r.worst_budget = std::max(r.worst_budget, std::abs(rep.heat.residual()) / (dt * scale));
    }
    const double rho = solver.energy()->density(T0);
    const double alpha = prm.conductivity / (rho * prm.heat_capacity), t = steps * dt;
    const double w = 2.0 * std::sqrt(alpha * t);
    double l1 = 0.0, mx = 0.0;
    long long cells = 0;
    grid::Field::for_each(s.temperature.owned(), [&](int i, int j, int k) {
        const double x = geom.centre(0, i);
        const double exact = T0 + 0.5 * dT *
                                      (std::erfc((x - U * t) / w) +
                                       std::exp(U * x / alpha) * std::erfc((x + U * t) / w));
        const double e = std::abs(s.temperature(i, j, k) - exact) / dT;
        l1 += e;
        mx = std::max(mx, e);
        ++cells;
    });
    const double total = sum_all(static_cast<double>(cells), comm);
    CHECK(total == static_cast<double>(N * 16)); // every cell compared
    r.l1 = sum_all(l1, comm) / total;
    r.max = test::max_all(mx, comm);
    return r;
}

} // namespace

TEST_CASE("thermal gas: advection-diffusion of T converges to the erfc solution",
          "[verification][mpi][energy]") {
    const int ns[3] = {25, 50, 100};
    for (ConvectionScheme scheme : {ConvectionScheme::upwind, ConvectionScheme::van_leer}) {
        ErfcResult e[3];
        for (int q = 0; q < 3; ++q) e[q] = erfc_case(ns[q], scheme, MPI_COMM_WORLD);
        const double o1 = std::log2(e[0].l1 / e[1].l1), o2 = std::log2(e[1].l1 / e[2].l1);
        const bool up = scheme == ConvectionScheme::upwind;
        if (grid::test::world_rank() == 0)
            std::printf("erfc %s: L1 error / dT %.3e %.3e %.3e (max %.3e %.3e %.3e), L1 orders "
                        "%.3f %.3f, worst budget residual %.1e\n",
                        up ? "upwind" : "van Leer", e[0].l1, e[1].l1, e[2].l1, e[0].max, e[1].max,
                        e[2].max, o1, o2,
                        std::max({e[0].worst_budget, e[1].worst_budget, e[2].worst_budget}));
        for (const ErfcResult& r : e) CHECK(r.worst_budget < 1e-12); // measured 2e-14
        if (up) {
            // first order, approached from below: the O(Δx²) parts (central conduction, the
            // Euler error with Δt ∝ Δx², the CFL factor (1 − C) of the numerical diffusion
            // U Δx/2 (1 − C), C ∝ Δx) have the opposite sign. The fit e = a Δx − b Δx² through
            // the two finer grids must predict the coarse one to 5 % (it does to ~2 %) with
            // a > 0: the leading term is first order.
            const double b = 2.0 * (2.0 * e[2].l1 - e[1].l1), a = e[1].l1 + b; // Δx in units
            const double predicted = 2.0 * a - 4.0 * b;                        // of the middle
            if (grid::test::world_rank() == 0)
                std::printf("erfc upwind: fit a dx - b dx^2 (dx of N = 50 = 1): a %.3e, b %.3e, "
                            "predicted coarse error %.3e\n",
                            a, b, predicted);
            CHECK(a > 0.0);
            CHECK(std::abs(predicted - e[0].l1) < 0.05 * e[0].l1);
            CHECK(o1 > 0.6);
            CHECK(o2 > 0.8);
            CHECK(o2 < 1.2);
        } else {
            CHECK(o1 > 1.3); // TVD: second order away from extrema (measured 1.89, 1.95)
            CHECK(o2 > 1.3);
        }
        CHECK(e[2].l1 < e[0].l1);
    }
}

namespace {

// A closed 6 x 6 x 9 box (no-slip walls), ε_f = 0.6, van Leer, gravity, heated and cooled by
// Q = Q0 sin(2π x/L) cos(2π y/L) (1 + z/H) (positive and negative cells, up to ~3 K per step),
// the flow the solver makes of the expansion.
struct BoxRun {
    double worst_residual = 0.0;  // |ΔH − Δt Σ heat in| / (Δt (Σ |Q| V + |boundary|))
    double worst_before = 0.0;    // |enthalpy_before − gas_enthalpy(state)| / scale
    double worst_wall_flux = 0.0; // fixed wall: |budget conduction − independent sum| / sum
    double max_u = 0.0, t_range = 0.0;
    double boundary_convection = 0.0, boundary_conduction = 0.0; // last step
};

BoxRun heated_box(bool fixed_wall, MPI_Comm comm) {
    constexpr double Lb = 0.006, Q0 = 3e6, T_wall = 823.0;
    const auto geom = test::box({Lb, Lb, 1.5 * Lb}, {6, 6, 9});
    const auto lay = test::layout(geom, {false, false, false}, comm);
    GasParams prm = nitrogen(1e-4, ConvectionScheme::van_leer);
    prm.gravity = {0.0, 0.0, -9.81};
    GasBoundaryConditions bc = test::all(test::wall());
    if (fixed_wall) {
        bc.at(2, -1).thermal = WallThermal::fixed;
        bc.at(2, -1).temperature = T_wall;
    }
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(0.6, 0.0);
    grid::Field q(lay, grid::Stagger::cell);
    double abs_q = 0.0;
    grid::Field::for_each(q.owned(), [&](int i, int j, int k) {
        const double x = geom.centre(0, i), y = geom.centre(1, j), z = geom.centre(2, k);
        q(i, j, k) =
            Q0 * std::sin(2 * pi * x / Lb) * std::cos(2 * pi * y / Lb) * (1.0 + z / (1.5 * Lb));
        abs_q += std::abs(q(i, j, k)) * geom.cell_volume();
    });
    abs_q = sum_all(abs_q, comm);
    CouplingInputs in;
    in.heat_source = &q;
    BoxRun r;
    const double h = geom.spacing(2), area = geom.cell_volume() / h;
    for (int n = 0; n < 10; ++n) {
        const double before = solver.gas_enthalpy(s);
        // the wall's conduction from T^n, summed apart: ε k (T_w − T_c)/(Δz/2) A
        double wall = 0.0;
        if (fixed_wall)
            grid::Field::for_each(s.temperature.owned(), [&](int i, int j, int k) {
                if (k == 0)
                    wall += s.eps_f(i, j, k) * prm.conductivity *
                            (T_wall - s.temperature(i, j, k)) / (0.5 * h) * area;
            });
        wall = sum_all(wall, comm);
        const GasStepReport rep = solver.step(s, in);
        const GasHeatBudget& b = rep.heat;
        const double scale = abs_q + std::abs(b.boundary_conduction);
        r.worst_residual = std::max(r.worst_residual, std::abs(b.residual()) / (prm.dt * scale));
        r.worst_before =
            std::max(r.worst_before, std::abs(b.enthalpy_before - before) / (prm.dt * scale));
        if (fixed_wall)
            r.worst_wall_flux =
                std::max(r.worst_wall_flux, std::abs(b.boundary_conduction - wall) / wall);
        r.boundary_convection = b.boundary_convection;
        r.boundary_conduction = b.boundary_conduction;
        CHECK(b.heat_source ==
              Approx(sum_all(
                         [&] {
                             double v = 0.0;
                             grid::Field::for_each(q.owned(), [&](int i, int j, int k) {
                                 v += q(i, j, k) * geom.cell_volume();
                             });
                             return v;
                         }(),
                         comm))
                  .margin(1e-12 * abs_q));
    }
    double tmin = 1e30, tmax = -1e30;
    grid::Field::for_each(s.temperature.owned(), [&](int i, int j, int k) {
        tmin = std::min(tmin, s.temperature(i, j, k));
        tmax = std::max(tmax, s.temperature(i, j, k));
        r.max_u = std::max(r.max_u, std::abs(s.u[0](i, j, k)));
    });
    r.t_range = test::max_all(tmax, comm) + test::max_all(-tmin, comm);
    r.max_u = test::max_all(r.max_u, comm);
    return r;
}

} // namespace

TEST_CASE("thermal gas: the heat budget closes in a closed adiabatic box",
          "[verification][mpi][energy]") {
    const BoxRun r = heated_box(false, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("heated closed box: budget residual %.2e, enthalpy_before vs gas_enthalpy "
                    "%.2e (relative to dt sum |Q| V), T range %.2f K, max |u_x| %.4f m/s\n",
                    r.worst_residual, r.worst_before, r.t_range, r.max_u);
    CHECK(r.t_range > 5.0);              // the source does heat and cool (30 K over 10 steps)
    CHECK(r.max_u > 1e-3);               // and the gas moves
    CHECK(r.boundary_convection == 0.0); // walls: u = 0 exactly
    CHECK(r.boundary_conduction == 0.0); // adiabatic: mirrored ghosts
    // round-off: per cell H ~ m c_p (T − T_ref) with |T − T_ref| <= 30 K against the ~1 K per
    // step of the source, summed over 324 cells: ~1e-14
    CHECK(r.worst_residual < 1e-12);
    CHECK(r.worst_before < 1e-12);
}

TEST_CASE("thermal gas: a fixed-temperature wall's heat flow is the budget's",
          "[verification][mpi][energy]") {
    const BoxRun r = heated_box(true, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("heated box, fixed wall at 823 K: budget residual %.2e, wall conduction "
                    "%.4e W (vs the independent sum %.2e), T range %.2f K\n",
                    r.worst_residual, r.boundary_conduction, r.worst_wall_flux, r.t_range);
    CHECK(r.boundary_conduction > 0.0); // the 823 K wall heats the 773 K gas
    CHECK(r.boundary_convection == 0.0);
    CHECK(r.worst_residual < 1e-12);
    CHECK(r.worst_wall_flux < 1e-12); // the same sum in another order
}

namespace {

// The rank-invariance case of test_rank_invariance.cpp made thermal: inlet at 873 K (bottom),
// outlet (top), a fixed wall at 700 K (x-lo, free slip), a mass-inlet patch at 600 K (x-hi),
// a travelling ε_f field, a heat source, van Leer, 20 steps.
GasState thermal_run(MPI_Comm comm, const grid::GridGeometry& geom) {
    const auto lay = test::layout(geom, {false, false, false}, comm);
    GasParams prm = nitrogen(1e-4, ConvectionScheme::van_leer);
    prm.gravity = {0.0, 0.0, -9.81};
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.3);
    bc.at(2, -1).temperature = 873.0;
    bc.at(2, +1) = test::outlet(101325.0);
    bc.at(0, -1).type = GasBcType::free_slip_wall;
    bc.at(0, -1).thermal = WallThermal::fixed;
    bc.at(0, -1).temperature = 700.0;
    bc.mass_inlets.push_back({0, +1, {0.002, 0.003}, {0.004, 0.006}, 1.2e-6, 600.0});
    GasSolver solver(lay, prm, bc);
    GasState s = solver.make_state(1.0, 101325.0);
    auto eps_at = [&](int i, int j, int k, double t) {
        const double x = geom.centre(0, i) / geom.hi[0], y = geom.centre(1, j) / geom.hi[1],
                     z = geom.centre(2, k) / geom.hi[2];
        return 0.65 + 0.2 * std::sin(2 * pi * (x + 0.3 * y)) * std::cos(pi * (z - 50.0 * t)) *
                          (1.0 - 0.5 * z);
    };
    grid::Field q(lay, grid::Stagger::cell);
    grid::Field::for_each(q.owned(), [&](int i, int j, int k) {
        q(i, j, k) = 2e6 * std::cos(2 * pi * geom.centre(0, i) / geom.hi[0]) *
                     std::sin(pi * geom.centre(2, k) / geom.hi[2]);
    });
    CouplingInputs in;
    in.heat_source = &q;
    for (int n = 0; n <= 20; ++n) {
        grid::Field& e = n == 0 ? s.eps_f_prev : s.eps_f;
        grid::Field::for_each(e.owned(), [&](int i, int j, int k) {
            e(i, j, k) = eps_at(i, j, k, n * prm.dt);
            if (n == 0) s.eps_f(i, j, k) = e(i, j, k);
        });
        if (n > 0) solver.step(s, in);
    }
    return s;
}

} // namespace

TEST_CASE("thermal gas: the temperature does not depend on the rank count",
          "[mpi][rank_invariance][energy]") {
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const GasState par = thermal_run(MPI_COMM_WORLD, geom);
    const GasState ser = thermal_run(MPI_COMM_SELF, geom);
    double dmax = 0.0, tmin = 1e30, tmax = -1e30;
    long long cells = 0;
    grid::Field::for_each(par.temperature.owned(), [&](int i, int j, int k) {
        dmax = std::max(dmax, std::abs(par.temperature(i, j, k) - ser.temperature(i, j, k)));
        tmin = std::min(tmin, ser.temperature(i, j, k));
        tmax = std::max(tmax, ser.temperature(i, j, k));
        ++cells;
    });
    dmax = test::max_all(dmax, MPI_COMM_WORLD);
    const double range = test::max_all(tmax, MPI_COMM_WORLD) + test::max_all(-tmin, MPI_COMM_WORLD);
    const double total = sum_all(static_cast<double>(cells), MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("thermal rank invariance at %d ranks: T range %.2f K, max |T - T_serial| "
                    "%.2e K\n",
                    grid::test::world_size(), range, dmax);
    CHECK(total == 8.0 * 6.0 * 12.0);
    CHECK(range > 10.0); // inlet, wall, patch and source do change T
    // the temperature step itself is the same arithmetic on any partition; the velocities
    // differ by the PCG tolerance (1e-12, test_rank_invariance: u to 1e-15 relative), so T by
    // ~1e-12 of its range at most
    CHECK(dmax < 1e-9 * range);
}

TEST_CASE("gas mixture properties follow PHYSICS.md §2", "[unit][energy]") {
    const auto sp = reference_species();
    REQUIRE(sp.size() == 3);
    const double y[3] = {0.9, 0.06, 0.04};
    const MixtureProperties m = mixture_properties(sp, y);
    // by hand: 1/(0.9/28.013 + 0.06/100 + 0.04/30) = 1/0.0340609 = 29.3591 kg/kmol;
    // c_p = 0.9·1121 + 0.06·2500 + 0.04·1100 = 1202.9 J/kg/K; μ = 3.522e-5; k = 0.05343
    CHECK(m.molar_mass == Approx(1.0 / (0.9 / 28.013 + 0.0006 + 0.04 / 30.0)).epsilon(1e-15));
    CHECK(m.molar_mass == Approx(29.3591).epsilon(1e-5));
    CHECK(m.heat_capacity == Approx(1202.9).epsilon(1e-14));
    CHECK(m.viscosity == Approx(3.522e-5).epsilon(1e-14));
    CHECK(m.conductivity == Approx(0.05343).epsilon(1e-13));
    const double pure[3] = {1.0, 0.0, 0.0};
    const MixtureProperties n2 = mixture_properties(sp, pure);
    CHECK(n2.molar_mass == Approx(28.013).epsilon(1e-15));
    CHECK(n2.heat_capacity == 1121.0);
}

TEST_CASE("the temperature is a named gas field only in the thermal model", "[unit][energy]") {
    const auto geom = test::box({0.006, 0.006, 0.006}, {6, 6, 6});
    const auto lay = test::layout(geom, {false, false, false}, MPI_COMM_SELF);
    GasSolver cold(lay, test::air(1e-5), test::all(test::wall()));
    const GasState a = cold.make_state();
    CHECK_FALSE(a.thermal());
    CHECK(named_fields(a).size() == 11);
    for (const auto& [name, f] : named_fields(a)) CHECK(name != "temperature");
    GasSolver hot(lay, nitrogen(1e-5, ConvectionScheme::upwind), test::all(test::wall()));
    const GasState b = hot.make_state();
    REQUIRE(b.thermal());
    const auto list = named_fields(b);
    REQUIRE(list.size() == 12);
    CHECK(list.back().first == "temperature");
    CHECK(list.back().second == &b.temperature);
    CHECK(b.temperature(2, 3, 4) == 773.0);
    CHECK(b.rho_f(2, 3, 4) == Approx(101325.0 * 28.013 / (universal_gas_constant * 773.0)));
    const TimeStepCheck c = hot.check_time_step(b);
    CHECK(c.thermal);
    // α = k/(ρ c_p) = 0.0565/(0.44163 · 1121) = 1.1413e-4 m²/s; 2 α Δt · 3/Δx² with Δx = 1 mm
    CHECK(c.thermal_number == Approx(2.0 * 0.0565 / (b.rho_f(0, 0, 0) * 1121.0) * 1e-5 * 3e6));
    CHECK_FALSE(cold.check_time_step(a).thermal);
}
