// The pair loop (two contacts at a time, contact_lanes.hpp) against the scalar law applied pair
// by pair, and the lane kernel's exact antisymmetry, on random dense clusters.
#include "contact/contact_forces.hpp"
#include "contact/contact_lanes.hpp"
#include "particles/neighbor_list.hpp"
#include "particles/particle_store.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pyrobed;

namespace {

contact::PairLaw law(const std::string& a, const std::string& b, double kn, double mu) {
    return {a, b, kn, 0.9, mu, 2.0 / 7.0, 0.5, ""};
}

struct Cluster {
    particles::ParticleStore p;
    particles::NeighborList list;
    contact::ContactModel model;
    contact::PairHistory shear;
};

/// n random particles in a cube (many overlaps of up to tens of %), the last n_ghost of them
/// marked as ghosts; random velocities, spins and spring history (some on pairs that no longer
/// touch, which must forget it).
void make_cluster(Cluster& c, bool two_sizes, int n, int n_ghost, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double side = 6e-3, r0 = 0.5e-3, rho = 2500;
    for (int i = 0; i < n; ++i) {
        const int mat = two_sizes ? i % 2 : 0;
        const double r = mat == 0 ? r0 : 0.7 * r0;
        const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
        const Vec3 x{side * u(rng), side * u(rng), side * u(rng)};
        const Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
        const Vec3 w{300 * (u(rng) - 0.5), 300 * (u(rng) - 0.5), 300 * (u(rng) - 0.5)};
        c.p.add(static_cast<std::uint64_t>(i + 1), mat, r, m, x, v, w);
    }
    c.p.set_owned(static_cast<std::size_t>(n - n_ghost));
    c.list.build(c.p, 0.2 * r0, {0, 0, 0}, {side, side, side}, 2.2 * r0);
    std::vector<std::string> names =
        two_sizes ? std::vector<std::string>{"a", "b"} : std::vector<std::string>{"a"};
    std::vector<contact::PairLaw> laws{law("a", "a", 1600, 0.3)};
    if (two_sizes) laws.push_back(law("a", "b", 900, 0.1)), laws.push_back(law("b", "b", 400, 0.5));
    c.model = contact::ContactModel::build(names, laws);
    const std::size_t np = c.list.n_pairs();
    c.shear.xi.assign(np, Vec3{});
    c.shear.touching.assign(np, 0);
    for (std::size_t k = 0; k < np; ++k) {
        if (u(rng) < 0.5) continue;
        c.shear.touching[k] = 1;
        c.shear.xi[k] = 1e-5 * Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    }
}

/// The reference: the scalar law on every listed pair in list order.
struct Reference {
    std::vector<Vec3> f, t;
    contact::PairHistory shear;
    double contacts = 0, max_ratio = 0;
};
Reference scalar_reference(const Cluster& c, double dt) {
    const auto& p = c.p;
    Reference ref{std::vector<Vec3>(p.n_local()), std::vector<Vec3>(p.n_local()), c.shear, 0, 0};
    const auto n_owned = static_cast<std::int32_t>(p.n_owned());
    for (std::size_t ii = 0; ii < p.n_local(); ++ii) {
        const auto i = static_cast<std::int32_t>(ii);
        for (std::int32_t k = c.list.first[ii]; k < c.list.first[ii + 1]; ++k) {
            const auto ks = static_cast<std::size_t>(k);
            const auto j = static_cast<std::size_t>(c.list.nbr[ks]);
            const Vec3 d = p.x[ii] - p.x[j];
            const double rsum = p.radius[ii] + p.radius[j];
            if (dot(d, d) >= rsum * rsum) {
                ref.shear.xi[ks] = Vec3{};
                ref.shear.touching[ks] = 0;
                continue;
            }
            ref.shear.touching[ks] = 1;
            const double dist = norm(d);
            const double sqm = std::sqrt(p.mass[ii] * p.mass[j] / (p.mass[ii] + p.mass[j]));
            const auto res = contact::spring_dashpot(
                c.model.law(p.material[ii], p.material[j]), d, dist, rsum - dist, p.v[ii] - p.v[j],
                p.radius[ii] * p.omega[ii] + p.radius[j] * p.omega[j], sqm, dt, ref.shear.xi[ks]);
            ref.f[ii] += res.force;
            ref.t[ii] -= p.radius[ii] * res.n_cross_ft;
            ref.f[j] -= res.force;
            ref.t[j] -= p.radius[j] * res.n_cross_ft;
            ref.contacts += (i < n_owned && static_cast<std::int32_t>(j) < n_owned) ? 1.0 : 0.5;
            ref.max_ratio =
                std::max(ref.max_ratio, (rsum - dist) / (2 * std::min(p.radius[ii], p.radius[j])));
        }
    }
    return ref;
}

double max_norm(const std::vector<Vec3>& a) {
    double m = 0;
    for (const auto& v : a) m = std::max(m, norm(v));
    return m;
}

/// The bed fast path of a mixed scene: material 0's radius and mass (make_cluster).
contact::IdenticalParticles bed_of(const Cluster& c) {
    for (std::size_t i = 0; i < c.p.n_local(); ++i)
        if (c.p.material[i] == 0) return {0, c.p.radius[i], c.p.mass[i]};
    return {};
}

void check_against_reference(bool two_sizes, unsigned seed, bool bed_fast_path = false) {
    Cluster c;
    make_cluster(c, two_sizes, 400, 60, seed);
    const double dt = 1e-6;
    const Reference ref = scalar_reference(c, dt);
    REQUIRE(ref.contacts > 300); // a dense cluster: every row length, odd and even, occurs
    contact::ContactStats stats;
    contact::add_pair_forces(c.p, c.list, c.model, c.shear, dt, stats, !two_sizes,
                             bed_fast_path ? bed_of(c) : contact::IdenticalParticles{});

    // The two differ only by round-off: the lane kernel rotates the spring with d instead of n,
    // takes sqrt(q) near 1 by its series (within 1 ulp) and sums a row's forces in two lanes.
    // Each particle sums < 30 contacts of a few ulps each, so 1e-12 of the largest force is a
    // wide margin; a dropped or doubled lane or a sign error is an O(1) error.
    const double fscale = max_norm(ref.f), tscale = max_norm(ref.t);
    for (std::size_t i = 0; i < c.p.n_local(); ++i) {
        INFO("particle " << i);
        CHECK(norm(c.p.force[i] - ref.f[i]) <= 1e-12 * fscale);
        CHECK(norm(c.p.torque[i] - ref.t[i]) <= 1e-12 * tscale);
    }
    double xi_scale = 0;
    for (const auto& s : ref.shear.xi) xi_scale = std::max(xi_scale, norm(s));
    for (std::size_t k = 0; k < c.list.n_pairs(); ++k) {
        INFO("pair " << k);
        CHECK(c.shear.touching[k] == ref.shear.touching[k]);
        CHECK(norm(c.shear.xi[k] - ref.shear.xi[k]) <= 1e-12 * xi_scale);
    }
    CHECK(stats.contacts == ref.contacts);
    CHECK(stats.max_overlap_ratio == Approx(ref.max_ratio).epsilon(1e-12));
}

} // namespace

