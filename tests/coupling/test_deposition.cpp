// Deposition and interpolation with DPVM weights: conservation for 10,000 random particles,
// windows with ghost layers and periodic images, exactness of constant fields, the first-order
// bound for linear fields, face-staggered velocities.
#include "base/error.hpp"
#include "coupling/cell_window.hpp"
#include "coupling/deposition.hpp"
#include "coupling/interpolation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

using namespace pyrobed;
using namespace pyrobed::coupling;

namespace {

// Neumaier-compensated sum, so the test measures the mapping, not its own summation error
struct Sum {
    double s = 0.0, c = 0.0;
    void add(double v) {
        const double t = s + v;
        c += std::abs(s) >= std::abs(v) ? (s - t) + v : (v - t) + s;
        s = t;
    }
    double value() const { return s + c; }
};

// the paper's cells (1.905 x 1.25 x 1.948 mm) on a smaller box: 10 x 4 x 20 cells
grid::GridGeometry paper_like_grid() {
    grid::GridGeometry g;
    g.lo = {0.0, 0.0, 0.0};
    g.hi = {10 * 1.905e-3, 4 * 1.25e-3, 20 * 1.948e-3};
    g.n = {10, 4, 20};
    return g;
}

struct RandomParticles {
    std::vector<Vec3> x, f;
    std::vector<double> r;
};

// 10,000 particles, d in [0.2, 1.2] mm, centres over the box and up to half a radius beyond
// the walls (pressing into them) and beyond the periodic y faces (drifted before a rebuild)
RandomParticles random_particles(const grid::GridGeometry& g, std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0), ur(0.1e-3, 0.6e-3), uf(-1.0, 1.0);
    RandomParticles p;
    for (std::size_t i = 0; i < n; ++i) {
        const double r = ur(rng);
        Vec3 x;
        for (int d = 0; d < 3; ++d) x[d] = g.lo[d] - 0.5 * r + u01(rng) * (g.hi[d] - g.lo[d] + r);
        p.x.push_back(x);
        p.r.push_back(r);
        p.f.push_back({uf(rng), uf(rng), 1e-3 * uf(rng)});
    }
    return p;
}

} // namespace

TEST_CASE("deposition conserves solid volume and momentum for 10,000 particles",
          "[unit][deposition]") {
    const grid::GridGeometry g = paper_like_grid();
    const DpvmMapper m(g, {false, true, false});
    const RandomParticles p = random_particles(g, 10000, 7);
    std::vector<DpvmStencil> st(p.x.size());
    compute_stencils(m, p.x, p.r, st);

    const grid::CellBox all{{0, 0, 0}, g.n};
    const CellWindow w = CellWindow::contiguous(all, {0, g.n[1], 0});
    std::vector<double> eps_s(w.size(), 0.0), fx(w.size(), 0.0), fy(w.size(), 0.0),
        fz(w.size(), 0.0);
    deposit_solid_fraction(st, p.r, g.cell_volume(), ScalarSink{w, eps_s});
    deposit_vector(st, p.f, -1.0, VectorSink{w, fx, fy, fz});

    Sum particle_volume, grid_volume;
    for (double r : p.r) particle_volume.add(sphere_volume(r));
    for (double e : eps_s) grid_volume.add(e * g.cell_volume());
    const double rel =
        std::abs(grid_volume.value() - particle_volume.value()) / particle_volume.value();
    std::cout << "deposition: relative solid-volume error " << rel << "\n";
    CHECK(rel <= 1e-14);

    for (int d = 0; d < 3; ++d) {
        Sum on_particles, on_gas, scale;
        for (const Vec3& f : p.f) {
            on_particles.add(f[d]);
            scale.add(std::abs(f[d]));
        }
        const std::vector<double>& gas = d == 0 ? fx : (d == 1 ? fy : fz);
        for (double v : gas) on_gas.add(v);
        const double err = std::abs(on_gas.value() + on_particles.value()) / scale.value();
        std::cout << "deposition: axis " << d << " relative momentum imbalance " << err << "\n";
        CHECK(err <= 1e-14);
    }
    // ε_s is non-negative everywhere and the scalar kernel is the same mapping
    std::vector<double> vol(w.size(), 0.0);
    std::vector<double> pv;
    for (double r : p.r) pv.push_back(sphere_volume(r));
    deposit_scalar(st, pv, 1.0 / g.cell_volume(), ScalarSink{w, vol});
    for (std::size_t k = 0; k < vol.size(); ++k) {
        CHECK(eps_s[k] >= 0.0);
        CHECK(vol[k] == Approx(eps_s[k]).epsilon(1e-14).margin(1e-300));
    }
}

