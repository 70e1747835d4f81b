// Feeding and removal in runs at 1-4 ranks (docs/feeding.md). The scenes have no gravity and
// fed particles that never touch each other: every fed particle flies ballistically at the entry
// velocity, so birth times, exit times and residence times have closed forms.
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "checkpoint/rotation.hpp"
#include "service/checkpoints.hpp"
#include "service/simulation_state.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

using namespace pyrobed;
namespace fs = std::filesystem;

namespace {

constexpr double d_p = 5e-4;      // m
constexpr double rho = 600;       // kg/m³ (cellulose)
constexpr double dt = 5e-7;       // s (t_c/Δt = 22 for two fed particles at k_n 1600)
constexpr double box_x = 1.25e-3; // m, the removal box starts here
constexpr double steps_per_particle = 100;

double particle_mass() {
    return rho * std::numbers::pi * d_p * d_p * d_p / 6;
}

/// A 3 x 4 x 10 mm box; one static particle away from the feed path; a feeder on x_lo
/// (y in [0, 4] mm, z in [2, 6] mm) at `speed` (m/s), one particle due every
/// `per` steps; a removal box x >= 1.25 mm.
testing::Scene feed_scene(long steps, double speed, double per = steps_per_particle,
                          const std::string& inserts = "") {
    testing::Scene s;
    s.hi[0] = 3e-3;
    s.hi[1] = 4e-3;
    s.hi[2] = 10e-3;
    s.density = rho;
    s.dt = dt;
    s.steps = steps;
    const double c[3] = {1e-3, 3e-3, 9e-3}, v[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, d_p, v) + inserts;
    const double mdot = particle_mass() / (per * dt);
    s.inserts += "[[feeders]]\nmaterial = \"grain\"\ndiameter_m = " + testing::g17(d_p) +
                 "\nmass_flow_kg_s = " + testing::g17(mdot) +
                 "\nface = \"x_lo\"\nlo_m = [0.0, 0.002]\nhi_m = [0.004, 0.006]\nvelocity_m_s = " +
                 testing::g17(speed) + "\nseed = 11\n";
    s.extra = "[[removal_boxes]]\nlo_m = [" + testing::g17(box_x) +
              ", 0.0, 0.0]\nhi_m = [0.003, 0.004, 0.01]\n"
              "[parallel]\nrebalance_threshold = 1.05\nrebalance_check_every = 1\n";
    return s;
}

struct Totals {
    std::int64_t events = 0, checked = 0, late = 0;
    double worst_residence_error = 0;
};

/// Every exit event of a fed particle against the ballistic closed form: entry at x = r, the box
/// at x = box_x, so the removal comes at the first step with r + v (t - t_b) >= box_x: the
/// residence time lies in [L/v, L/v + Δt] (L = box_x - r), to the round-off of the step sums.
void check_events(simulation::Simulation& sim, double speed, Totals& tot,
                  std::set<std::uint64_t>& seen) {
    const double L = box_x - 0.5 * d_p, tau = L / speed;
    const double per = particle_mass() / (particle_mass() / (steps_per_particle * dt));
    for (const auto& e : sim.take_exit_events()) {
        ++tot.events;
        CHECK(seen.insert(e.id).second); // no particle exits twice
        CHECK(e.mass == Approx(particle_mass()).epsilon(1e-14));
        CHECK(e.diameter == d_p);
        CHECK(e.x.x >= box_x);
        if (e.birth_time == 0) continue; // an initial particle
        // fed particle: id = 2 + its particle number (id 1 is the initial particle)
        const auto number = static_cast<double>(e.id - 2);
        const double due = (number + 1) * per;
        CHECK(e.birth_time >= due - 1e-12);
        if (e.birth_time > due + dt + 1e-12) ++tot.late; // waited at a blocked port
        const double err = e.residence_time() - tau;
        CHECK(err >= -1e-9 * tau);
        CHECK(err <= dt * (1 + 1e-6));
        tot.worst_residence_error = std::max(tot.worst_residence_error, std::abs(err));
        ++tot.checked;
    }
}

std::int64_t sum(std::int64_t v) {
    std::int64_t s = 0;
    MPI_Allreduce(&v, &s, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    return s;
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d =
        fs::absolute("feed_" + name + "_np" + std::to_string(comm_size(MPI_COMM_WORLD)));
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        fs::remove_all(d);
        fs::create_directories(d);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    return d;
}

} // namespace

TEST_CASE("a feeder feeds its mass flow; removal balances the count exactly", "[mpi]") {
    const double speed = 0.5;
    const long steps = 24000; // 12 ms: 240 particles due, the first exits after 2 ms
    const auto c = testing::make_case(feed_scene(steps, speed));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    CHECK(sim.next_id() == 2);
    Totals tot;
    std::set<std::uint64_t> seen;
    int balances = 0;
    for (long k = 1; k <= steps; ++k) {
        sim.step();
        if (k % 500 != 0) continue;
        check_events(sim, speed, tot, seen);
        // fed − exited = change of the particle count, exactly, at every check
        CHECK(sim.global_particles() == 1 + sim.fed_particles() - sim.exited_particles());
        ++balances;
    }
    CHECK(balances == 48);
    const auto& f = c.feeders[0];
    const double t = sim.time();
    const double fed_mass = static_cast<double>(sim.fed_particles()) * f.particle_mass();
    // the schedule gives floor(ṁ t / m_p): at most one particle (1/240 = 0.42 %) short, plus
    // any carried at a crowded port at the end; 1 % is the bound
    CHECK(fed_mass == Approx(f.mass_flow_kg_s * t).epsilon(0.01));
    CHECK(sim.fed_particles() <= particles::particles_due(f, t));
    CHECK(sim.next_id() == 2 + static_cast<std::uint64_t>(sim.fed_particles()));
    // exits: the fed particles of the first 10 ms (200, less those a crowded port delayed)
    const std::int64_t events = sum(tot.events), checked = sum(tot.checked);
    CHECK(events == sim.exited_particles());
    CHECK(checked >= 190);
    CHECK(checked <= 200);
    const std::int64_t late = sum(tot.late);
    const std::int64_t present_total = sim.global_particles(); // collective
    if (comm_rank(MPI_COMM_WORLD) == 0)
        WARN("fed " << sim.fed_particles() << " (" << 100 * (fed_mass / (f.mass_flow_kg_s * t) - 1)
                    << " % off the set flow), exited " << events << ", late at the port " << late
                    << ", worst |residence - L/v| " << tot.worst_residence_error
                    << " s, rebalances " << sim.rebalances());
    // the ids of the particles present: unique, and with the exited ones exactly 1 .. next - 1
    const auto g = sim.gather();
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        std::set<std::uint64_t> present(g.id.begin(), g.id.end());
        CHECK(present.size() == g.id.size());
        CHECK(static_cast<std::int64_t>(present.size()) == present_total);
    }
}