TEST_CASE("pair loop: equals the scalar law pair by pair, monodisperse", "[unit]") {
    check_against_reference(false, 7);
    check_against_reference(false, 8);
}

TEST_CASE("pair loop: equals the scalar law pair by pair, two materials and sizes", "[unit]") {
    check_against_reference(true, 9);
}

TEST_CASE("pair loop: equals the scalar law pair by pair, two materials, bed fast path", "[unit]") {
    check_against_reference(true, 9, true);
    check_against_reference(true, 10, true);
}

TEST_CASE("pair loop: the bed fast path takes exactly the pairs of two bed particles", "[unit]") {
    // A bed that matches no particle (material 0 with another mass) leaves every pair on the
    // general path: bitwise the loop without a bed. The true bed moves the a-a pairs to the fast
    // path, which sums them in another order and takes m_eff as m/2 (not m m/(m + m)): some
    // force differs in its last bits, so the dispatch is seen to happen.
    auto forces = [](const contact::IdenticalParticles& bed, bool use_bed) {
        Cluster c;
        make_cluster(c, true, 400, 60, 11);
        contact::ContactStats stats;
        contact::add_pair_forces(c.p, c.list, c.model, c.shear, 1e-6, stats, false,
                                 use_bed ? bed : contact::IdenticalParticles{});
        return std::make_pair(c.p.force, stats.contacts);
    };
    Cluster probe;
    make_cluster(probe, true, 400, 60, 11);
    contact::IdenticalParticles bed = bed_of(probe);
    REQUIRE(bed.active());
    const auto general = forces(bed, false);
    contact::IdenticalParticles no_match = bed;
    no_match.mass *= 1.0 + 1e-15;
    const auto unmatched = forces(no_match, true);
    const auto fast = forces(bed, true);
    REQUIRE(general.first.size() == fast.first.size());
    int differ = 0;
    for (std::size_t i = 0; i < general.first.size(); ++i) {
        CHECK(unmatched.first[i].x == general.first[i].x);
        CHECK(unmatched.first[i].y == general.first[i].y);
        CHECK(unmatched.first[i].z == general.first[i].z);
        differ += fast.first[i].x != general.first[i].x || fast.first[i].y != general.first[i].y ||
                  fast.first[i].z != general.first[i].z;
    }
    CHECK(differ > 0);
    CHECK(fast.second == general.second); // the same contacts, counted once
}

