// Mass-inlet patches on wall faces: a 6 x 6 x 9 mm box, no-slip walls, a pressure outlet on top,
// one patch on the x-lo wall (no-slip) and one on the y-hi wall (free-slip) that spans the
// uneven rank cuts, with a travelling ε_f wave of zero cell sum (so Σ ε_f ρ_f V is fixed).
// Every step: each patch's measured mass flow Σ ρ_f ε_f u_n A equals its ṁ to round-off at
// 1-4 ranks, the outlet carries their sum (the discrete continuity equation summed over the
// box), the gas mass is constant, and the tangential velocity on the free-slip patch is zero.
#include "fluid_test_support.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <numbers>

using namespace pyrobed;
using namespace pyrobed::fluid;

namespace {

/// Gas mass flow into the domain through the owned faces of wall (axis, side) in the face
/// ranges of pf (all faces of the wall without pf), kg/s, summed over the ranks.
double inflow(const GasState& s, const grid::Layout& L, int axis, int side,
              const PatchFaces* pf = nullptr) {
    const auto& g = L.geometry();
    const auto ua = static_cast<std::size_t>(axis);
    double sum = 0.0;
    if (L.at_wall(axis, side)) {
        grid::CellBox box = L.owned_faces(axis);
        box.lo[ua] = side < 0 ? 0 : g.n[ua];
        box.hi[ua] = box.lo[ua] + 1;
        for (std::size_t t = 0; pf && t < 2; ++t) {
            const auto e = static_cast<std::size_t>(pf->axis[t]);
            box.lo[e] = std::max(box.lo[e], pf->first[t]);
            box.hi[e] = std::min(box.hi[e], pf->last[t]);
        }
        const double area = g.cell_volume() / g.spacing(axis);
        grid::Field::for_each(box, [&](int i, int j, int k) {
            grid::Index3 c{i, j, k};
            c[ua] = side < 0 ? 0 : g.n[ua] - 1;
            // the face's ρ_f ε_f as the solver's fluxes use it: the boundary cell's value
            sum += (side < 0 ? 1.0 : -1.0) * s.rho_f(c) * s.eps_f(c) * s.u[ua](i, j, k) * area;
        });
    }
    MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_DOUBLE, MPI_SUM, L.comm());
    return sum;
}

} // namespace

