// The coupling of one fluid step on 1-4 ranks (coupling/particle_gas.hpp): deposits conserve the
// solid volume, gas fields interpolate exactly where they should, and the momentum the gas
// receives equals minus the drag on the particles to round-off.
#include "coupling/deposition.hpp"
#include "coupling/particle_gas.hpp"
#include "grid/halo.hpp"
#include "grid/layout.hpp"

#include <catch2/catch.hpp>
#include <mpi.h>

#include <algorithm>
#include <cmath>

using namespace pyrobed;

namespace {

double sum_all(double v) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    return v;
}

/// Deterministic pseudo-random number in [0, 1) from (id, k) (splitmix64).
double u01(std::uint64_t id, std::uint64_t k) {
    std::uint64_t z = id * 0x9E3779B97F4A7C15ull + k * 0xBF58476D1CE4E5B9ull + 1;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

} // namespace

TEST_CASE("particle-gas coupling conserves volume and momentum on any rank count", "[mpi]") {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    // 10 x 4 x 12 cells of 1 mm, periodic in x, walls elsewhere; 0.5 mm particles
    grid::GridGeometry g{{0, 0, 0}, {0.010, 0.004, 0.012}, {10, 4, 12}};
    const std::array<bool, 3> periodic{true, false, false};
    auto dec = grid::make_decomposition(g, periodic, 0.0006, MPI_COMM_WORLD);
    const int N = 3000;
    std::vector<Vec3> xs(N);
    for (int i = 0; i < N; ++i)
        xs[static_cast<std::size_t>(i)] = {
            g.lo.x + (g.hi.x - g.lo.x) * u01(static_cast<std::uint64_t>(i), 0),
            g.lo.y + 0.00025 + (g.hi.y - g.lo.y - 0.0005) * u01(static_cast<std::uint64_t>(i), 1),
            g.lo.z + 0.00025 + 0.006 * u01(static_cast<std::uint64_t>(i), 2)}; // lower half
    if (size > 1) dec.set_cuts(dec.plan(dec.histogram(xs, xs.size(), false), {0, 0, 0}));
    const grid::Layout layout(g, dec, 2);

    particles::ParticleStore p;
    const auto fields = coupling::ParticleFields::declare(p);
    const double r = 0.00025, rho_p = 2649, vol = coupling::sphere_volume(r);
    for (int i = 0; i < N; ++i) {
        const Vec3 x = xs[static_cast<std::size_t>(i)];
        if (dec.owner(x) != dec.rank()) continue;
        const Vec3 v{0.1 * u01(static_cast<std::uint64_t>(i), 3) - 0.05, 0,
                     0.2 * u01(static_cast<std::uint64_t>(i), 4) - 0.1};
        p.add(static_cast<std::uint64_t>(i + 1), 0, r, rho_p * vol, x, v);
    }
    coupling::ParticleGasCoupling cpl(layout, coupling::drag_law_from_name("gidaspow"), 3, 3.58e-5,
                                      fields);
    const auto pf = fields.view(p);
    cpl.map(p);

    // 1. ε_s: Σ over owned cells of ε_s V_cell = Σ particle volumes (round-off: 1e-14)
    grid::Field eps_s(layout, grid::Stagger::cell);
    cpl.deposit_solid_fraction(p, eps_s);
    double solid = 0;
    grid::Field::for_each(layout.owned_cells(),
                          [&](int i, int j, int k) { solid += eps_s(i, j, k); });
    solid = sum_all(solid * g.cell_volume());
    CHECK(std::abs(solid - N * vol) <= 1e-14 * N * vol);

    // 2. frozen gas: uniform velocity, p linear in z (ghosts filled from the formula)
    grid::Field eps_f(layout, grid::Stagger::cell), rho_f(layout, grid::Stagger::cell, 0.44165),
        pres(layout, grid::Stagger::cell);
    for (std::size_t q = 0; q < eps_f.size(); ++q) eps_f.data()[q] = 1.0 - eps_s.data()[q];
    const double dpdz = -2.0e4; // Pa/m
    grid::Field::for_each(pres.allocated(), [&](int i, int j, int k) {
        pres(i, j, k) = 1000 + dpdz * g.centre(2, k);
    });
    const Vec3 uf{0.1, 0.0, 0.3};
    std::array<grid::Field, 3> u{grid::Field(layout, grid::Stagger::face_x, uf.x),
                                 grid::Field(layout, grid::Stagger::face_y, uf.y),
                                 grid::Field(layout, grid::Stagger::face_z, uf.z)};
    grid::Field::for_each(eps_f.allocated(), [&](int i, int j, int k) {
        if (eps_f(i, j, k) <= 0) eps_f(i, j, k) = 1; // wall ghosts (never read by valid stencils)
    });
    cpl.sample_gas(p, eps_f, rho_f, pres, u);
    // weights sum to 1: a uniform velocity and a linear pressure come back exactly (round-off)
    double du = 0, dg = 0;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        du = std::max(du, norm(pf.gas_velocity[i] - uf));
        dg = std::max(dg, norm(pf.gas_pressure_gradient[i] - Vec3{0, 0, dpdz}));
    }
    CHECK(du <= 1e-15);
    CHECK(dg <= 1e-9 * std::abs(dpdz)); // differences of 1e3 Pa over 1 mm: 1e-13 relative each

    // 2b. the wall ghosts as the gas solver fills them (p mirrored: zero normal gradient at the
    // z walls). Particles in the bottom cells still see the bed's gradient, not half of it
    // (regression: the bottom layer of a bed at a velocity inlet stayed on the distributor)
    const int nz = g.n[2];
    grid::Field::for_each(pres.allocated(), [&](int i, int j, int k) {
        const int m = k < 0 ? -1 - k : (k >= nz ? 2 * nz - 1 - k : k);
        pres(i, j, k) = 1000 + dpdz * g.centre(2, m);
    });
    cpl.sample_gas(p, eps_f, rho_f, pres, u);
    dg = 0;
    int bottom = 0;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        dg = std::max(dg, norm(pf.gas_pressure_gradient[i] - Vec3{0, 0, dpdz}));
        bottom += p.x[i].z < g.spacing(2) ? 1 : 0;
    }
    CHECK(sum_all(bottom) > 100);
    CHECK(dg <= 1e-9 * std::abs(dpdz));

    // 3. three sub-steps with changing particle velocities, then the gas's share
    for (int sub = 0; sub < 3; ++sub) {
        for (auto& f : p.force) f = Vec3{};
        cpl.add_forces(p);
        // pressure-gradient force is -V ∇p = (0, 0, -V dpdz) for every particle (linear p)
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            p.v[i] += 1e-3 * Vec3{0.0, 0.0, 1.0 * (sub + 1)};
        }
    }
    std::array<grid::Field, 3> kf{grid::Field(layout, grid::Stagger::face_x),
                                  grid::Field(layout, grid::Stagger::face_y),
                                  grid::Field(layout, grid::Stagger::face_z)},
        sf{grid::Field(layout, grid::Stagger::face_x), grid::Field(layout, grid::Stagger::face_y),
           grid::Field(layout, grid::Stagger::face_z)};
    const auto k_sums = pf.drag_coefficient_sum;
    const auto kv_sums = pf.drag_momentum_sum;
    cpl.deposit_exchange(p, kf, sf);
    const Vec3 drag = cpl.mean_drag();
    CHECK(pf.drag_coefficient_sum[0] == 0.0); // the sums restart

    // 3b. the same deposit with ε_s in the same pass: every field bit for bit the same as the
    // separate deposits (the same products and sums in the same order)
    pf.drag_coefficient_sum = k_sums;
    pf.drag_momentum_sum = kv_sums;
    std::array<grid::Field, 3> kf2{grid::Field(layout, grid::Stagger::face_x),
                                   grid::Field(layout, grid::Stagger::face_y),
                                   grid::Field(layout, grid::Stagger::face_z)},
        sf2{grid::Field(layout, grid::Stagger::face_x), grid::Field(layout, grid::Stagger::face_y),
            grid::Field(layout, grid::Stagger::face_z)};
    grid::Field eps_s2(layout, grid::Stagger::cell, 7.0); // overwritten
    cpl.deposit_exchange(p, kf2, sf2, &eps_s2);
    const auto same = [](const grid::Field& a, const grid::Field& b) {
        return std::equal(a.data(), a.data() + a.size(), b.data());
    };
    CHECK(same(eps_s, eps_s2));
    for (std::size_t d = 0; d < 3; ++d) CHECK((same(kf[d], kf2[d]) && same(sf[d], sf2[d])));
    const Vec3 drag2 = cpl.mean_drag();
    CHECK((drag2.x == drag.x && drag2.y == drag.y && drag2.z == drag.z));
    for (int d = 0; d < 3; ++d) {
        double gas = 0;
        const auto ud = static_cast<std::size_t>(d);
        grid::Field::for_each(kf[ud].owned(), [&](int i, int j, int k) {
            gas += kf[ud](i, j, k) * uf[d] - sf[ud](i, j, k);
        });
        gas = sum_all(gas * g.cell_volume());
        const double part = sum_all(drag[d]);
        INFO("axis " << d << ": drag on particles " << part << " N, gas receives " << -gas);
        // K u - S summed over faces = Σ_i avg(K_i (u - v_i)) exactly in exact arithmetic; the
        // sums run in another order: round-off, 1e-12 of the largest term
        double scale = 0;
        grid::Field::for_each(kf[ud].owned(),
                              [&](int i, int j, int k) { scale += std::abs(kf[ud](i, j, k)); });
        scale = sum_all(scale * g.cell_volume()) * 0.4;
        CHECK(std::abs(gas - part) <= 1e-12 * scale);
    }
    CHECK(std::abs(drag.z) > 0);
}