TEST_CASE("lane kernel: (j, i) is the exact negation of (i, j), in either lane", "[unit]") {
    using namespace contact;
    const auto c = lanes::splat(coefficients(law("a", "a", 1600, 0.3)));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto rnd = [&](double s) { return s * Vec3{u(rng), u(rng), u(rng)}; };
    auto pack = [](const Vec3& a, const Vec3& b) {
        return lanes::V3{lanes::D{a.x, b.x}, lanes::D{a.y, b.y}, lanes::D{a.z, b.z}};
    };
    int sliding = 0;
    for (int trial = 0; trial < 200; ++trial) {
        Vec3 d[2], vr[2], wr[2], s[2];
        for (int l = 0; l < 2; ++l) {
            d[l] = rnd(1e-3);
            const double len = norm(d[l]);
            d[l] = (0.99e-3 / len) * d[l]; // 1 % overlap of two 0.5 mm spheres
            vr[l] = rnd(0.5), wr[l] = rnd(0.1), s[l] = rnd(trial % 2 ? 1e-5 : 1e-8);
        }
        const lanes::D rsum{1e-3, 1e-3}, sqm = lanes::splat(std::sqrt(0.5 * 1e-6));
        auto run = [&](const Vec3* dd, const Vec3* v, const Vec3* w, const Vec3* h, int a,
                       double sign, lanes::V3& xi) {
            const lanes::V3 dv = pack(sign * dd[a], sign * dd[1 - a]);
            xi = pack(sign * h[a], sign * h[1 - a]);
            const lanes::D d2 = lanes::dot(dv, dv), dist = lanes::sqrt(d2);
            return lanes::spring_dashpot(c, dv, d2, dist, rsum - dist,
                                         pack(sign * v[a], sign * v[1 - a]), pack(w[a], w[1 - a]),
                                         sqm, 1e-6, xi);
        };
        lanes::V3 xi_ij, xi_ji, xi_sw;
        const auto ij = run(d, vr, wr, s, 0, 1.0, xi_ij);
        const auto ji = run(d, vr, wr, s, 0, -1.0, xi_ji);
        const auto sw = run(d, vr, wr, s, 1, 1.0, xi_sw);
        for (int l = 0; l < 2; ++l) {
            const Vec3 f = lanes::lane(ij.force, l), x = lanes::lane(xi_ij, l);
            CHECK(lanes::lane(ji.force, l).x == -f.x);
            CHECK(lanes::lane(ji.force, l).y == -f.y);
            CHECK(lanes::lane(ji.force, l).z == -f.z);
            CHECK(lanes::lane(ji.n_cross_ft, l).x == lanes::lane(ij.n_cross_ft, l).x);
            CHECK(lanes::lane(ji.n_cross_ft, l).z == lanes::lane(ij.n_cross_ft, l).z);
            CHECK(lanes::lane(xi_ji, l).y == -x.y);
            CHECK(lanes::lane(sw.force, 1 - l).x == f.x); // a lane does not see the other
            CHECK(lanes::lane(xi_sw, 1 - l).z == x.z);
            const Vec3 ft = f - (dot(f, d[l]) / dot(d[l], d[l])) * d[l];
            const double fn = dot(f, d[l]) / norm(d[l]);
            if (norm(ft) >= 0.3 * std::abs(fn) * (1 - 1e-12)) ++sliding;
        }
    }
    CHECK(sliding > 20); // both regimes were exercised
    CHECK(sliding < 380);
}