TEST_CASE("a blocked port waits, carries its deficit and catches up, never overlapping", "[mpi]") {
    // a lattice layer of 8 x 8 particles covers the port and moves off at the feed speed: every
    // candidate overlaps it until it has moved ~0.3 mm (1.5 ms at 0.2 m/s)
    const double speed = 0.2;
    const std::string wall_layer =
        "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0005\n"
        "box_lo_m = [5e-5, 0.0, 0.002]\nbox_hi_m = [5.5e-4, 0.004, 0.006]\nspacing_m = 0.0005\n"
        "velocity = \"fixed\"\nvelocity_m_s = [0.2, 0.0, 0.0]\n";
    const long steps = 20000;
    const auto c = testing::make_case(feed_scene(steps, speed, 200, wall_layer));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    REQUIRE(sim.global_particles() == 65);
    const auto& f = c.feeders[0];
    double worst_overlap = 0;
    std::int64_t due_while_blocked = 0;
    for (long k = 1; k <= steps; ++k) {
        sim.step();
        if (k % 100 == 0) worst_overlap = std::max(worst_overlap, sim.thermo().max_overlap_ratio);
        if (k == 2000) { // 1 ms: the layer has moved 0.2 mm, every candidate is covered
            due_while_blocked = particles::particles_due(f, sim.time());
            CHECK(due_while_blocked == 10);
            CHECK(sim.fed_particles() == 0);
            CHECK(sim.feeder_states()[0].head_attempts > 0);
        }
    }
    // caught up: at 10 ms everything due is in (the port holds ~30 at once, 10 were waiting)
    CHECK(sim.fed_particles() == particles::particles_due(f, sim.time()));
    // the fed particles move with the layer and never touch it or each other; a feeder never
    // inserts into an overlap (stability.overlap_warn = 0.05 would be the limit)
    CHECK(worst_overlap <= c.stability.overlap_warn);
    // touching pairs (a fed particle placed at contact distance) overlap by round-off only
    CHECK(worst_overlap <= 1e-12);
    if (comm_rank(MPI_COMM_WORLD) == 0)
        WARN("blocked port: " << due_while_blocked << " due at 1 ms, fed " << sim.fed_particles()
                              << ", worst overlap / d " << worst_overlap);
    CHECK(sim.global_particles() == 65 + sim.fed_particles() - sim.exited_particles());
    CHECK(sim.exited_particles() >= 64); // the layer went through the removal box
}