TEST_CASE("mass-inlet patches deliver their mass flow exactly", "[mpi][mass_inlet]") {
    constexpr double Lb = 0.006, pi = std::numbers::pi;
    const auto geom = test::box({Lb, Lb, 1.5 * Lb}, {6, 6, 9});
    const auto L = test::layout(geom, {false, false, false}, MPI_COMM_WORLD);
    GasParams prm = test::air(1e-4);
    prm.gravity = {0.0, 0.0, -9.81};
    prm.convection = ConvectionScheme::van_leer;
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, +1) = test::outlet(101325.0);
    bc.at(1, +1).type = GasBcType::free_slip_wall;
    // x-lo: y in [2, 4) mm, z in [2, 5) mm: 2 x 3 faces; y-hi: x centres 0.5 .. 4.5 mm (the
    // centre at 5.5 mm = hi is outside), z all 9: 5 x 9 faces
    bc.mass_inlets.push_back({0, -1, {0.002, 0.002}, {0.004, 0.005}, 2e-6});
    bc.mass_inlets.push_back({1, +1, {0.0005, 0.0}, {0.0055, 1.5 * Lb}, 1e-6});
    GasSolver solver(L, prm, bc);
    const PatchFaces pf0 = patch_faces(bc.mass_inlets[0], geom);
    const PatchFaces pf1 = patch_faces(bc.mass_inlets[1], geom);
    REQUIRE(pf0.count() == 6);
    REQUIRE(pf1.count() == 45);

    GasState s = solver.make_state(0.6, 101325.0);
    auto set_eps = [&](grid::Field& f, double t) {
        grid::Field::for_each(f.owned(), [&](int i, int j, int k) {
            const double x = geom.centre(0, i), y = geom.centre(1, j);
            f(i, j, k) =
                0.6 + 0.1 * std::sin(2 * pi * (x - 1.0 * t) / Lb) * std::cos(2 * pi * y / Lb);
        });
    };
    set_eps(s.eps_f, 0.0);
    set_eps(s.eps_f_prev, 0.0);
    solver.complete_ghosts(s);
    const double m0 = solver.gas_mass(s);
    double worst_patch = 0.0, worst_out = 0.0, worst_dm = 0.0, worst_tangential = 0.0;
    double worst_res = 0.0, worst_net = 0.0;
    int iterations = 0;
    auto check_patches = [&](double m0dot, double m1dot) {
        const double in0 = inflow(s, L, 0, -1, &pf0), in1 = inflow(s, L, 1, +1, &pf1);
        worst_patch =
            std::max({worst_patch, std::abs(in0 - m0dot) / m0dot, std::abs(in1 - m1dot) / m1dot});
        // the rest of the two walls stays closed exactly
        CHECK(inflow(s, L, 0, -1) == in0);
        CHECK(inflow(s, L, 1, +1) == in1);
    };
    check_patches(2e-6, 1e-6);
    for (int n = 1; n <= 10; ++n) {
        if (n == 6) { // a ramp step: the next step uses the new flow
            solver.set_mass_inlet_flow(0, 1e-6);
            solver.set_mass_inlet_flow(1, 3e-6);
        }
        const double m0dot = n < 6 ? 2e-6 : 1e-6, m1dot = n < 6 ? 1e-6 : 3e-6;
        const double before = solver.gas_mass(s);
        set_eps(s.eps_f, n * prm.dt);
        const GasStepReport r = solver.step(s);
        worst_res = std::max(worst_res, r.pressure.relative_residual);
        iterations = std::max(iterations, r.pressure.iterations);
        check_patches(m0dot, m1dot);
        const double out = -inflow(s, L, 2, +1), in = m0dot + m1dot;
        const double dm = solver.gas_mass(s) - before;
        worst_out = std::max(worst_out, std::abs(out - in) / in);
        worst_net = std::max(worst_net, std::abs(r.net_outflow) / in);
        worst_dm = std::max(worst_dm, std::abs(dm) / m0);
    }
    // Tangential velocity on the free-slip patch: the ghost beyond y-hi is the odd mirror
    // (zero on the wall), elsewhere on that wall the even mirror.
    if (L.at_wall(1, +1)) {
        const grid::Field& ux = s.u[0];
        grid::CellBox b = L.owned_faces(0);
        b.lo[1] = geom.n[1] - 1;
        b.hi[1] = geom.n[1];
        grid::Field::for_each(b, [&](int i, int j, int k) {
            const double inside = ux(i, j, k), ghost = ux(i, j + 1, k);
            const bool on = i >= pf1.first[0] && i <= pf1.last[0];
            worst_tangential = std::max(worst_tangential, std::abs(on ? ghost + inside : 0.0));
            if (!on) CHECK(ghost == inside);
        });
    }
    worst_tangential = test::max_all(worst_tangential, MPI_COMM_WORLD);
    double max_u = 0.0;
    grid::Field::for_each(s.u[0].owned(), [&](int i, int j, int k) {
        max_u = std::max(max_u, std::abs(s.u[0](i, j, k)));
    });
    max_u = test::max_all(max_u, MPI_COMM_WORLD);
    if (grid::test::world_rank() == 0)
        std::printf("mass inlets at %d ranks: patch flow error %.2e, outlet vs patches %.2e, "
                    "net outflow %.2e, max |ΔM|/M per step %.2e, tangential on the free-slip patch "
                    "%.1e, max "
                    "|u_x| %.3f m/s; PCG residual %.1e, iterations %d\n",
                    grid::test::world_size(), worst_patch, worst_out, worst_net, worst_dm,
                    worst_tangential, max_u, worst_res, iterations);
    CHECK(max_u > 0.2); // the x-lo jet: G = ṁ/A = 0.33 kg/m²/s, u = G/(ρ ε) ≈ 0.5 m/s
    CHECK(worst_patch < 1e-14); // Σ of identical fluxes over 6 or 45 faces
    CHECK(worst_out < 1e-12);   // the outlet carries the patches' gas
    CHECK(worst_dm < 1e-13);    // Σ ε_f ρ_f V fixed
    CHECK(worst_tangential == 0.0);
}
