// Plane Poiseuille flow between no-slip walls at z = 0 and z = H, periodic in x and y, driven
// by a body force (gravity along x), ε_f = 1: the steady profile u = ρ g H²/(2μ) ζ(1 - ζ),
// ζ = z/H, against the discrete solution at 8, 16, 32 cells across.
#include "fluid_test_support.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

constexpr double H = 0.01;     // channel width, m
constexpr double u_max = 0.01; // centre-line velocity, m/s (Re = 6: convection is zero anyway)

double poiseuille_error(int N, MPI_Comm comm) {
    int P = 1;
    MPI_Comm_size(comm, &P);
    // 4 cells of width H along x and y: the explicit limit is set by Δz alone
    const auto geom = test::box({4 * H, 4 * H, H}, {4, 4, N});
    const auto L = test::layout(geom, {true, true, false}, comm, {1, 1, P});
    GasParams prm = test::air(1.0);
    const double rho = prm.density(), mu = prm.viscosity;
    prm.gravity = {8.0 * mu * u_max / (rho * H * H), 0.0, 0.0};
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(2, -1) = test::wall();
    bc.at(2, +1) = test::wall();
    GasSolver solver(L, prm, bc);
    GasState s = solver.make_state(1.0, 0.0);
    auto exact = [&](int k) {
        const double z = geom.centre(2, k) / H;
        return 4.0 * u_max * z * (1.0 - z);
    };
    // start from the analytic profile: the discrete steady state differs from it by O(Δz²)
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) { s.u[0](i, j, k) = exact(k); });
    solver.complete_ghosts(s);
    solver.set_dt(0.9 * solver.check_time_step(s).dt_viscous);
    // 0.8 H²/ν: the slowest mode decays by exp(-π² 0.8) = 3.7e-4 of the initial O(Δz²)
    // deviation, so the measured error is the discretisation error to < 0.1 %
    const double nu = mu / rho;
    const int steps = static_cast<int>(std::ceil(0.8 * H * H / nu / solver.params().dt));
    for (int n = 0; n < steps; ++n) solver.step(s);
    double err = 0.0;
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) {
        err = std::max(err, std::abs(s.u[0](i, j, k) - exact(k)) / u_max);
    });
    double wz = 0.0;
    grid::Field::for_each(
        s.u[2].owned(), [&](int i, int j, int k) { wz = std::max(wz, std::abs(s.u[2](i, j, k))); });
    CHECK(test::max_all(wz, comm) < 1e-12 * u_max); // unidirectional: no cross flow
    return test::max_all(err, comm);
}

} // namespace

TEST_CASE("plane Poiseuille flow converges at second order", "[verification][poiseuille]") {
    double e[3];
    const int ns[3] = {8, 16, 32};
    for (int q = 0; q < 3; ++q) e[q] = poiseuille_error(ns[q], MPI_COMM_WORLD);
    const double o1 = std::log2(e[0] / e[1]), o2 = std::log2(e[1] / e[2]);
    if (grid::test::world_rank() == 0)
        std::printf("Poiseuille max error / u_max: %.3e %.3e %.3e, orders %.3f %.3f\n", e[0], e[1],
                    e[2], o1, o2);
    // The ghost-mirror wall closure shifts the discrete parabola by ρ g Δz²/(8μ), i.e. the
    // relative error is exactly (Δz/H)² = 1/N² at steady state: orders 2 to < 1 %.
    CHECK(o1 > 1.8);
    CHECK(o2 > 1.8);
    CHECK(e[2] < 1.2 / (32.0 * 32.0));
}