TEST_CASE("feeding and removal are rank invariant and continue bitwise across a checkpoint",
          "[mpi]") {
    const double speed = 0.5;
    const long steps = 12000, split = 5003;
    const auto c = testing::make_case(feed_scene(steps, speed));
    // the same run on rank 0 alone: the reference of rank invariance
    simulation::GatheredState solo;
    std::int64_t solo_fed = 0, solo_exited = 0;
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        simulation::Simulation one(c, MPI_COMM_SELF);
        one.setup();
        for (long k = 0; k < steps; ++k) one.step();
        solo = one.gather();
        solo_fed = one.fed_particles();
        solo_exited = one.exited_particles();
    }
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (long k = 0; k < steps; ++k) whole.step();
    const auto ref = whole.gather();
    const std::int64_t exited = whole.exited_particles();

    const fs::path dir = fresh_dir("continuation");
    {
        simulation::Simulation first(c, MPI_COMM_WORLD);
        first.setup();
        for (long k = 0; k < split; ++k) first.step();
        service::StateRegistry reg;
        reg.add(service::simulation_section(first, MPI_COMM_WORLD));
        service::write_checkpoint(dir, first.step_count(), first.time(), reg, c.resolved_toml, 3,
                                  MPI_COMM_WORLD);
    }
    const auto found = checkpoint::find_newest_valid(dir, MPI_COMM_WORLD);
    REQUIRE(found.found);
    simulation::Simulation second(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, MPI_COMM_WORLD));
    service::read_checkpoint(found.found->path, reg, MPI_COMM_WORLD);
    CHECK(second.step_count() == split);
    CHECK(second.fed_particles() > 0);
    for (long k = split; k < steps; ++k) second.step();
    const auto got = second.gather();
    CHECK(second.fed_particles() == whole.fed_particles());
    CHECK(second.exited_particles() == exited);
    CHECK(second.next_id() == whole.next_id());
    CHECK(second.feeder_states()[0].inserted == whole.feeder_states()[0].inserted);
    CHECK(second.rebuilds() == whole.rebuilds());
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        // bitwise continuation on the same rank count
        CHECK(got.id == ref.id);
        CHECK(testing::max_rel(ref.x, got.x) == 0.0);
        CHECK(testing::max_rel(ref.v, got.v) == 0.0);
        // rank invariance: the same particles (ids) at the same positions; the fed particles'
        // motion is x += v Δt on every rank count, so the agreement is exact here
        CHECK(solo_fed == whole.fed_particles());
        CHECK(solo_exited == exited);
        REQUIRE(solo.id == ref.id);
        CHECK(testing::max_rel(solo.x, ref.x) <= 1e-12);
        CHECK(testing::max_rel(solo.v, ref.v) <= 1e-12);
        std::set<std::uint64_t> unique(ref.id.begin(), ref.id.end());
        CHECK(unique.size() == ref.id.size());
        CHECK(ref.id.size() > 30);
    }
}