TEST_CASE("drag_force: the drag add_forces applies to one particle in a uniform gas, without "
          "the pressure-gradient force",
          "[mpi]") {
    // a periodic box of 12 x 6 x 6 cells of 2 mm; one 0.5 mm sand grain in the middle, owned by
    // one rank; the gas uniform (ε_f, ρ_f, u_f set in every cell and ghost), p linear in z
    grid::GridGeometry g{{0, 0, 0}, {0.024, 0.012, 0.012}, {12, 6, 6}};
    const std::array<bool, 3> periodic{true, true, true};
    auto dec = grid::make_decomposition(g, periodic, 0.0006, MPI_COMM_WORLD);
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1) { // even cuts: the same cost in every cell
        std::vector<Vec3> centres;
        for (int k = 0; k < 6; ++k)
            for (int j = 0; j < 6; ++j)
                for (int i = 0; i < 12; ++i)
                    centres.push_back({g.centre(0, i), g.centre(1, j), g.centre(2, k)});
        dec.set_cuts(dec.plan(dec.histogram(centres, centres.size(), false), {0, 0, 0}));
    }
    const grid::Layout layout(g, dec, 2);
    const double r = 0.00025, rho_p = 2649, mu = 3.58e-5, rho_f = 0.44165, dpdz = -2.0e4;
    const double vol = 4.0 / 3.0 * M_PI * r * r * r, d = 2 * r;
    const Vec3 x{0.0121, 0.0059, 0.0063}, v{0.02, -0.01, 0.05}, uf{0.1, 0.0, 0.6};
    int checked = 0;
    // ε_f = 0.6: Gidaspow takes Ergun (ε_f <= 0.8); ε_f = 0.95: Wen-Yu; and the Ergun law alone
    for (const auto& [law, eps_f] :
         {std::pair{"gidaspow", 0.6}, std::pair{"gidaspow", 0.95}, std::pair{"ergun", 0.95}}) {
        INFO(law << " at eps_f = " << eps_f);
        particles::ParticleStore p;
        const auto fields = coupling::ParticleFields::declare(p);
        if (dec.owner(x) == dec.rank()) p.add(1, 0, r, rho_p * vol, x, v);
        coupling::ParticleGasCoupling cpl(layout, coupling::drag_law_from_name(law), 1, mu, fields);
        cpl.map(p);
        grid::Field eps(layout, grid::Stagger::cell, eps_f),
            rho(layout, grid::Stagger::cell, rho_f), pres(layout, grid::Stagger::cell);
        grid::Field::for_each(pres.allocated(), [&](int i, int j, int k) {
            pres(i, j, k) = 1000 + dpdz * g.centre(2, k);
        });
        std::array<grid::Field, 3> u{grid::Field(layout, grid::Stagger::face_x, uf.x),
                                     grid::Field(layout, grid::Stagger::face_y, uf.y),
                                     grid::Field(layout, grid::Stagger::face_z, uf.z)};
        cpl.sample_gas(p, eps, rho, pres, u);
        for (auto& f : p.force) f = Vec3{};
        cpl.add_forces(p);
        const auto& recorded = p[fields.drag];
        REQUIRE(recorded.size() == p.n_owned());
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            // PHYSICS.md §3.2: f_d = V β/ε_s (u_f − v), Re = ε_f ρ_f d |u_f − v| / μ_f;
            // Ergun β = 150 ε_s² μ/(ε_f d²) + 1.75 ε_s ρ_f |u_f − v|/d; Wen-Yu
            // β = ¾ C_D ε_s ε_f ρ_f |u_f − v| ε_f^−2.65 / d, C_D = 24/Re (1 + 0.15 Re^0.687)
            const Vec3 slip = uf - v;
            const double s = norm(slip), es = 1.0 - eps_f;
            const double re = eps_f * rho_f * d * s / mu;
            const bool ergun = std::string(law) == "ergun" || eps_f <= 0.8;
            const double beta =
                ergun ? 150 * es * es * mu / (eps_f * d * d) + 1.75 * es * rho_f * s / d
                      : 0.75 * (24 / re * (1 + 0.15 * std::pow(re, 0.687))) * es * eps_f * rho_f *
                            s * std::pow(eps_f, -2.65) / d;
            const Vec3 want = (vol * beta / es) * slip;
            // the frozen form K(s) = a + b s or a (1 + 0.15 (c s)^0.687) against the formula
            // multiplied out in another order: a few roundings, 1e-14 of |f_d| (drag_models:
            // tested to 1e-14); the sum drag − V ∇p: one more rounding of the larger term
            CHECK(norm(recorded[i] - want) <= 1e-14 * norm(want));
            // the force is the drag plus −V ∇p (∇p as sampled: differences of 1e3 Pa over 2 mm,
            // 1e-9 of V |dp/dz| against the formula); the recorded field has no pressure part
            const Vec3 fp = -coupling::sphere_volume(r) * p[fields.gas_pressure_gradient][i];
            CHECK(norm(fp - (-vol * Vec3{0, 0, dpdz})) <= 1e-9 * vol * std::abs(dpdz));
            CHECK(norm(p.force[i] - (recorded[i] + fp)) <= 1e-15 * (norm(want) + norm(fp)));
            CHECK(norm(want) > 1e-8); // a real force: 7e-8 .. 6e-7 N here
            ++checked;
        }
    }
    CHECK(sum_all(checked) == 3); // the one particle, three times, on whichever rank owns it
}
