// The distributed pressure solve (fluid::PressureSolver) against manufactured solutions with a
// variable coefficient: second-order convergence, rank-count independence, Dirichlet, Neumann,
// periodic and the singular all-Neumann problem.
#include "fluid/pressure_solver.hpp"
#include "grid_test_support.hpp"

#include "base/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

using namespace pyrobed;
using namespace pyrobed::grid;
using fluid::PressureBc;
using fluid::PressureBcs;
using fluid::PressureBcType;

namespace {

constexpr double pi = std::numbers::pi;
const Vec3 L{1.0, 0.8, 1.2}; // domain lengths (anisotropic cells)

// One factor of p: value, first and second derivative.
struct Mode {
    std::function<double(double)> f, df, d2f;
};
Mode cosine(double k, double phase = 0.0) {
    return {[=](double x) { return std::cos(k * x + phase); },
            [=](double x) { return -k * std::sin(k * x + phase); },
            [=](double x) { return -k * k * std::cos(k * x + phase); }};
}

// p = p0 + X(x) Y(y) Z(z); a = 1 + 0.5 sin(2πx/Lx) cos(πy/Ly) + 0.3 z/Lz (in [0.5, 1.8],
// periodic in x; or 0.3 sin(2πz/Lz) for periodic z); rhs = ∇a·∇p + a ∇²p.
struct Manufactured {
    Mode X, Y, Z;
    double p0 = 0.0;
    double p(const Vec3& r) const { return p0 + X.f(r.x) * Y.f(r.y) * Z.f(r.z); }
    bool periodic_a = false; // a periodic in y and z too: ky = 2π/Ly, 0.3 sin(2πz/Lz)
    double ky() const { return (periodic_a ? 2 : 1) * pi / L.y; }
    double a(const Vec3& r) const {
        return 1.0 + 0.5 * std::sin(2 * pi * r.x / L.x) * std::cos(ky() * r.y) +
               (periodic_a ? 0.3 * std::sin(2 * pi * r.z / L.z) : 0.3 * r.z / L.z);
    }
    double rhs(const Vec3& r) const {
        const double ax =
            0.5 * (2 * pi / L.x) * std::cos(2 * pi * r.x / L.x) * std::cos(ky() * r.y);
        const double ay = -0.5 * std::sin(2 * pi * r.x / L.x) * ky() * std::sin(ky() * r.y);
        const double az =
            periodic_a ? 0.3 * (2 * pi / L.z) * std::cos(2 * pi * r.z / L.z) : 0.3 / L.z;
        const double x = X.f(r.x), y = Y.f(r.y), z = Z.f(r.z);
        const double px = X.df(r.x) * y * z, py = x * Y.df(r.y) * z, pz = x * y * Z.df(r.z);
        const double lap = X.d2f(r.x) * y * z + x * Y.d2f(r.y) * z + x * y * Z.d2f(r.z);
        return ax * px + ay * py + az * pz + a(r) * lap;
    }
};

struct Outcome {
    double max_error = 0.0;
    fluid::PressureSolveResult result;
};

GridGeometry grid_of(int n) {
    GridGeometry g;
    g.lo = {0, 0, 0};
    g.hi = L;
    g.n = {n, n, n};
    return g;
}

/// Solve the manufactured problem on `comm` (uneven cuts) and compare with p at the centres
/// (singular problems: both with zero mean). p_out gets the owned solution if given.
Outcome run(const Manufactured& m, int n, const PressureBcs& bc, MPI_Comm comm, double tol,
            std::vector<double>* p_out = nullptr, std::array<int, 3> dims = {0, 0, 0}) {
    const GridGeometry geom = grid_of(n);
    std::array<bool, 3> periodic{};
    for (std::size_t d = 0; d < 3; ++d) periodic[d] = bc[d][0].type == PressureBcType::periodic;
    auto dec = test::uneven(geom, periodic, comm, dims);
    const Layout layout(geom, dec, 2);
    std::array<Field, 3> a{Field(layout, Stagger::face_x), Field(layout, Stagger::face_y),
                           Field(layout, Stagger::face_z)};
    for (int d = 0; d < 3; ++d) {
        Field& ad = a[static_cast<std::size_t>(d)];
        Field::for_each(ad.owned(), [&](int i, int j, int k) {
            Vec3 r{geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)};
            r[d] = geom.face(d, Index3{i, j, k}[static_cast<std::size_t>(d)]);
            ad(i, j, k) = m.a(r);
        });
    }
    Field rhs(layout, Stagger::cell), p(layout, Stagger::cell);
    Field::for_each(rhs.owned(), [&](int i, int j, int k) {
        rhs(i, j, k) = m.rhs({geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)});
    });
    fluid::PressureSolver solver(layout, bc, {tol, 500, 1});
    solver.set_coefficients(a);
    Outcome out;
    out.result = solver.solve(p, rhs);
    // exact values at the centres (zero mean when singular)
    double mean = 0.0;
    if (solver.singular()) {
        Field::for_each(p.owned(), [&](int i, int j, int k) {
            mean += m.p({geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)});
        });
        MPI_Allreduce(MPI_IN_PLACE, &mean, 1, MPI_DOUBLE, MPI_SUM, comm);
        mean /= static_cast<double>(n) * n * n;
    }
    Field::for_each(p.owned(), [&](int i, int j, int k) {
        const double e =
            p(i, j, k) - (m.p({geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)}) - mean);
        out.max_error = std::max(out.max_error, std::abs(e));
        if (p_out) p_out->push_back(p(i, j, k));
    });
    MPI_Allreduce(MPI_IN_PLACE, &out.max_error, 1, MPI_DOUBLE, MPI_MAX, comm);
    return out;
}

