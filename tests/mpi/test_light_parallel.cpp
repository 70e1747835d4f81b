// MPI tests (1-4 ranks) of light particles (docs/light-particles.md): softened contacts across
// rank boundaries give the same states on every rank count, and the collision-time guard stops
// every rank at the same step when a particle on one rank becomes too light.
#include "support/scene.hpp"

#include "base/error.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>

using namespace pyrobed;
using testing::world_rank;
using testing::world_size;

namespace {

/// The mixing bed of the rank-invariance test (grains d = 1 mm, 2500 kg/m³, k_n = 4000 N/m,
/// e_n = 0.8, dt = 5e-7 s: t_c = 16.7 dt) with a layer of light particles of density rho_light
/// (d = 0.2 mm) on top of it, moving into it with the same random velocities.
testing::Scene light_scene(long steps, double rho_light, const std::string& stability) {
    auto s = testing::mixing_scene(steps);
    const auto law = [](const char* a, const char* b) {
        return std::string("[[contact.pairs]]\nmaterials = [\"") + a + "\", \"" + b +
               "\"]\nstiffness_n_m = 4000.0\nrestitution = 0.8\nfriction = 0.5\n"
               "tangential_stiffness_ratio = 0.2857142857142857\ntangential_damping_ratio = 0.5\n";
    };
    s.extra += "[[materials]]\nname = \"char\"\ndensity_kg_m3 = " + testing::g17(rho_light) + "\n";
    s.extra += law("char", "grain") + law("char", "char") + law("char", "wall");
    s.extra += "[[insert]]\nkind = \"lattice\"\nmaterial = \"char\"\ndiameter_m = 0.0002\n"
               "box_lo_m = [0.0, 0.0003, 0.00915]\nbox_hi_m = [0.0115, 0.0057, 0.0115]\n"
               "spacing_m = 0.0006\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.5\n";
    if (!stability.empty()) s.extra += "[stability]\n" + stability;
    return s;
}

} // namespace

TEST_CASE("softened light contacts across ranks: the same states on 1..4 ranks", "[mpi]") {
    // char of 300 kg/m³: t_c = 3.5 dt against the grains (softened to 10 dt), 2.5 dt among
    // themselves. The tolerance of the rank-invariance test (1e-10: round-off of force sums in
    // another order, grown through the contacts) catches a softened pair that the two ranks of
    // a cross-rank contact computed differently (order-1 differences).
    const auto c = testing::make_case(light_scene(2000, 300, "min_tc_steps = 10.0\n"));
    simulation::GatheredState ref, start;
    for (int ranks = 1; ranks <= world_size(); ++ranks) {
        MPI_Comm sub = MPI_COMM_NULL;
        MPI_Comm_split(MPI_COMM_WORLD, world_rank() < ranks ? 0 : MPI_UNDEFINED, world_rank(),
                       &sub);
        simulation::GatheredState g, g0;
        std::vector<double> radius;
        bool softened = false;
        if (sub != MPI_COMM_NULL) {
            simulation::Simulation sim(c, sub);
            sim.setup();
            g0 = sim.gather();
            for (const auto& ct : sim.collision_times()) softened |= ct.limited();
            for (long k = 0; k < c.time.steps; ++k) sim.step();
            g = sim.gather();
            radius = sim.gather_field("radius");
            MPI_Comm_free(&sub);
        }
        if (world_rank() != 0) continue;
        CHECK(softened);
        if (ranks == 1) {
            ref = g;
            start = g0;
            // the light particles met the bed: many left their free flight (gravity only)
            const double t = static_cast<double>(c.time.steps) * c.time.dt_s;
            int deflected = 0, light = 0;
            for (std::size_t i = 0; i < g.id.size(); ++i) {
                if (radius[i] > 2e-4) continue;
                ++light;
                const Vec3 free = start.v[i] + Vec3{0, 0, -9.81 * t};
                deflected += norm(g.v[i] - free) > 0.05;
            }
            CHECK(light > 100);
            CHECK(deflected > 100);
            WARN(deflected << " of " << light << " light particles deflected by contacts");
            continue;
        }
        const double ex = testing::max_rel(ref.x, g.x), ev = testing::max_rel(ref.v, g.v),
                     ew = testing::max_rel(ref.omega, g.omega);
        WARN(ranks << " ranks vs 1: relative difference x " << ex << ", v " << ev << ", omega "
                   << ew);
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
        CHECK(ew < 1e-10);
    }
}

TEST_CASE("collision-time guard: a light particle on one rank stops every rank", "[mpi]") {
    // char of 1456 kg/m³: t_c = 5.5 dt among themselves (accepted, limit off); one of them, on
    // whichever rank owns it, loses 90 % of its mass: every rank throws the same NumericalError
    // at the same list build (the smallest masses are reduced over all ranks)
    const auto c = testing::make_case(light_scene(400, 1456, ""));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    auto& p = sim.particles();
    for (std::size_t i = 0; i < p.n_owned(); ++i)
        if (p.radius[i] < 2e-4 && p.id[i] % 7 == 3) { // a few light particles, wherever they are
            p.mass[i] *= 0.1;
            p.derive(i, i + 1);
        }
    long step = -1;
    std::string message;
    try {
        for (long k = 0; k < c.time.steps; ++k) {
            sim.step();
            step = k;
        }
    } catch (const NumericalError& e) {
        message = e.what();
    }
    int len = static_cast<int>(message.size()), len_min = 0, len_max = 0;
    long step_min = 0, step_max = 0;
    MPI_Allreduce(&len, &len_min, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(&len, &len_max, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(&step, &step_min, 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(&step, &step_max, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
    INFO(message);
    CHECK(len_min > 0); // every rank stopped
    CHECK(len_min == len_max);
    CHECK(step_min == step_max); // at the same step
    CHECK(step_min < c.time.steps - 1);
    CHECK_THAT(message, Catch::Matchers::Contains("unresolved contacts at step") &&
                            Catch::Matchers::Contains("char-char") &&
                            Catch::Matchers::Contains("stability.min_tc_steps = 10"));
}