TEST_CASE("deposition through a window with ghost layers and periodic images",
          "[unit][deposition]") {
    // one rank owns x cells [0, 5) of 10, all of periodic y, all z; ghost layer of 1 cell
    const grid::GridGeometry g = paper_like_grid();
    const DpvmMapper m(g, {false, true, false});
    const grid::CellBox box{{-1, -1, -1}, {6, g.n[1] + 1, g.n[2] + 1}};
    const CellWindow w = CellWindow::contiguous(box, {0, g.n[1], 0});
    // the owned copy is preferred; periodic images reach the ghost layer
    CHECK(w.find({2, 3, 5}) == (2 + 1) + 7 * ((3 + 1) + 6 * (5 + 1))); // x fastest
    CHECK(w.find({2, -1, 5}) != w.find({2, 3, 5})); // the ghost image has its own slot
    CHECK(w.find({2, 6, 5}) == w.find({2, 2, 5}));  // beyond the box: the image inside
    CHECK(w.find({6, 0, 0}) == -1);
    CHECK_THROWS_AS(w.at({7, 0, 0}), InternalError);

    // a particle at the rank's upper x boundary deposits into ghost cell x = 5
    std::vector<double> eps(w.size(), 0.0);
    const std::vector<Vec3> x{{5 * 1.905e-3 - 0.1e-3, 0.6e-3, 10e-3}};
    const std::vector<double> r{0.25e-3};
    std::vector<DpvmStencil> st(1);
    compute_stencils(m, x, r, st);
    deposit_solid_fraction(st, r, g.cell_volume(), ScalarSink{w, eps});
    double owned = 0.0, ghost = 0.0;
    for (int k = box.lo[2]; k < box.hi[2]; ++k)
        for (int j = box.lo[1]; j < box.hi[1]; ++j)
            for (int i = box.lo[0]; i < box.hi[0]; ++i) {
                const double v = eps[static_cast<std::size_t>(w.find({i, j, k}))];
                (i < 5 ? owned : ghost) += v;
            }
    CHECK(ghost > 0.0);
    CHECK((owned + ghost) * g.cell_volume() == Approx(sphere_volume(0.25e-3)).epsilon(1e-14));

    // a particle outside the window (not owned here) is an internal error
    const std::vector<Vec3> far{{9.5 * 1.905e-3, 0.6e-3, 10e-3}};
    compute_stencils(m, far, r, st);
    CHECK_THROWS_AS(deposit_solid_fraction(st, r, g.cell_volume(), ScalarSink{w, eps}),
                    InternalError);
}

TEST_CASE("periodic images: a window reaching past the axis end wraps", "[unit][deposition]") {
    grid::CellBox box{{0, -1, 0}, {3, 5, 2}};
    const CellWindow w = CellWindow::contiguous(box, {0, 4, 0});
    CHECK(w.find({1, 3, 1}) >= 0);                 // the owned copy
    CHECK(w.find({1, -1, 1}) >= 0);                // the ghost image is stored too...
    CHECK(w.find({1, 4, 1}) >= 0);                 // ...and 4 is inside the box (4 < 5)
    CHECK(w.find({1, 5, 1}) == w.find({1, 1, 1})); // 5 outside: image 1
    CHECK(w.find({1, -2, 1}) == w.find({1, 2, 1}));
}