PressureBcs all(PressureBcType t) {
    PressureBcs bc;
    for (auto& axis : bc) axis = {PressureBc{t, 0.0}, PressureBc{t, 0.0}};
    return bc;
}

// p = 3 + cos(πx/Lx) cos(πy/Ly) cos(πz/(2Lz)): zero normal gradient on the x, y walls and at
// z = 0, p = 3 at the top.
Manufactured dirichlet_top() {
    return {cosine(pi / L.x), cosine(pi / L.y), cosine(pi / (2 * L.z)), 3.0};
}
PressureBcs dirichlet_top_bc() {
    PressureBcs bc = all(PressureBcType::neumann);
    bc[2][1] = {PressureBcType::dirichlet, 3.0};
    return bc;
}

void log_result(const std::string& what, int n, const Outcome& o) {
    if (test::world_rank() != 0) return;
    WARN(what << " n=" << n << " ranks=" << test::world_size() << ": " << o.result.iterations
              << " PCG+PFMG iterations, relative residual " << o.result.initial_relative_residual
              << " -> " << o.result.relative_residual << ", max error " << o.max_error);
}

} // namespace

TEST_CASE("pressure: second-order convergence, Dirichlet top + Neumann walls",
          "[mpi][pressure][verification]") {
    // the algebraic error (tolerance 1e-11) is far below the discretisation error (~1e-4 at 64)
    const auto m = dirichlet_top();
    std::vector<double> err;
    for (int n : {16, 32, 64}) {
        const Outcome o = run(m, n, dirichlet_top_bc(), MPI_COMM_WORLD, 1e-11);
        log_result("dirichlet-top", n, o);
        err.push_back(o.max_error);
    }
    const double order1 = std::log2(err[0] / err[1]), order2 = std::log2(err[1] / err[2]);
    if (test::world_rank() == 0)
        WARN("max-norm error " << err[0] << ", " << err[1] << ", " << err[2] << ": orders "
                               << order1 << ", " << order2);
    CHECK(order1 > 1.8);
    CHECK(order2 > 1.8);
}

TEST_CASE("pressure: periodic x, Neumann y, Dirichlet top, second order",
          "[mpi][pressure][verification]") {
    // p = 3 + cos(2πx/Lx + 0.7) cos(πy/Ly) cos(πz/(2Lz)); a is periodic in x too
    const Manufactured m{cosine(2 * pi / L.x, 0.7), cosine(pi / L.y), cosine(pi / (2 * L.z)), 3.0};
    PressureBcs bc = dirichlet_top_bc();
    bc[0] = {PressureBc{PressureBcType::periodic}, PressureBc{PressureBcType::periodic}};
    std::vector<double> err;
    for (int n : {16, 32}) {
        const Outcome o = run(m, n, bc, MPI_COMM_WORLD, 1e-11);
        log_result("periodic-x", n, o);
        err.push_back(o.max_error);
    }
    const double order = std::log2(err[0] / err[1]);
    if (test::world_rank() == 0) WARN("periodic-x orders " << order);
    CHECK(order > 1.8);
}

