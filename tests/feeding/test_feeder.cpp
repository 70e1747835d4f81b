// The feeder's pure logic (particles/feeder.hpp) and the case-file errors of [[feeders]],
// [removal] and [[removal_boxes]].
#include "support/scene.hpp"

#include "base/error.hpp"
#include "particles/feeder.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace pyrobed;
using particles::FeederParams;

namespace {

FeederParams x_lo_feeder() {
    FeederParams f;
    f.diameter_m = 4e-4;
    f.density_kg_m3 = 600;
    f.mass_flow_kg_s = 16.7e-3 / 3600; // the paper's 16.7 g/h
    f.axis = 0;
    f.side = -1;
    f.lo_m = {0.0, 0.012};
    f.hi_m = {0.002, 0.020};
    f.velocity_m_s = 0.1;
    f.seed = 7;
    return f;
}

} // namespace

TEST_CASE("particles due: floor of the fed mass over the particle mass", "[unit]") {
    auto f = x_lo_feeder();
    f.start_time_s = 0.5;
    const double mp = f.particle_mass();
    CHECK(mp == Approx(600 * std::numbers::pi * 6.4e-11 / 6).epsilon(1e-14));
    const double per = mp / f.mass_flow_kg_s; // s between particles
    CHECK(particles::particles_due(f, 0.0) == 0);
    CHECK(particles::particles_due(f, 0.5) == 0);
    CHECK(particles::particles_due(f, 0.5 + 0.999 * per) == 0);
    CHECK(particles::particles_due(f, 0.5 + 1.001 * per) == 1);
    // exact multiples do not round down; the count never drifts (no accumulated rate)
    int checked = 0;
    for (int n = 1; n <= 20000; n += 37) {
        CHECK(particles::particles_due(f, 0.5 + n * per) == n);
        CHECK(particles::particles_due(f, 0.5 + (n + 0.5) * per) == n);
        ++checked;
    }
    CHECK(checked > 500);
}

TEST_CASE("feeder candidates lie in the port, touch the wall and repeat exactly", "[unit]") {
    const auto f = x_lo_feeder();
    const Vec3 lo{0, 0, 0}, hi{0.02, 0.002, 0.1};
    const std::array<bool, 3> periodic{false, false, false};
    const double r = f.radius();
    double y_min = 1, y_max = 0, z_min = 1, z_max = 0;
    for (std::int64_t k = 0; k < 200; ++k)
        for (std::int64_t a = 0; a < 8; ++a) {
            const Vec3 x = particles::candidate_position(f, k, a, lo, hi, periodic);
            CHECK(x.x == r); // touching the x_lo wall from inside
            CHECK(x.y >= r);
            CHECK(x.y <= 0.002 - r);
            CHECK(x.z >= 0.012 + r);
            CHECK(x.z <= 0.020 - r);
            y_min = std::min(y_min, x.y), y_max = std::max(y_max, x.y);
            z_min = std::min(z_min, x.z), z_max = std::max(z_max, x.z);
            const Vec3 again = particles::candidate_position(f, k, a, lo, hi, periodic);
            CHECK(again.y == x.y);
            CHECK(again.z == x.z);
        }
    // 1600 uniform draws cover the allowed ranges (1.2 mm and 7.6 mm) to within 1 %
    CHECK(y_max - y_min > 0.99 * (0.002 - 2 * r));
    CHECK(z_max - z_min > 0.99 * (0.008 - 2 * r));
    const Vec3 a0 = particles::candidate_position(f, 3, 0, lo, hi, periodic);
    const Vec3 a1 = particles::candidate_position(f, 3, 1, lo, hi, periodic);
    const Vec3 k4 = particles::candidate_position(f, 4, 0, lo, hi, periodic);
    CHECK(a0.z != a1.z);
    CHECK(a0.z != k4.z);
    const Vec3 v = particles::entry_velocity(f);
    CHECK(v.x == 0.1);
    CHECK(v.y == 0.0);
    auto g = f;
    g.axis = 2, g.side = +1;
    CHECK(particles::entry_velocity(g).z == -0.1);
    CHECK(particles::candidate_position(g, 0, 0, lo, hi, periodic).z == 0.1 - r);
    // a port narrower than the particle at the side wall: centred, but one radius off the wall
    auto n = f;
    n.lo_m = {0.0, 0.012};
    n.hi_m = {1e-4, 0.020};
    for (std::int64_t a = 0; a < 4; ++a)
        CHECK(particles::candidate_position(n, 0, a, lo, hi, periodic).y == r);
}

