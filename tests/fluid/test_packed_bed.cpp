// Frozen packed bed and hydrostatics.
// Packed bed: periodic side faces (the configuration; also with free-slip side walls),
// uniform superficial inlet at the bottom, pressure outlet at the top, uniform ε_f = 0.45, drag
// coefficient K = β from coupling's Gidaspow law (Ergun branch at ε_f ≤ 0.8) for the steady
// slip U/ε, particles at rest (S = 0), no gravity: the steady model-A balance gives
// -dp/dz = K U/ε², Ergun's pressure gradient.
// Hydrostatic: quiescent gas under gravity with a pressure outlet at the top.
#include "fluid_test_support.hpp"

#include "coupling/drag_models.hpp"
#include "coupling/reference_velocities.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

struct BedOutcome {
    double ergun = 0.0, worst = 0.0, worst_u = 0.0, max_residual = 0.0;
    int max_iterations = 0, last_iterations = 0;
};

/// 20 steps of the frozen bed on n cells (1 mm), x and y periodic or free-slip walls.
BedOutcome frozen_bed(grid::Index3 n, bool periodic_sides) {
    const int P = grid::test::world_size();
    const auto geom = test::box({0.001 * n[0], 0.001 * n[1], 0.001 * n[2]}, n);
    const auto L =
        test::layout(geom, {periodic_sides, periodic_sides, false}, MPI_COMM_WORLD, {1, 1, P});
    const double U = 0.2, eps = 0.45, d_p = 5e-4, p_out = 101325.0;
    GasParams prm = test::air(2e-5);
    GasBoundaryConditions bc = test::all(test::periodic());
    if (!periodic_sides)
        for (int d = 0; d < 2; ++d)
            for (int side : {-1, 1}) bc.at(d, side).type = GasBcType::free_slip_wall;
    bc.at(2, -1) = test::inlet(U);
    bc.at(2, +1) = test::outlet(p_out);
    GasSolver solver(L, prm, bc);
    GasState s = solver.make_state(eps, p_out);
    const double rho = prm.density(), mu = prm.viscosity;
    // K = Σ V_p β/ε_s / V_cell = ε_s β/ε_s = β
    const double beta =
        (1.0 - eps) * coupling::gidaspow_beta_over_eps_s({eps, rho, mu, d_p, U / eps});
    std::array<grid::Field, 3> K, S;
    for (int d = 0; d < 3; ++d) {
        K[static_cast<std::size_t>(d)] = grid::Field(L, grid::face_stagger(d), beta);
        S[static_cast<std::size_t>(d)] = grid::Field(L, grid::face_stagger(d), 0.0);
    }
    CouplingInputs in;
    in.drag_coefficient = &K;
    in.drag_source = &S;
    BedOutcome o;
    for (int step = 0; step < 20; ++step) {
        const auto rep = solver.step(s, in); // throws NumericalError if PCG does not converge
        o.max_iterations = std::max(o.max_iterations, rep.pressure.iterations);
        o.max_residual = std::max(o.max_residual, rep.pressure.relative_residual);
        o.last_iterations = rep.pressure.iterations;
    }
    coupling::ErgunInput bed;
    bed.d_p = d_p;
    bed.rho_f = rho;
    bed.mu_f = mu;
    o.ergun = coupling::ergun_pressure_gradient(bed, eps, U);
    const double dz = geom.spacing(2);
    grid::Field::for_each(s.u[2].owned(), [&](int i, int j, int k) {
        o.worst_u = std::max(o.worst_u, std::abs(s.u[2](i, j, k) - U / eps) / (U / eps));
        if (k == 0 || k == geom.n[2]) return; // the gradient between two cells
        const double dpdz = (s.p(i, j, k) - s.p(i, j, k - 1)) / dz;
        o.worst = std::max(o.worst, std::abs(-dpdz - o.ergun) / o.ergun);
    });
    for (int d = 0; d < 2; ++d) // lateral velocities stay zero
        grid::Field::for_each(s.u[static_cast<std::size_t>(d)].owned(), [&](int i, int j, int k) {
            o.worst_u = std::max(o.worst_u,
                                 std::abs(s.u[static_cast<std::size_t>(d)](i, j, k)) / (U / eps));
        });
    o.worst = test::max_all(o.worst, MPI_COMM_WORLD);
    o.worst_u = test::max_all(o.worst_u, MPI_COMM_WORLD);
    return o;
}

} // namespace