TEST_CASE("pressure: singular all-Neumann problem with compatible rhs",
          "[mpi][pressure][verification]") {
    // p = cos(πx/Lx) cos(πy/Ly) cos(πz/Lz): zero normal gradient on every wall; compared with
    // zero mean. The discrete rhs is compatible only up to O(h²): the removed mean is reported.
    const Manufactured m{cosine(pi / L.x), cosine(pi / L.y), cosine(pi / L.z), 0.0};
    std::vector<double> err;
    for (int n : {16, 32}) {
        const Outcome o = run(m, n, all(PressureBcType::neumann), MPI_COMM_WORLD, 1e-11);
        log_result("all-neumann", n, o);
        if (test::world_rank() == 0) WARN("removed rhs mean " << o.result.rhs_mean_removed);
        CHECK(std::abs(o.result.rhs_mean_removed) < 1e-2);
        err.push_back(o.max_error);
    }
    CHECK(std::log2(err[0] / err[1]) > 1.8);
}

TEST_CASE("pressure: fully periodic (singular) problem", "[mpi][pressure][verification]") {
    Manufactured m{cosine(2 * pi / L.x), cosine(2 * pi / L.y, 0.3), cosine(2 * pi / L.z, 1.1), 0.0};
    m.periodic_a = true;
    std::vector<double> err;
    for (int n : {16, 32}) {
        const Outcome o = run(m, n, all(PressureBcType::periodic), MPI_COMM_WORLD, 1e-11);
        log_result("periodic-xyz", n, o);
        err.push_back(o.max_error);
    }
    CHECK(std::log2(err[0] / err[1]) > 1.8);
}