TEST_CASE("pair loop: a pair listed as (i, j) or as (j, i) gets exactly opposite forces",
          "[unit]") {
    // Two ranks that share a pair may list it either way round; their forces, torques and
    // springs must agree bitwise (docs/design-decisions.md). Both orders, over several steps.
    for (bool two_sizes : {false, true}) {
        std::mt19937_64 rng(two_sizes ? 11 : 12);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const double r0 = 0.5e-3, ra = r0, rb = two_sizes ? 0.7 * r0 : r0;
        const Vec3 xa{0, 0, 0}, xb = (0.98 * (ra + rb)) * Vec3{0.6, 0.48, 0.64};
        Vec3 va{u(rng), u(rng), u(rng)}, vb{u(rng), u(rng), u(rng)};
        Vec3 wa = 300.0 * Vec3{u(rng), u(rng), u(rng)}, wb = 300.0 * Vec3{u(rng), u(rng), u(rng)};
        Cluster c[2];
        for (int order = 0; order < 2; ++order) {
            auto& p = c[order].p;
            auto add = [&](int which) {
                const double r = which ? rb : ra;
                p.add(static_cast<std::uint64_t>(which + 1), two_sizes ? which : 0, r,
                      2500 * 4.0 / 3.0 * M_PI * r * r * r, which ? xb : xa, which ? vb : va,
                      which ? wb : wa);
            };
            add(order), add(1 - order);
            c[order].list.build(p, 0.1 * r0, {-3e-3, -3e-3, -3e-3}, {3e-3, 3e-3, 3e-3}, 6e-3);
            REQUIRE(c[order].list.n_pairs() == 1);
            std::vector<std::string> names{"a", "b"};
            c[order].model = contact::ContactModel::build(
                names,
                {law("a", "a", 1600, 0.3), law("a", "b", 900, 0.1), law("b", "b", 400, 0.5)});
            c[order].shear.xi.assign(1, Vec3{});
            c[order].shear.touching.assign(1, 0);
        }
        for (int step = 0; step < 20; ++step) {
            Vec3 fa[2], ta[2];
            for (int order = 0; order < 2; ++order) {
                auto& p = c[order].p;
                std::fill(p.force.begin(), p.force.end(), Vec3{});
                std::fill(p.torque.begin(), p.torque.end(), Vec3{});
                contact::ContactStats stats;
                contact::add_pair_forces(p, c[order].list, c[order].model, c[order].shear, 1e-6,
                                         stats, !two_sizes);
                const std::size_t a = order == 0 ? 0 : 1; // where particle 'a' sits
                fa[order] = p.force[a], ta[order] = p.torque[a];
                CHECK(p.force[1 - a].x == -p.force[a].x);
                CHECK(p.force[1 - a].z == -p.force[a].z);
            }
            CHECK(fa[0].x == fa[1].x);
            CHECK(fa[0].y == fa[1].y);
            CHECK(fa[0].z == fa[1].z);
            CHECK(ta[0].x == ta[1].x);
            CHECK(ta[0].z == ta[1].z);
            CHECK(c[0].shear.xi[0].x == -c[1].shear.xi[0].x);
            CHECK(c[0].shear.xi[0].y == -c[1].shear.xi[0].y);
        }
    }
}
