// Rank invariance: a small 3D case (inlet at the bottom, outlet at the top, no-slip side walls)
// with a non-uniform, time-varying ε_f field and a non-uniform drag field, van Leer convection,
// 20 fluid steps: the result at 1-4 ranks (uneven cuts) equals a serial run of the same case
// (computed on every rank on MPI_COMM_SELF) to 1e-8 relative.
#include "fluid_test_support.hpp"

#include "coupling/drag_models.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <numbers>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

constexpr double pi = std::numbers::pi;

struct Run {
    GasState state;
    double pressure_residual = 0.0;
    int iterations = 0;
};

Run run(MPI_Comm comm, const grid::GridGeometry& geom) {
    const auto L = test::layout(geom, {false, false, false}, comm);
    GasParams prm = test::air(1e-4);
    prm.gravity = {0.0, 0.0, -9.81};
    prm.convection = ConvectionScheme::van_leer;
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.3);
    bc.at(2, +1) = test::outlet(101325.0);
    bc.at(0, -1).type = GasBcType::free_slip_wall;
    bc.mass_inlets.push_back({0, +1, {0.002, 0.003}, {0.004, 0.006}, 1.2e-6}); // 6 faces
    GasSolver solver(L, prm, bc);
    Run r{solver.make_state(1.0, 101325.0)};
    GasState& s = r.state;
    auto eps_at = [&](int i, int j, int k, double t) {
        const double x = geom.centre(0, i) / geom.hi[0], y = geom.centre(1, j) / geom.hi[1],
                     z = geom.centre(2, k) / geom.hi[2];
        return 0.65 + 0.2 * std::sin(2 * pi * (x + 0.3 * y)) * std::cos(pi * (z - 50.0 * t)) *
                          (1.0 - 0.5 * z);
    };
    std::array<grid::Field, 3> Kc; // K from Gidaspow at a 0.5 m/s slip, cell values to faces
    grid::Field kcell(L, grid::Stagger::cell);
    for (int n = 0; n <= 20; ++n) {
        grid::Field& e = n == 0 ? s.eps_f_prev : s.eps_f;
        grid::Field::for_each(e.owned(), [&](int i, int j, int k) {
            e(i, j, k) = eps_at(i, j, k, n * prm.dt);
            if (n == 0) s.eps_f(i, j, k) = e(i, j, k);
        });
        if (n == 0) continue;
        grid::Field::for_each(kcell.owned(), [&](int i, int j, int k) {
            const double ef = s.eps_f(i, j, k);
            kcell(i, j, k) = (1.0 - ef) * coupling::gidaspow_beta_over_eps_s(
                                              {ef, prm.density(), prm.viscosity, 5e-4, 0.5});
        });
        solver.cell_to_faces(kcell, Kc);
        CouplingInputs in;
        in.drag_coefficient = &Kc;
        const GasStepReport rep = solver.step(s, in);
        r.pressure_residual = std::max(r.pressure_residual, rep.pressure.relative_residual);
        r.iterations = rep.pressure.iterations;
    }
    return r;
}

} // namespace

TEST_CASE("gas solver results do not depend on the rank count", "[mpi][rank_invariance]") {
    const auto geom = test::box({0.008, 0.006, 0.012}, {8, 6, 12});
    const Run par = run(MPI_COMM_WORLD, geom);
    const Run ser = run(MPI_COMM_SELF, geom);
    double umax = 0.0, du = 0.0, pmax = 0.0, dp = 0.0;
    for (int d = 0; d < 3; ++d) {
        const auto& a = par.state.u[static_cast<std::size_t>(d)];
        const auto& b = ser.state.u[static_cast<std::size_t>(d)];
        grid::Field::for_each(a.owned(), [&](int i, int j, int k) {
            umax = std::max(umax, std::abs(b(i, j, k)));
            du = std::max(du, std::abs(a(i, j, k) - b(i, j, k)));
        });
    }
    grid::Field::for_each(par.state.p.owned(), [&](int i, int j, int k) {
        pmax = std::max(pmax, std::abs(ser.state.p(i, j, k) - 101325.0));
        dp = std::max(dp, std::abs(par.state.p(i, j, k) - ser.state.p(i, j, k)));
    });
    umax = test::max_all(umax, MPI_COMM_WORLD);
    du = test::max_all(du, MPI_COMM_WORLD) / umax;
    pmax = test::max_all(pmax, MPI_COMM_WORLD);
    dp = test::max_all(dp, MPI_COMM_WORLD) / pmax;
    if (grid::test::world_rank() == 0)
        std::printf("rank invariance at %d ranks: max |u| %.3f m/s, rel. diff u %.2e, p %.2e; "
                    "PCG iterations %d, residual %.1e\n",
                    grid::test::world_size(), umax, du, dp, par.iterations, par.pressure_residual);
    // PCG tolerance 1e-12: the partitions differ only in the solver's reductions and PFMG's
    // block-wise relaxation; each partition's pressure meets the relative residual 1e-12 (same
    // iteration count), so the two solutions differ by about the tolerance at most on this
    // small, well-conditioned grid, and the explicit momentum update adds round-off only.
    // Measured 6.4e-16 .. 9.7e-16 (u) and 0 (p) at 2-4 ranks (Zen 3 VM); bound 1e-11, ten
    // times the tolerance.
    CHECK(umax > 0.1);
    CHECK(du < 1e-11);
    CHECK(dp < 1e-11);
}
