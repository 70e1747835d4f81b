// Closed box (no-slip walls everywhere) with a prescribed time-varying ε_f field, as moving
// particles cause: a travelling wave and a breathing mode, each with zero sum over the cells,
// so Σ ε_f V is constant. The gas must follow: no flux through the walls, a compatible
// pressure equation (the removed rhs mean is round-off) and a cell-wise continuity residual at
// solver tolerance, so Σ ε_f ρ_f V stays constant to round-off.
#include "fluid_test_support.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <numbers>

using namespace pyrobed;
using namespace pyrobed::fluid;

TEST_CASE("closed box with moving particles conserves gas mass", "[mpi][conservation]") {
    constexpr double Lb = 0.006, pi = std::numbers::pi;
    const auto geom = test::box({Lb, Lb, 1.5 * Lb}, {6, 6, 9});
    const auto L = test::layout(geom, {false, false, false}, MPI_COMM_WORLD);
    GasParams prm = test::air(1e-4);
    prm.gravity = {0.0, 0.0, -9.81};
    prm.convection = ConvectionScheme::van_leer;
    GasSolver solver(L, prm, test::all(test::wall()));
    GasState s = solver.make_state(0.6, 0.0);
    auto eps_at = [&](int i, int j, int k, double t) {
        const double x = geom.centre(0, i), y = geom.centre(1, j), z = geom.centre(2, k);
        return 0.6 + 0.1 * std::sin(2 * pi * (x - 1.0 * t) / Lb) * std::cos(2 * pi * y / Lb) +
               0.05 * std::sin(2 * pi * t / 2e-3) * std::cos(2 * pi * x / Lb) *
                   std::cos(2 * pi * y / Lb) * std::cos(2 * pi * z / (1.5 * Lb));
    };
    auto set_eps = [&](grid::Field& f, double t) {
        grid::Field::for_each(f.owned(),
                              [&](int i, int j, int k) { f(i, j, k) = eps_at(i, j, k, t); });
    };
    set_eps(s.eps_f, 0.0);
    set_eps(s.eps_f_prev, 0.0);
    solver.complete_ghosts(s);
    const double m0 = solver.gas_mass(s);
    double worst_dm = 0.0, worst_res = 0.0, worst_mean = 0.0, max_u = 0.0;
    for (int n = 1; n <= 10; ++n) {
        const double before = solver.gas_mass(s);
        set_eps(s.eps_f, n * prm.dt);
        const GasStepReport r = solver.step(s);
        const double after = solver.gas_mass(s);
        worst_dm = std::max(worst_dm, std::abs(after - before) / m0);
        worst_res = std::max(worst_res, r.continuity_residual);
        worst_mean =
            std::max(worst_mean, std::abs(r.pressure.rhs_mean_removed) * prm.dt / prm.density());
        CHECK(r.net_outflow == 0.0); // wall faces carry u = 0 exactly
    }
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) {
        max_u = std::max(max_u, std::abs(s.u[0](i, j, k)));
    });
    max_u = test::max_all(max_u, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("closed box: max |ΔM|/M per step %.2e, continuity residual %.2e, removed "
                    "rhs mean %.2e, max |u_x| %.3f m/s\n",
                    worst_dm, worst_res, worst_mean, max_u);
    CHECK(max_u > 0.05);       // the gas does move
    CHECK(worst_dm < 1e-12);   // round-off of a 324-term sum
    CHECK(worst_mean < 1e-13); // Σ ∂(ερ)/∂t = 0 up to round-off: compatible equation
    CHECK(worst_res < 1e-9);   // PCG tolerance 1e-12 on ||b||, b ~ ∂(ερ)/∂t
}
