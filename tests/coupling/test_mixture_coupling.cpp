// The gas mixture's μ, k, c_p in the particle-gas coupling (coupling::MixtureProperties,
// docs/coupling.md): with per-cell mixture fields the drag coefficient K and the convective
// conductance h A of every particle are the closed forms (Gidaspow: Ergun / Wen-Yu with
// Schiller-Naumann; Gunn's Nusselt number) written out here with the mixture's values; without
// them the coupling keeps the gas's constants.
#include "coupling/particle_gas.hpp"
#include "grid/layout.hpp"
#include "thermal/particle_fields.hpp"

#include <catch2/catch.hpp>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace pyrobed;

namespace {

/// Deterministic pseudo-random number in [0, 1) from (id, k) (splitmix64).
double rnd(std::uint64_t id, std::uint64_t k) {
    std::uint64_t z = id * 0x9E3779B97F4A7C15ull + k * 0xBF58476D1CE4E5B9ull + 1;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// Gidaspow's K = V β/ε_s (kg/s), written out: Ergun for ε_f <= 0.8,
///   β/ε_s = 150 ε_s μ / (ε_f d²) + 1.75 ρ s / d,
/// Wen-Yu above, β/ε_s = ¾ C_D ε_f ρ s ε_f^-2.65 / d, C_D = 24/Re (1 + 0.15 Re^0.687),
/// Re = ε_f ρ d s / μ (< 1000 here).
double gidaspow_k(double eps, double rho, double mu, double d, double s) {
    const double vol = std::numbers::pi / 6 * d * d * d;
    if (eps <= 0.8) return vol * (150 * (1 - eps) * mu / (eps * d * d) + 1.75 * rho * s / d);
    const double re = eps * rho * d * s / mu;
    const double cd = 24 / re * (1 + 0.15 * std::pow(re, 0.687));
    return vol * 0.75 * cd * eps * rho * s * std::pow(eps, -2.65) / d;
}

/// h A = π Nu k d, Nu = (7 − 10 ε + 5 ε²)(1 + 0.7 Re^0.2 Pr^⅓) + (1.33 − 2.4 ε + 1.2 ε²) Re^0.7
/// Pr^⅓ (Gunn 1978), Re = ε ρ d s / μ, with Pr^⅓ given.
double gunn_conductance_pr3(double eps, double rho, double mu, double k, double pr3, double d,
                            double s) {
    const double re = eps * rho * d * s / mu;
    const double nu = (7 - 10 * eps + 5 * eps * eps) * (1 + 0.7 * std::pow(re, 0.2) * pr3) +
                      (1.33 - 2.4 * eps + 1.2 * eps * eps) * std::pow(re, 0.7) * pr3;
    return std::numbers::pi * nu * k * d;
}
/// The same with Pr = c_p μ / k.
double gunn_conductance(double eps, double rho, double mu, double k, double cp, double d,
                        double s) {
    return gunn_conductance_pr3(eps, rho, mu, k, std::cbrt(cp * mu / k), d, s);
}

double max_all(double v) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return v;
}
long sum_all(long v) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    return v;
}

} // namespace