TEST_CASE("fed particles get the feeder's temperature and run the insert hooks", "[mpi]") {
    // a scene with heat transfer: the temperature of a fed particle is the feeder's; the hooks
    // see exactly the new particles (ids, index ranges) on the rank that owns them
    auto s = feed_scene(3000, 0.5);
    s.material = "heat_capacity_j_kg_k = 2300.0\nconductivity_w_m_k = 0.1\n";
    s.inserts.insert(s.inserts.find("[[feeders]]"), "temperature_k = 700.0\n");
    s.inserts += "temperature_k = 300.0\n";
    s.extra += "[heat]\nmodel = \"particles\"\nconvection = false\ncontact_conduction = "
               "\"batchelor_obrien\"\n"
               "pfp_conduction = \"none\"\nevery_steps = 1\nwalls = \"adiabatic\"\n";
    const auto c = testing::make_case(s);
    REQUIRE(c.feeders.at(0).temperature_k == 300.0);
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    std::vector<std::uint64_t> hooked;
    std::int64_t calls = 0;
    sim.on_insert([&](particles::ParticleStore& p, std::size_t first, std::size_t last) {
        ++calls;
        const auto& T = p[p.id_of<double>("temperature")];
        for (std::size_t i = first; i < last; ++i) {
            hooked.push_back(p.id[i]);
            CHECK(T[i] == 300.0);
            CHECK(p.material[i] == 0);
            CHECK(p.v[i].x == 0.5);
        }
        CHECK(last == p.n_owned());
    });
    sim.setup();
    for (long k = 0; k < 3000; ++k) sim.step();
    const std::int64_t n_hooked = sum(static_cast<std::int64_t>(hooked.size()));
    CHECK(n_hooked == sim.fed_particles());
    CHECK(sim.fed_particles() == 30);
    CHECK(calls > 0);
    // the initial particle kept its own temperature; the fed ones arrived at 300 K
    const auto T = sim.gather_field("temperature");
    const auto birth = sim.gather_field("birth_time");
    const auto g = sim.gather();
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        REQUIRE(T.size() == g.id.size());
        int fed = 0;
        for (std::size_t i = 0; i < g.id.size(); ++i) {
            if (g.id[i] == 1) {
                CHECK(T[i] == 700.0);
                CHECK(birth[i] == 0.0);
            } else {
                CHECK(birth[i] > 0.0);
                ++fed;
            }
        }
        CHECK(fed == 30);
    }
}