TEST_CASE("frozen packed bed: pressure gradient equals Ergun", "[mpi][verification][ergun]") {
    // Periodic x and y used to make PCG+PFMG stagnate (red-black smoothing forced hypre's
    // non-Galerkin coarse operators; docs/grid.md); free-slip side walls are the same flow.
    struct Case {
        grid::Index3 n;
        bool periodic;
    };
    for (const Case c : {Case{{8, 8, 16}, true}, Case{{4, 4, 24}, true}, Case{{8, 8, 16}, false}}) {
        const std::string name = std::to_string(c.n[0]) + "x" + std::to_string(c.n[1]) + "x" +
                                 std::to_string(c.n[2]) +
                                 (c.periodic ? " periodic x, y" : " free-slip sides");
        INFO(name);
        BedOutcome o;
        REQUIRE_NOTHROW(o = frozen_bed(c.n, c.periodic));
        if (grid::test::world_rank() == 0)
            std::printf("packed bed %s: Ergun -dp/dz %.2f Pa/m, max relative deviation %.2e, u "
                        "deviation %.2e, PCG iterations <= %d (last step %d), residual <= %.1e\n",
                        name.c_str(), o.ergun, o.worst, o.worst_u, o.max_iterations,
                        o.last_iterations, o.max_residual);
        // The discrete steady state is exactly uniform (1D incompressible flow), so the match
        // is at solver tolerance; 1 % is the requirement for the DPVM-deposited version.
        CHECK(o.worst < 1e-2);
        CHECK(o.worst < 1e-8);
        CHECK(o.worst_u < 1e-9);
        CHECK(o.max_iterations <= 30);
    }
}

TEST_CASE("hydrostatic gas stays at rest", "[mpi][verification][hydrostatic]") {
    int P = grid::test::world_size();
    const auto geom = test::box({0.004, 0.004, 0.012}, {4, 4, 12});
    const auto L = test::layout(geom, {false, false, false}, MPI_COMM_WORLD, {1, 1, P});
    const double p_out = 101325.0, g = 9.81;
    GasParams prm = test::air(1e-4);
    prm.gravity = {0.0, 0.0, -g};
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, +1) = test::outlet(p_out);
    GasSolver solver(L, prm, bc);
    GasState s = solver.make_state(1.0, p_out);
    for (int n = 0; n < 10; ++n) solver.step(s);
    const double rho = prm.density(), dz = geom.spacing(2);
    double umax = 0.0, perr = 0.0;
    for (int d = 0; d < 3; ++d)
        grid::Field::for_each(s.u[static_cast<std::size_t>(d)].owned(), [&](int i, int j, int k) {
            umax = std::max(umax, std::abs(s.u[static_cast<std::size_t>(d)](i, j, k)));
        });
    grid::Field::for_each(s.p.owned(), [&](int i, int j, int k) {
        const double depth = geom.hi[2] - geom.centre(2, k);
        perr = std::max(perr, std::abs(s.p(i, j, k) - (p_out + rho * g * depth)) / (rho * g * dz));
    });
    umax = test::max_all(umax, MPI_COMM_WORLD);
    perr = test::max_all(perr, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("hydrostatic: max |u| %.2e m/s (g dt = %.2e), p error %.2e of rho g dz\n", umax,
                    g * prm.dt, perr);
    // u* = g Δt is removed by the projection to the PCG tolerance (1e-12 relative): |u| is
    // round-off relative to g Δt; p is linear, exactly representable by the 2nd-order stencil
    CHECK(umax < 1e-9 * g * prm.dt);
    CHECK(perr < 1e-6);
}