TEST_CASE("drag and convection use the mixture's viscosity, conductivity and heat capacity",
          "[mpi]") {
    // 12 x 4 x 12 cells of 1 mm, walls; 0.3 mm particles at random places and velocities; ε_f
    // and ρ_f random per cell (both Gidaspow branches), u_f uniform. The constants of the
    // coupling are N2's (μ 3.58e-5 Pa s, c_p 1121 J/kg/K, k 0.0565 W/m/K); the mixture differs
    // (a tar-rich gas). Tolerance 1e-13 relative: the engine's K (frozen coefficients, one
    // square root) and h A (Re^0.7 as Re^0.2 Re^0.5) differ from the closed forms here by a few
    // roundings of pow and cbrt (~1e-15); using N2's μ instead of the mixture's changes K by
    // ~1e-1 and h A by ~1e-2.
    const grid::GridGeometry g{{0, 0, 0}, {0.012, 0.004, 0.012}, {12, 4, 12}};
    const std::array<bool, 3> periodic{false, false, false};
    auto dec = grid::make_decomposition(g, periodic, 0.0004, MPI_COMM_WORLD);
    const double r = 1.5e-4, d = 2 * r;
    const int N = 400;
    std::vector<Vec3> xs(N);
    for (std::uint64_t i = 0; i < N; ++i)
        xs[i] = {r + (g.hi.x - 2 * r) * rnd(i, 0), r + (g.hi.y - 2 * r) * rnd(i, 1),
                 r + (g.hi.z - 2 * r) * rnd(i, 2)};
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1) dec.set_cuts(dec.plan(dec.histogram(xs, xs.size(), false), {0, 0, 0}));
    const grid::Layout layout(g, dec, 2);
    particles::ParticleStore p;
    const auto cf = coupling::ParticleFields::declare(p);
    const auto tf = thermal::ParticleFields::declare(p);
    for (std::uint64_t i = 0; i < N; ++i) {
        if (dec.owner(xs[i]) != dec.rank()) continue;
        p.add(i + 1, 0, r, 1e-8, xs[i], {0.2 * rnd(i, 3) - 0.1, 0.0, 0.4 * rnd(i, 4) - 0.2});
        p[tf.temperature].back() = 300.0;
    }
    const double mu_n2 = 3.58e-5, cp_n2 = 1121.0, k_n2 = 0.0565;
    coupling::ParticleGasCoupling cpl(layout, coupling::drag_law_from_name("gidaspow"), 1, mu_n2,
                                      cf);
    cpl.map(p);
    grid::Field eps_f(layout, grid::Stagger::cell), rho_f(layout, grid::Stagger::cell),
        pres(layout, grid::Stagger::cell, 0.0);
    std::array<grid::Field, 3> u{grid::Field(layout, grid::Stagger::face_x, 0.3),
                                 grid::Field(layout, grid::Stagger::face_y, 0.0),
                                 grid::Field(layout, grid::Stagger::face_z, 0.8)};
    const auto cell_id = [&](int i, int j, int k) {
        return static_cast<std::uint64_t>(((k + 4) * 32 + (j + 4)) * 32 + (i + 4));
    };
    grid::Field::for_each(eps_f.allocated(), [&](int i, int j, int k) {
        eps_f(i, j, k) = 0.5 + 0.5 * rnd(cell_id(i, j, k), 10);
        rho_f(i, j, k) = 0.4 + 0.1 * rnd(cell_id(i, j, k), 11);
    });
    grid::Field mu(layout, grid::Stagger::cell), kf(layout, grid::Stagger::cell),
        cp(layout, grid::Stagger::cell), pr3(layout, grid::Stagger::cell);
    const coupling::MixtureProperties mix{&mu, &kf, &cp, &pr3};
    // Pr^⅓ per cell, as GasPhase::update_mixture_properties() computes it from μ, k, c_p
    const auto fill_pr3 = [&] {
        grid::Field::for_each(pr3.allocated(), [&](int i, int j, int k) {
            pr3(i, j, k) = std::cbrt(cp(i, j, k) * mu(i, j, k) / kf(i, j, k));
        });
    };
    const coupling::GasHeatProperties n2{mu_n2, cp_n2, k_n2};
    const auto pf = cf.view(p);

    // K from one sub-step of add_forces (the drag sums start at 0), h A from a bath at 773 K
    const auto drag_and_conductance = [&](const coupling::MixtureProperties* m) {
        fill_pr3();
        cpl.sample_gas(p, eps_f, rho_f, pres, u, m);
        for (auto& f : p.force) f = Vec3{};
        for (auto& s : pf.drag_coefficient_sum) s = 0.0;
        cpl.add_forces(p);
        std::vector<double> cond(p.n_owned(), 0.0);
        cpl.exchange_heat(p, tf, n2, nullptr, 773.0, nullptr, cond, nullptr, m);
        return cond;
    };

    SECTION("a uniform mixture: the closed forms with its μ, k, c_p") {
        const double mu_m = 3.1e-5, k_m = 0.031, cp_m = 2100.0;
        mu.fill(mu_m);
        kf.fill(k_m);
        cp.fill(cp_m);
        const auto cond = drag_and_conductance(&mix);
        double worst_k = 0, worst_h = 0, n2_k = 1, n2_h = 1;
        long ergun = 0, wen_yu = 0;
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            const double eps = pf.gas_volume_fraction[i], rho = pf.gas_density[i];
            const double s = norm(pf.gas_velocity[i] - p.v[i]);
            const double k_want = gidaspow_k(eps, rho, mu_m, d, s);
            const double h_want = gunn_conductance(eps, rho, mu_m, k_m, cp_m, d, s);
            worst_k = std::max(worst_k, std::abs(pf.drag_coefficient_sum[i] - k_want) / k_want);
            worst_h = std::max(worst_h, std::abs(cond[i] - h_want) / h_want);
            CHECK(p[tf.heat_convection][i] == cond[i] * (773.0 - 300.0));
            // the same particle with N2's constants: far from the mixture's
            n2_k = std::min(n2_k, std::abs(gidaspow_k(eps, rho, mu_n2, d, s) - k_want) / k_want);
            n2_h = std::min(
                n2_h,
                std::abs(gunn_conductance(eps, rho, mu_n2, k_n2, cp_n2, d, s) - h_want) / h_want);
            (eps <= 0.8 ? ergun : wen_yu) += 1;
        }
        CHECK(sum_all(static_cast<long>(p.n_owned())) == N);
        CHECK(sum_all(ergun) > 50);
        CHECK(sum_all(wen_yu) > 50);
        CHECK(max_all(worst_k) <= 1e-13);
        CHECK(max_all(worst_h) <= 1e-13);
        CHECK(-max_all(-n2_k) > 1e-3); // the test would see N2's μ
        CHECK(-max_all(-n2_h) > 1e-3);
        WARN("uniform mixture: max rel. error K " << max_all(worst_k) << ", h A "
                                                  << max_all(worst_h));
    }

    SECTION("a mixture varying by cell: each particle sees its stencil's values") {
        // mass-fraction weighted μ, k, c_p of random Y_tar, Y_gas per cell (the gas solver's
        // rule); the mixture at a particle is the DPVM interpolation of the cells (mixture_at,
        // written out here from the weights of the stencil as sample_gas() sums them)
        grid::Field::for_each(mu.allocated(), [&](int i, int j, int k) {
            const double a = 0.6 * rnd(cell_id(i, j, k), 12), b = 0.3 * rnd(cell_id(i, j, k), 13);
            mu(i, j, k) = (1 - a - b) * 3.58e-5 + a * 3.0e-5 + b * 3.0e-5;
            kf(i, j, k) = (1 - a - b) * 0.0565 + a * 0.0258 + b * 0.0258;
            cp(i, j, k) = (1 - a - b) * 1121.0 + a * 2500.0 + b * 1100.0;
        });
        const auto cond = drag_and_conductance(&mix);
        double worst_k = 0, worst_h = 0, spread = 0, pr3_gap = 0;
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            const coupling::GasHeatProperties at = cpl.mixture_at(i, mix);
            // the cells' Pr^⅓ interpolated the same way (the field in the first slot)
            const double pr3_at = cpl.mixture_at(i, {&pr3, &pr3, &pr3, &pr3}).viscosity;
            const double eps = pf.gas_volume_fraction[i], rho = pf.gas_density[i];
            const double s = norm(pf.gas_velocity[i] - p.v[i]);
            const double k_want = gidaspow_k(eps, rho, at.viscosity, d, s);
            const double h_want =
                gunn_conductance_pr3(eps, rho, at.viscosity, at.conductivity, pr3_at, d, s);
            // the interpolated Pr^⅓ against the cube root of the interpolated Pr: the same to
            // second order in the variation over the stencil (here up to ~30 % between cells)
            pr3_gap = std::max(pr3_gap, std::abs(pr3_at / at.prandtl_cbrt() - 1.0));
            worst_k = std::max(worst_k, std::abs(pf.drag_coefficient_sum[i] - k_want) / k_want);
            worst_h = std::max(worst_h, std::abs(cond[i] - h_want) / h_want);
            spread = std::max(spread, std::abs(at.viscosity - 3.58e-5) / 3.58e-5);
            // within the range of the cells' values (weights >= 0 summing to 1)
            CHECK(at.viscosity >= 3.0e-5 * (1 - 1e-15));
            CHECK(at.viscosity <= 3.58e-5 * (1 + 1e-15));
        }
        CHECK(max_all(worst_k) <= 1e-13);
        CHECK(max_all(worst_h) <= 1e-13);
        CHECK(max_all(spread) > 0.05);
        CHECK(max_all(pr3_gap) > 1e-8); // far above 1e-13: the test sees which Pr^⅓ is used
        CHECK(max_all(pr3_gap) < 0.02); // and the two agree closely
        WARN("Pr^1/3 interpolated vs cube root of the interpolated Pr: max rel. difference "
             << max_all(pr3_gap));
    }

    SECTION("a particle inside one cell sees that cell's mixture") {
        // a particle whose DPVM cube (side d = 0.3 mm) lies inside one 1 mm cell has all its
        // weight there: the cell's μ, k, c_p to a rounding
        grid::Field::for_each(mu.allocated(), [&](int i, int j, int k) {
            const double a = rnd(cell_id(i, j, k), 14);
            mu(i, j, k) = 3.0e-5 + 0.58e-5 * a;
            kf(i, j, k) = 0.0258 + 0.03 * a;
            cp(i, j, k) = 1100.0 + 1400.0 * a;
        });
        cpl.sample_gas(p, eps_f, rho_f, pres, u, &mix);
        long inside = 0;
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            const Vec3 x = p.x[i];
            const int ci = static_cast<int>(x.x / 0.001), cj = static_cast<int>(x.y / 0.001),
                      ck = static_cast<int>(x.z / 0.001);
            const auto in = [&](double c, int n) {
                return c - r > n * 0.001 && c + r < (n + 1) * 0.001;
            };
            if (!(in(x.x, ci) && in(x.y, cj) && in(x.z, ck))) continue;
            ++inside;
            const auto at = cpl.mixture_at(i, mix);
            CHECK(at.viscosity == Approx(mu(ci, cj, ck)).epsilon(1e-15));
            CHECK(at.conductivity == Approx(kf(ci, cj, ck)).epsilon(1e-15));
            CHECK(at.heat_capacity == Approx(cp(ci, cj, ck)).epsilon(1e-15));
            CHECK(pf.gas_volume_fraction[i] == Approx(eps_f(ci, cj, ck)).epsilon(1e-15));
        }
        CHECK(sum_all(inside) > 20);
    }

    SECTION("without a mixture: the gas's constants") {
        mu.fill(3.1e-5);
        const auto cond = drag_and_conductance(nullptr);
        double worst_k = 0, worst_h = 0;
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            const double eps = pf.gas_volume_fraction[i], rho = pf.gas_density[i];
            const double s = norm(pf.gas_velocity[i] - p.v[i]);
            const double k_want = gidaspow_k(eps, rho, mu_n2, d, s);
            const double h_want = gunn_conductance(eps, rho, mu_n2, k_n2, cp_n2, d, s);
            worst_k = std::max(worst_k, std::abs(pf.drag_coefficient_sum[i] - k_want) / k_want);
            worst_h = std::max(worst_h, std::abs(cond[i] - h_want) / h_want);
        }
        CHECK(max_all(worst_k) <= 1e-13);
        CHECK(max_all(worst_h) <= 1e-13);
    }
}