TEST_CASE("overlap test: largest overlap, touching is free, minimum image", "[unit]") {
    const std::vector<Vec3> xs{{0, 0, 0}, {1e-3, 0, 0}};
    const std::vector<double> rs{2e-4, 3e-4};
    // 5e-4 from the first centre: touches it (r 3e-4 + 2e-4), 5e-4 from the second (overlap 1e-4)
    CHECK(particles::largest_overlap({5e-4, 0, 0}, 3e-4, xs, rs) == Approx(1e-4).epsilon(1e-12));
    CHECK(particles::largest_overlap({-5e-4, 0, 0}, 3e-4, xs, rs) == 0.0);
    CHECK(particles::is_free(particles::largest_overlap({-5e-4, 0, 0}, 3e-4, xs, rs)));
    CHECK_FALSE(particles::is_free(particles::largest_overlap({4e-4, 0, 0}, 3e-4, xs, rs)));
    // through a periodic x of length 2e-3: (1.9e-3) is 1e-4 from the first centre's image
    CHECK(particles::largest_overlap({1.9e-3, 0, 0}, 1e-4, xs, rs, {2e-3, 0, 0}) ==
          Approx(2e-4).epsilon(1e-9));
    CHECK(particles::largest_overlap({1.9e-3, 0, 0}, 1e-4, xs, rs) == 0.0);
}

TEST_CASE("choice: first free candidate, blocked head stops its feeder and carries", "[unit]") {
    auto f = x_lo_feeder();
    const std::vector<FeederParams> feeders{f};
    std::vector<particles::FeederState> st(1);
    const Vec3 lo{0, 0, 0}, hi{0.02, 0.002, 0.1};
    const double t = 3.5 * f.particle_mass() / f.mass_flow_kg_s; // 3 due
    auto cands = particles::feed_candidates(feeders, st, t, 256, 4, lo, hi, {});
    REQUIRE(cands.size() == 12);
    CHECK(cands[4].number == 1);
    CHECK(cands[4].attempt == 0);
    // particle 0: attempts 0, 1 occupied; particle 1: all four occupied
    std::vector<char> free(12, 1);
    free[0] = free[1] = 0;
    free[4] = free[5] = free[6] = free[7] = 0;
    auto chosen = particles::choose_candidates(feeders, st, cands, free, 4, {});
    REQUIRE(chosen.size() == 1);
    CHECK(chosen[0].number == 0);
    CHECK(chosen[0].attempt == 2);
    CHECK(st[0].inserted == 1);
    CHECK(st[0].head_attempts == 4); // particle 1 continues with attempt 4
    // next build: particle 1 from attempt 4, then 2; all free: both placed unless they overlap
    cands = particles::feed_candidates(feeders, st, t, 256, 4, lo, hi, {});
    REQUIRE(cands.size() == 8);
    CHECK(cands[0].number == 1);
    CHECK(cands[0].attempt == 4);
    CHECK(cands[4].attempt == 0);
    free.assign(8, 1);
    chosen = particles::choose_candidates(feeders, st, cands, free, 4, {});
    CHECK(st[0].inserted == 1 + static_cast<std::int64_t>(chosen.size()));
    REQUIRE(chosen.size() == 2);
    // the chosen never overlap each other
    const double d = f.diameter_m;
    CHECK(norm(chosen[0].x - chosen[1].x) >= d);
    // all the port's candidates for one particle at the same spot: the second must wait
    auto g = f;
    g.lo_m = {0.0, 0.012};
    g.hi_m = {4e-4, 0.0124}; // exactly one diameter: every candidate at the port's centre
    const std::vector<FeederParams> one{g};
    std::vector<particles::FeederState> s1(1);
    const double t2 = 2.5 * g.particle_mass() / g.mass_flow_kg_s;
    cands = particles::feed_candidates(one, s1, t2, 256, 4, lo, hi, {});
    free.assign(cands.size(), 1);
    chosen = particles::choose_candidates(one, s1, cands, free, 4, {});
    CHECK(chosen.size() == 1);
    CHECK(s1[0].inserted == 1);
    CHECK(s1[0].head_attempts == 4);
}

// ---------------------------------------------------------------- case-file errors