TEST_CASE("an open outlet face removes the particles that leave through it", "[mpi]") {
    // a gas scene with a pressure outlet on top and removal.outlets = true: the top has no
    // particle wall; a particle shot upwards leaves (removed with an event, no escape error), one
    // shot at the x_hi wall bounces back and stays
    testing::Scene s;
    s.density = 2500;
    s.steps = 3000;
    const double up_c[3] = {0.005, 0.005, 0.009}, up_v[3] = {0, 0, 1.0};
    const double side_c[3] = {0.009, 0.005, 0.002}, side_v[3] = {0.5, 0, 0};
    s.inserts =
        testing::one_particle(up_c, 5e-4, up_v) + testing::one_particle(side_c, 5e-4, side_v);
    s.extra = "[gas]\nmodel = \"isothermal\"\ncells = [10, 8, 8]\ndt_s = 1e-5\n"
              "viscosity_pa_s = 1.8e-5\nmolar_mass_kg_kmol = 28.0\ntemperature_k = 300.0\n"
              "pressure_pa = 101325.0\ndrag = \"gidaspow\"\nx_lo = \"no_slip\"\n"
              "x_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
              "z_lo = \"no_slip\"\nz_hi = \"pressure_outlet\"\nz_hi_pressure_pa = 0.0\n"
              "[removal]\noutlets = true\n";
    const auto c = testing::make_case(s);
    CHECK(c.removal.open_face[2][1]);
    CHECK_FALSE(c.removal.open_face[2][0]);
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    std::vector<simulation::ExitEvent> events;
    for (long k = 0; k < 3000; ++k) { // 3 ms; the guards run every 100 steps
        sim.step();
        for (auto& e : sim.take_exit_events()) events.push_back(e);
    }
    CHECK(sim.exited_particles() == 1);
    CHECK(sim.global_particles() == 1);
    CHECK(sum(static_cast<std::int64_t>(events.size())) == 1);
    for (const auto& e : events) {
        CHECK(e.id == 1);
        CHECK(e.x.z > 0.01);
        CHECK(e.x.z < 0.01 + 1.0 * dt); // removed in the step its centre crossed the face
        CHECK(e.v.z > 0.9);             // slowed by the gas drag only
        CHECK(e.birth_time == 0.0);
        CHECK(e.residence_time() == Approx(1e-3).epsilon(0.1)); // 1 mm at about 1 m/s
    }
    const auto g = sim.gather();
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        REQUIRE(g.id.size() == 1);
        CHECK(g.id[0] == 2);
        CHECK(g.v[0].x < 0); // bounced off the x_hi wall, which stays a wall
    }
}

TEST_CASE("feeding into a sheared, colliding bed is rank invariant to round-off", "[mpi]") {
    // the dense mixing bed of the checkpoint tests (periodic x, gravity, strong random
    // velocities, rebalancing every second build) with a feeder on the top wall shooting 0.8 mm
    // grains down into it: the fed particles collide at once. The P-rank run against the run on
    // rank 0 alone: the same ids (every insertion decision agrees) and the same state to 1e-10
    // relative, the bound of the checkpoint tests (the pair sums' order differs between rank
    // counts: round-off, which the collisions amplify; measured 1e-13 in v at 2-4 ranks)
    auto s = testing::mixing_scene(800);
    const double mp = 2500 * std::numbers::pi * 0.0008 * 0.0008 * 0.0008 / 6;
    s.inserts += "[[feeders]]\nmaterial = \"grain\"\ndiameter_m = 0.0008\nmass_flow_kg_s = " +
                 testing::g17(mp / (40 * s.dt)) +
                 "\nface = \"z_hi\"\nlo_m = [0.0, 0.0]\nhi_m = [0.012, 0.006]\n"
                 "velocity_m_s = 0.3\n";
    const auto c = testing::make_case(s);
    simulation::GatheredState solo;
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        simulation::Simulation one(c, MPI_COMM_SELF);
        one.setup();
        for (long k = 0; k < 800; ++k) one.step();
        solo = one.gather();
    }
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    for (long k = 0; k < 800; ++k) sim.step();
    const auto g = sim.gather();
    CHECK(sim.fed_particles() == 20);
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        REQUIRE(solo.id == g.id);
        const double dx = testing::max_rel(solo.x, g.x), dv = testing::max_rel(solo.v, g.v);
        WARN("colliding bed with feeding, " << comm_size(MPI_COMM_WORLD)
                                            << " ranks against 1: max relative difference x " << dx
                                            << ", v " << dv);
        CHECK(dx <= 1e-10);
        CHECK(dv <= 1e-10);
    }
}