TEST_CASE("interpolation: constant fields exactly, linear fields within Δx/2",
          "[unit][interpolation]") {
    const grid::GridGeometry g = paper_like_grid();
    const DpvmMapper m(g, {false, true, false});
    const grid::CellBox all{{0, 0, 0}, g.n};
    const CellWindow w = CellWindow::contiguous(all, {0, g.n[1], 0});
    const Vec3 b{3.0, -2.0, 5.0};
    const double a = 1.75;
    std::vector<double> constant(w.size(), 0.3), linear(w.size());
    for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
            for (int i = 0; i < g.n[0]; ++i)
                linear[static_cast<std::size_t>(w.find({i, j, k}))] =
                    a + b.x * g.centre(0, i) + b.y * g.centre(1, j) + b.z * g.centre(2, k);
    const ScalarSource c{w, constant}, l{w, linear};

    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u01(0.0, 1.0), ur(0.1e-3, 0.6e-3);
    double worst = 0.0;
    for (int n = 0; n < 20000; ++n) {
        const double r = ur(rng);
        Vec3 x;
        for (int d = 0; d < 3; ++d) x[d] = g.lo[d] + r + u01(rng) * (g.hi[d] - g.lo[d] - 2 * r);
        const DpvmStencil s = m.stencil(x, r);
        REQUIRE(interpolate_scalar(s, c) == 0.3);
        const double exact = a + b.x * x.x + b.y * x.y + b.z * x.z;
        // the bound Σ_d |b_d| Δx_d / 2 (a volume average over cells, first order in Δx)
        // y is periodic but this field is not: skip stencils that wrap in y
        bool wraps = false;
        for (int k = 0; k < s.count; ++k)
            wraps |= std::abs(s.cell[static_cast<std::size_t>(k)][1] -
                              s.cell[static_cast<std::size_t>(s.count - 1)][1]) > 1;
        if (wraps) continue;
        const double bound = 0.5 * (std::abs(b.x) * g.spacing(0) + std::abs(b.y) * g.spacing(1) +
                                    std::abs(b.z) * g.spacing(2));
        const double err = std::abs(interpolate_scalar(s, l) - exact);
        worst = std::max(worst, err / bound);
    }
    std::cout << "interpolation: worst linear error / (sum |b_d| dx_d / 2) = " << worst << "\n";
    CHECK(worst <= 1.0);
    CHECK(worst > 0.1); // DPVM is not a point interpolation: the bound is approached

    // exact for a linear field at a cell centre (sphere inside the cell) and on a face
    const Vec3 centre{g.centre(0, 3), g.centre(1, 2), g.centre(2, 7)};
    const double r = 0.3e-3;
    auto lin = [&](const Vec3& x) { return a + b.x * x.x + b.y * x.y + b.z * x.z; };
    CHECK(interpolate_scalar(m.stencil(centre, r), l) == Approx(lin(centre)).epsilon(1e-14));
    const Vec3 on_face{g.face(0, 4), g.centre(1, 2), g.face(2, 8)};
    CHECK(interpolate_scalar(m.stencil(on_face, r), l) == Approx(lin(on_face)).epsilon(1e-14));
}

TEST_CASE("interpolation of face-staggered velocity: faces averaged to cell centres",
          "[unit][interpolation]") {
    const grid::GridGeometry g = paper_like_grid();
    const DpvmMapper m(g, {false, false, false});
    // component d has n_d + 1 faces along d
    std::array<CellWindow, 3> w;
    std::array<std::vector<double>, 3> u;
    const Vec3 slope{2.0, 0.0, -4.0};
    for (int d = 0; d < 3; ++d) {
        grid::Index3 hi = g.n;
        ++hi[static_cast<std::size_t>(d)];
        w[static_cast<std::size_t>(d)] = CellWindow::contiguous({{0, 0, 0}, hi});
        auto& v = u[static_cast<std::size_t>(d)];
        v.assign(w[static_cast<std::size_t>(d)].size(), 0.0);
        for (int k = 0; k < hi[2]; ++k)
            for (int j = 0; j < hi[1]; ++j)
                for (int i = 0; i < hi[0]; ++i) {
                    const Index3 f{i, j, k};
                    // u_d linear in its own coordinate, taken at the face position
                    const double xd = g.face(d, f[static_cast<std::size_t>(d)]);
                    v[static_cast<std::size_t>(w[static_cast<std::size_t>(d)].find(f))] =
                        (d == 2 ? 0.36 : 0.1) + slope[d] * xd;
                }
    }
    const ScalarSource sx{w[0], u[0]}, sy{w[1], u[1]}, sz{w[2], u[2]};
    // cell (3, 2, 7) fully containing a sphere: the average of its two faces, per component
    const Vec3 c{g.centre(0, 3), g.centre(1, 2), g.centre(2, 7)};
    const Vec3 uc = interpolate_face_velocity(m.stencil(c, 0.3e-3), sx, sy, sz);
    CHECK(uc.x == Approx(0.1 + slope.x * g.centre(0, 3)).epsilon(1e-14));
    CHECK(uc.y == Approx(0.1).epsilon(1e-14));
    CHECK(uc.z == Approx(0.36 + slope.z * g.centre(2, 7)).epsilon(1e-14));
    // the same as the scalar interpolation of the face averages, anywhere
    const Vec3 x{5.1e-3, 1.3e-3, 19.4e-3};
    const DpvmStencil s = m.stencil(x, 0.5e-3);
    REQUIRE(s.count > 1);
    double expect = 0.0;
    for (int k = 0; k < s.count; ++k) {
        const Index3 cell = s.cell[static_cast<std::size_t>(k)];
        Index3 up = cell;
        ++up[2];
        expect += s.weight[static_cast<std::size_t>(k)] * 0.5 * (sz(cell) + sz(up));
    }
    CHECK(interpolate_face_component(s, 2, sz) == Approx(expect).epsilon(1e-14));
    // a uniform inlet velocity is seen exactly
    std::vector<double> uniform(w[2].size(), 0.36);
    CHECK(interpolate_face_component(s, 2, ScalarSource{w[2], uniform}) == 0.36);
}