namespace {

std::string feeder_toml(const std::string& face, const std::string& lo, const std::string& hi,
                        const std::string& more = "") {
    return "[[feeders]]\nmaterial = \"grain\"\ndiameter_m = 0.0005\nmass_flow_kg_s = 1e-6\n"
           "face = \"" +
           face + "\"\nlo_m = " + lo + "\nhi_m = " + hi + "\nvelocity_m_s = 0.1\n" + more;
}

testing::Scene feed_scene(const std::string& feeders) {
    testing::Scene s;
    const double c[3] = {0.005, 0.005, 0.005}, v[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, 5e-4, v) + feeders;
    return s;
}

std::string error_of(const testing::Scene& s) {
    try {
        testing::make_case(s);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST_CASE("a valid feeder is read with its face, port and mass flow", "[unit]") {
    const auto c = testing::make_case(
        feed_scene(feeder_toml("x_lo", "[0.0, 0.002]", "[0.01, 0.006]", "start_time_s = 0.25\n")));
    REQUIRE(c.feeders.size() == 1);
    const auto& f = c.feeders[0];
    CHECK(f.axis == 0);
    CHECK(f.side == -1);
    CHECK(f.lo_m[1] == 0.002);
    CHECK(f.hi_m[1] == 0.006);
    CHECK(f.mass_flow_kg_s == 1e-6);
    CHECK(f.start_time_s == 0.25);
    CHECK(f.density_kg_m3 == 2500);
    CHECK(f.retry_every_steps == 100);
    CHECK_FALSE(c.removal.any());
}

TEST_CASE("bad feeders: errors name file, key, value, unit and allowed range", "[unit]") {
    SECTION("port outside the face") {
        const auto msg = error_of(feed_scene(feeder_toml("x_lo", "[0.0, 0.002]", "[0.01, 0.02]")));
        CHECK_THAT(msg, Catch::Contains("test-scene.toml"));
        CHECK_THAT(msg, Catch::Contains("feeders[0].hi_m = [0.01, 0.02] (m) is outside the x_lo "
                                        "face of the domain; z: 0.02 > 0.01; allowed y in [0.0, "
                                        "0.01], z in [0.0, 0.01] (m)"));
    }
    SECTION("empty port") {
        const auto msg =
            error_of(feed_scene(feeder_toml("z_hi", "[0.004, 0.002]", "[0.003, 0.006]")));
        CHECK_THAT(msg, Catch::Contains("feeders[0].hi_m = [0.003, 0.006] (m) must exceed "
                                        "feeders[0].lo_m = [0.004, 0.002] on both axes; x"));
    }
    SECTION("feeder on a periodic face") {
        auto s = feed_scene(feeder_toml("y_lo", "[0.0, 0.0]", "[0.01, 0.01]"));
        s.periodic[1] = true;
        const auto msg = error_of(s);
        CHECK_THAT(msg, Catch::Contains("feeders[0].face = \"y_lo\" is a periodic face "
                                        "(domain.periodic on axis y): a feeder port must be on a "
                                        "wall"));
    }
    SECTION("port not on a wall: a gas outlet face") {
        auto s = feed_scene(feeder_toml("z_hi", "[0.0, 0.0]", "[0.01, 0.01]"));
        s.extra = "[gas]\nmodel = \"isothermal\"\ncells = [4, 4, 4]\ndt_s = 1e-5\n"
                  "viscosity_pa_s = 1.8e-5\nmolar_mass_kg_kmol = 28.0\ntemperature_k = 300.0\n"
                  "pressure_pa = 101325.0\ndrag = \"gidaspow\"\nx_lo = \"no_slip\"\n"
                  "x_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
                  "z_lo = \"no_slip\"\nz_hi = \"pressure_outlet\"\nz_hi_pressure_pa = 0.0\n";
        const auto msg = error_of(s);
        CHECK_THAT(msg, Catch::Contains("feeders[0].face = \"z_hi\" is not a wall: gas.z_hi = "
                                        "\"pressure_outlet\"; allowed: a no_slip or free_slip "
                                        "face"));
    }
    SECTION("zero mass flow") {
        auto t = feeder_toml("x_lo", "[0.0, 0.0]", "[0.01, 0.01]");
        t.replace(t.find("1e-6"), 4, "0.0");
        const auto msg = error_of(feed_scene(t));
        CHECK_THAT(msg, Catch::Contains("mass_flow_kg_s"));
        CHECK_THAT(msg, Catch::Contains("(0, inf)"));
    }
    SECTION("unknown material") {
        auto t = feeder_toml("x_lo", "[0.0, 0.0]", "[0.01, 0.01]");
        t.replace(t.find("grain"), 5, "grian");
        const auto msg = error_of(feed_scene(t));
        CHECK_THAT(msg, Catch::Contains("feeders[0].material = \"grian\" is not a material"));
    }
    SECTION("removal outlets without a gas outlet") {
        auto s = feed_scene("");
        s.extra = "[removal]\noutlets = true\n";
        CHECK_THAT(error_of(s), Catch::Contains("removal.outlets = true needs a gas phase with a "
                                                "pressure_outlet face"));
    }
    SECTION("a removal box outside the domain") {
        auto s = feed_scene("");
        s.extra = "[[removal_boxes]]\nlo_m = [0.0, 0.0, 0.02]\nhi_m = [0.01, 0.01, 0.03]\n";
        CHECK_THAT(error_of(s),
                   Catch::Contains("removal_boxes[0] lies outside the domain along z"));
    }
}

// ---------------------------------------------------------------- exit events in the analysis

#include "base/mpi_env.hpp"
#include "insitu/analysis_engine.hpp"

TEST_CASE("sparse exit_event batches reach the exits task exactly at any rank count", "[mpi]") {
    // every rank is a simulation rank with its own engine (K = 0, as InlineAnalysis); rank r
    // removes r + 1 particles at a few steps that are not sample steps, plus none at most steps:
    // the exits task must count every event once, in the window of the next sample step
    using namespace insitu;
    configure_exit_kind(true, {});
    AnalysisConfig c;
    c.sample_every = 10;
    c.window_steps = 50;
    c.material_count = 2;
    c.tasks = {"particle_count", "exits"};
    const int rank = comm_rank(MPI_COMM_WORLD), size = comm_size(MPI_COMM_WORLD);
    AnalysisEngine engine(c, MPI_COMM_WORLD, 1, rank, size, {});
    std::int64_t sent = 0;
    double residence_sum = 0;
    for (std::int64_t step = 0; step <= 120; ++step) {
        if (step % 17 == 3) { // steps 3, 20, 37, 54, 71, 88, 105: 20 is a sample step
            RecordBatch b(KindId::exit_event, step, 1e-3 * static_cast<double>(step), rank,
                          static_cast<std::size_t>(rank + 1));
            for (std::size_t i = 0; i < b.size(); ++i) {
                b.column<std::uint64_t>(exit_field::id)[i] = static_cast<std::uint64_t>(
                    1000 * step + 10 * rank + static_cast<std::int64_t>(i));
                b.column<std::int32_t>(exit_field::material)[i] = static_cast<std::int32_t>(i % 2);
                b.column<double>(exit_field::time)[i] = 1e-3 * static_cast<double>(step);
                b.column<double>(exit_field::birth_time)[i] = 0.25e-3 * static_cast<double>(i);
                b.column<double>(exit_field::mass)[i] = 1e-8;
                residence_sum +=
                    1e-3 * static_cast<double>(step) - 0.25e-3 * static_cast<double>(i);
                ++sent;
            }
            engine.consume(b);
        }
        if (step % c.sample_every == 0)
            engine.consume(RecordBatch(KindId::particle_sample, step,
                                       1e-3 * static_cast<double>(step), rank, 0));
    }
    engine.finish();
    std::int64_t total = 0;
    double residence_total = 0;
    MPI_Allreduce(&sent, &total, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    MPI_Allreduce(&residence_sum, &residence_total, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    CHECK(total == 7 * size * (size + 1) / 2);
    if (engine.is_root()) {
        const ResultFile f = engine.result_file();
        const ResultGroup* g = nullptr;
        for (const auto& grp : f.groups)
            if (grp.name == "exits") g = &grp;
        REQUIRE(g != nullptr);
        const auto& count = std::get<std::vector<std::int64_t>>(g->find("count")->data);
        const auto& mass = std::get<std::vector<double>>(g->find("mass")->data);
        const auto& mean = std::get<std::vector<double>>(g->find("mean_residence_time")->data);
        // windows [0, 50), [50, 100), [100, 150): events at 3, 20, 37 | 54, 71, 88 | 105
        REQUIRE(count.size() == 3 * 3);
        std::int64_t n = 0;
        double weighted = 0, m = 0;
        for (std::size_t k = 0; k < count.size(); ++k) {
            n += count[k];
            m += mass[k];
            if (count[k] > 0) weighted += mean[k] * static_cast<double>(count[k]);
        }
        CHECK(n == total);
        CHECK(count[2] == 0); // no "other" material
        CHECK(m == Approx(1e-8 * static_cast<double>(total)).epsilon(1e-12));
        // fixed point at 2^-64 s: exact to round-off of the final division
        CHECK(weighted == Approx(residence_total).epsilon(1e-12));
        std::int64_t first_window = count[0] + count[1];
        std::int64_t per_step = size * (size + 1) / 2;
        CHECK(first_window == 3 * per_step);
        CHECK(count[6] + count[7] == per_step);
    }
    configure_exit_kind(false, {});
}
