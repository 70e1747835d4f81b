// Frozen packed bed and hydrostatics.
// Packed bed: free-slip side walls, uniform superficial inlet at the bottom, pressure outlet at
// the top, uniform ε_f = 0.45, drag coefficient K = β from coupling's Gidaspow law (Ergun
// branch at ε_f ≤ 0.8) for the steady slip U/ε, particles at rest (S = 0), no gravity: the
// steady model-A balance gives -dp/dz = K U/ε², Ergun's pressure gradient.
// Hydrostatic: quiescent gas under gravity with a pressure outlet at the top.
#include "fluid_test_support.hpp"

#include "coupling/drag_models.hpp"
#include "coupling/reference_velocities.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace pyrobed;
using namespace pyrobed::fluid;

TEST_CASE("frozen packed bed: pressure gradient equals Ergun", "[mpi][verification][ergun]") {
    int P = grid::test::world_size();
    const auto geom = test::box({0.008, 0.008, 0.016}, {8, 8, 16});
    // free-slip side walls (equivalent to periodic for the uniform flow): periodic side faces
    // with the Dirichlet outlet make PCG+PFMG stagnate (docs/fluid.md, open issues)
    const auto L = test::layout(geom, {false, false, false}, MPI_COMM_WORLD, {1, 1, P});
    const double U = 0.2, eps = 0.45, d_p = 5e-4, p_out = 101325.0;
    GasParams prm = test::air(2e-5);
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(0, -1).type = GasBcType::free_slip_wall;
    bc.at(0, 1).type = GasBcType::free_slip_wall;
    bc.at(1, -1).type = GasBcType::free_slip_wall;
    bc.at(1, 1).type = GasBcType::free_slip_wall;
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
    int iters = 0;
    for (int n = 0; n < 20; ++n) iters = solver.step(s, in).pressure.iterations;
    coupling::ErgunInput bed;
    bed.d_p = d_p;
    bed.rho_f = rho;
    bed.mu_f = mu;
    const double ergun = coupling::ergun_pressure_gradient(bed, eps, U);
    double worst = 0.0, worst_u = 0.0;
    const double dz = geom.spacing(2);
    grid::Field::for_each(s.u[2].owned(), [&](int i, int j, int k) {
        worst_u = std::max(worst_u, std::abs(s.u[2](i, j, k) - U / eps) / (U / eps));
        if (k == 0 || k == geom.n[2]) return; // the gradient between two cells
        const double dpdz = (s.p(i, j, k) - s.p(i, j, k - 1)) / dz;
        worst = std::max(worst, std::abs(-dpdz - ergun) / ergun);
    });
    worst = test::max_all(worst, MPI_COMM_WORLD);
    worst_u = test::max_all(worst_u, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("packed bed: Ergun -dp/dz %.2f Pa/m, max relative deviation %.2e, u_z "
                    "deviation %.2e, PCG iterations %d\n",
                    ergun, worst, worst_u, iters);
    // The discrete steady state is exactly uniform (1D incompressible flow), so the match is
    // at solver tolerance; 1 % is the requirement for the DPVM-deposited version.
    CHECK(worst < 1e-2);
    CHECK(worst < 1e-8);
    CHECK(worst_u < 1e-9);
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