TEST_CASE("pressure: same answer on 1 rank and on N ranks with uneven cuts", "[mpi][pressure]") {
    // Both solves reach relative residual 1e-12; the difference of the two solutions is then
    // bounded by κ(A) 1e-12 ~ 1e-9 relative (κ ~ n² at n = 32). Checked at 1e-8 of max |p| = 4.
    const auto m = dirichlet_top();
    const int n = 32;
    for (const auto& dims : test::factorisations(test::world_size())) {
        std::vector<double> p_world, p_self;
        run(m, n, dirichlet_top_bc(), MPI_COMM_WORLD, 1e-12, &p_world, dims);
        // the whole grid on every rank alone, then this rank's owned box of it
        const GridGeometry geom = grid_of(n);
        auto dec = test::uneven(geom, {false, false, false}, MPI_COMM_WORLD, dims);
        const Layout layout(geom, dec, 2);
        std::vector<double> full;
        run(m, n, dirichlet_top_bc(), MPI_COMM_SELF, 1e-12, &full);
        const CellBox own = layout.owned_cells();
        Field::for_each(own, [&](int i, int j, int k) {
            p_self.push_back(full[static_cast<std::size_t>((k * n + j) * n + i)]);
        });
        REQUIRE(p_self.size() == p_world.size());
        double diff = 0.0;
        for (std::size_t c = 0; c < p_self.size(); ++c)
            diff = std::max(diff, std::abs(p_self[c] - p_world[c]));
        MPI_Allreduce(MPI_IN_PLACE, &diff, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        INFO("dims " << dec.dims()[0] << "x" << dec.dims()[1] << "x" << dec.dims()[2]);
        CHECK(diff < 4e-8);
    }
}

TEST_CASE("pressure: non-convergence and bad coefficients are NumericalErrors", "[mpi][pressure]") {
    const GridGeometry geom = grid_of(16);
    auto dec = test::uneven(geom, {false, false, false}, MPI_COMM_WORLD);
    const Layout layout(geom, dec, 2);
    std::array<Field, 3> a{Field(layout, Stagger::face_x, 1.0), Field(layout, Stagger::face_y, 1.0),
                           Field(layout, Stagger::face_z, 1.0)};
    Field rhs(layout, Stagger::cell), p(layout, Stagger::cell);
    Field::for_each(rhs.owned(),
                    [&](int i, int j, int k) { rhs(i, j, k) = std::sin(i + 2.0 * j + 3.0 * k); });
    {
        fluid::PressureSolver s(layout, dirichlet_top_bc(), {1e-14, 2, 1});
        s.set_coefficients(a);
        CHECK_THROWS_AS(s.solve(p, rhs), NumericalError);
    }
    {
        fluid::PressureSolver s(layout, dirichlet_top_bc(), {1e-8, 100, 1});
        if (layout.owned_cells().contains({8, 8, 8})) a[2](8, 8, 8) = 0.0; // one bad face
        CHECK_THROWS_AS(s.set_coefficients(a), NumericalError);
    }
    PressureBcs wrong = dirichlet_top_bc();
    wrong[0][0].type = PressureBcType::periodic;
    CHECK_THROWS_AS(fluid::PressureSolver(layout, wrong, {}), InputError);
}

namespace {

struct ColumnCase {
    Index3 n;
    std::array<bool, 3> periodic; // x, y periodic (z never)
};

/// A packed-bed-like column (the gas solver's frozen bed): uniform a = 0.37, cubic 1 mm cells,
/// Neumann bottom, Dirichlet top (p = 0), periodic or Neumann sides, split along z only.
/// p = cos(πz/(2Lz)) is 1D, so the discrete solution is the same for every side condition.
Outcome run_column(const ColumnCase& cc, MPI_Comm comm, double tol) {
    GridGeometry geom;
    geom.lo = {0, 0, 0};
    geom.hi = {0.001 * cc.n[0], 0.001 * cc.n[1], 0.001 * cc.n[2]};
    geom.n = cc.n;
    PressureBcs bc = all(PressureBcType::neumann);
    for (std::size_t d = 0; d < 2; ++d)
        if (cc.periodic[d])
            bc[d] = {PressureBc{PressureBcType::periodic}, PressureBc{PressureBcType::periodic}};
    bc[2][1] = {PressureBcType::dirichlet, 0.0};
    auto dec = test::uneven(geom, cc.periodic, comm, {1, 1, 0});
    const Layout layout(geom, dec, 2);
    const double a0 = 0.37;
    std::array<Field, 3> a{Field(layout, Stagger::face_x, a0), Field(layout, Stagger::face_y, a0),
                           Field(layout, Stagger::face_z, a0)};
    Field rhs(layout, Stagger::cell), p(layout, Stagger::cell);
    const double kz = pi / (2 * geom.hi[2]);
    Field::for_each(rhs.owned(), [&](int i, int j, int k) {
        rhs(i, j, k) = -a0 * kz * kz * std::cos(kz * geom.centre(2, k));
    });
    fluid::PressureSolver solver(layout, bc, {tol, 100, 1});
    solver.set_coefficients(a);
    Outcome out;
    out.result = solver.solve(p, rhs);
    Field::for_each(p.owned(), [&](int i, int j, int k) {
        out.max_error =
            std::max(out.max_error, std::abs(p(i, j, k) - std::cos(kz * geom.centre(2, k))));
    });
    MPI_Allreduce(MPI_IN_PLACE, &out.max_error, 1, MPI_DOUBLE, MPI_MAX, comm);
    return out;
}

} // namespace

TEST_CASE("pressure: periodic side faces with few cells + Dirichlet top (frozen-bed column)",
          "[mpi][pressure]") {
    // Regression: with red-black Gauss-Seidel hypre's PFMG used non-Galerkin coarse operators
    // and PCG stagnated (8x8x16: 2e-7 periodic x, 5e-2 periodic x and y after 300 iterations)
    // or broke down (4x4x24 periodic x, y: residual 2.4 after 2 iterations), while 16³ and the
    // walls converged. Now every case converges like the walls case, to the same 1D answer.
    const std::vector<ColumnCase> cases = {
        {{8, 8, 16}, {false, false, false}}, {{8, 8, 16}, {true, false, false}},
        {{8, 8, 16}, {true, true, false}},   {{4, 4, 24}, {false, false, false}},
        {{4, 4, 24}, {true, true, false}},   {{3, 5, 16}, {true, true, false}},
        {{6, 6, 16}, {true, true, false}},   {{16, 16, 16}, {true, true, false}},
        {{4, 8, 32}, {true, true, false}}};
    std::array<double, 2> reference{-1.0, -1.0}; // walls: nz = 16, 24
    for (const auto& cc : cases) {
        const std::string name = std::to_string(cc.n[0]) + "x" + std::to_string(cc.n[1]) + "x" +
                                 std::to_string(cc.n[2]) + (cc.periodic[0] ? " periodic x" : "") +
                                 (cc.periodic[1] ? " periodic y" : "");
        INFO(name);
        Outcome o;
        REQUIRE_NOTHROW(o = run_column(cc, MPI_COMM_WORLD, 1e-12));
        log_result(name, cc.n[2], o);
        CHECK(o.result.iterations <= 30);
        CHECK(o.result.relative_residual < 1e-11);
        CHECK(o.max_error < 2e-3); // O(h²) discretisation error of the 1D problem
        const std::size_t r = cc.n[2] == 24 ? 1 : 0;
        if (!cc.periodic[0] && !cc.periodic[1])
            reference[r] = o.max_error;
        else if (reference[r] >= 0.0 && cc.n[2] != 32)
            CHECK(std::abs(o.max_error - reference[r]) < 1e-9);
    }
}

TEST_CASE("pressure: a kept preconditioner solves the updated matrix", "[mpi][pressure]") {
    // The fluid steps between PFMG set-ups (PressureSolverParams::preconditioner_every) solve
    // with the new matrix and the V-cycle of an older one. Set up on a0 = a (1 + 0.3 cos 3x),
    // update to the manufactured a: the answer must be the freshly set-up solve's to the
    // tolerance (both reach relative residual 1e-12 on the same matrix: the difference is
    // bounded by κ(A) 1e-12 ~ 1e-9 relative; checked at 1e-8 of max |p| = 4), in not many
    // more iterations, and the residual check (of the new matrix) must hold.
    const auto m = dirichlet_top();
    const int n = 24;
    const GridGeometry geom = grid_of(n);
    auto dec = test::uneven(geom, {false, false, false}, MPI_COMM_WORLD);
    const Layout layout(geom, dec, 2);
    std::array<Field, 3> a{Field(layout, Stagger::face_x), Field(layout, Stagger::face_y),
                           Field(layout, Stagger::face_z)};
    std::array<Field, 3> a0 = a;
    for (int d = 0; d < 3; ++d)
        Field::for_each(a[static_cast<std::size_t>(d)].owned(), [&](int i, int j, int k) {
            Vec3 r{geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)};
            r[d] = geom.face(d, Index3{i, j, k}[static_cast<std::size_t>(d)]);
            a[static_cast<std::size_t>(d)](i, j, k) = m.a(r);
            a0[static_cast<std::size_t>(d)](i, j, k) = m.a(r) * (1.0 + 0.3 * std::cos(3.0 * r.x));
        });
    Field rhs(layout, Stagger::cell), p_fresh(layout, Stagger::cell), p_kept(layout, Stagger::cell);
    Field::for_each(rhs.owned(), [&](int i, int j, int k) {
        rhs(i, j, k) = m.rhs({geom.centre(0, i), geom.centre(1, j), geom.centre(2, k)});
    });
    fluid::PressureSolver fresh(layout, dirichlet_top_bc(), {1e-12, 500, 1});
    fresh.set_coefficients(a);
    const auto rf = fresh.solve(p_fresh, rhs);

    fluid::PressureSolver kept(layout, dirichlet_top_bc(), {1e-12, 500, 1});
    CHECK_FALSE(kept.has_preconditioner());
    CHECK_THROWS_AS(kept.update_coefficients(a), InternalError); // nothing to keep yet
    kept.set_coefficients(a0);
    REQUIRE(kept.has_preconditioner());
    kept.update_coefficients(a);
    const auto rk = kept.solve(p_kept, rhs);
    double diff = 0.0;
    Field::for_each(p_fresh.owned(), [&](int i, int j, int k) {
        diff = std::max(diff, std::abs(p_fresh(i, j, k) - p_kept(i, j, k)));
    });
    MPI_Allreduce(MPI_IN_PLACE, &diff, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    if (test::world_rank() == 0)
        WARN("fresh set-up: " << rf.iterations << " iterations; kept (a0 = a (1 + 0.3 cos 3x)): "
                              << rk.iterations << ", max difference " << diff);
    CHECK(rk.relative_residual <= 1e-11);
    CHECK(diff < 4e-8);
    CHECK(rk.iterations <= 2 * rf.iterations);
    // bad coefficients in an update are reported as in a set-up
    if (layout.owned_cells().contains({8, 8, 8})) a[2](8, 8, 8) = -1.0;
    CHECK_THROWS_AS(kept.update_coefficients(a), NumericalError);
}
