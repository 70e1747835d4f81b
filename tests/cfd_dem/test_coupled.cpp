// The coupled CFD-DEM step (simulation with [gas]) at 1-4 ranks: a small fluidized bed gives the
// same particle states on every rank count, and the gas mass in a closed box stays constant
// while the particles move.
#include "support/scene.hpp"

#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

using namespace pyrobed;

namespace {

using testing::world_rank;
using testing::world_size;

/// 0.5 mm sand in a 6 x 2 x 24 mm column of 1 mm cells, gas through the bottom at `inlet`
/// m/s (0 = closed box), N2 at 773 K; fluid step 1e-5 s = 10 DEM steps.
testing::Scene bed(long steps, double inlet) {
    testing::Scene s;
    s.hi[0] = 0.006;
    s.hi[1] = 0.002;
    s.hi[2] = 0.024;
    s.g[2] = -9.81;
    s.density = 2649;
    s.pair = {1600, 0.9, 0.1, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    s.dt = 1e-6;
    s.steps = steps;
    s.skin = 5e-5;
    const double lo[3] = {0.0003, 0.0003, 0.0003}, hi[3] = {0.0057, 0.0017, 0.006};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0005\n";
    s.inserts += "box_lo_m = " + testing::vec(lo) + "\nbox_hi_m = " + testing::vec(hi);
    s.inserts += "\nspacing_m = 0.00055\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.05\n";
    s.extra = "[gas]\nmodel = \"isothermal\"\ncells = [6, 2, 24]\ndt_s = 1e-5\n"
              "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 773.0\n"
              "pressure_pa = 101325.0\ndrag = \"gidaspow\"\npressure_tolerance = 1e-12\n"
              "x_lo = \"no_slip\"\nx_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n";
    if (inlet > 0)
        s.extra += "z_lo = \"velocity_inlet\"\nz_lo_velocity_m_s = " + testing::g17(inlet) +
                   "\nz_hi = \"pressure_outlet\"\nz_hi_pressure_pa = 0.0\n";
    else
        s.extra += "z_lo = \"no_slip\"\nz_hi = \"no_slip\"\n";
    return s;
}

} // namespace

TEST_CASE("a fluidized bed gives the same particle states on 1..4 ranks", "[mpi]") {
    // 50 fluid steps (500 DEM steps) at twice U_mf; the pressure solve runs to 1e-12, so the
    // rank count changes results by round-off in the force and cell sums only; the issue's
    // bound is 1e-8 relative.
    const auto c = testing::make_case(bed(500, 0.3));
    simulation::GatheredState ref;
    for (int ranks = 1; ranks <= world_size(); ++ranks) {
        MPI_Comm sub = MPI_COMM_NULL;
        MPI_Comm_split(MPI_COMM_WORLD, world_rank() < ranks ? 0 : MPI_UNDEFINED, world_rank(),
                       &sub);
        simulation::GatheredState g;
        if (sub != MPI_COMM_NULL) {
            simulation::Simulation sim(c, sub);
            sim.setup();
            // the bed piles at the bottom, so on several ranks the particles' blocks differ
            // from the gas solver's cell-balanced ones: the coupling moves fields between them
            if (ranks > 1) CHECK_FALSE(sim.gas()->shares_blocks());
            for (long k = 0; k < c.time.steps; ++k) sim.step();
            g = sim.gather();
            MPI_Comm_free(&sub);
        }
        if (world_rank() != 0) continue;
        CHECK(g.id.size() > 200);
        if (ranks == 1) {
            ref = g;
            continue;
        }
        const double ex = testing::max_rel(ref.x, g.x), ev = testing::max_rel(ref.v, g.v);
        WARN(ranks << " ranks vs 1: relative difference x " << ex << ", v " << ev);
        // the partition reorders the force and deposit sums (1 ulp per step) and the bed's
        // contacts amplify that over the run: measured x 1.1e-16, v 1.2e-14 at 2-4 ranks (Zen 3
        // VM); 1e-10 leaves a factor 1e4 for other platforms' round-off, far below what a
        // partition error (a lost force, a doubly counted deposit: 1e-3 and more) would give
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
    }
}

TEST_CASE("gas mass in a closed box stays constant while particles move", "[mpi]") {
    // no inlet, no outlet: Σ ε_f ρ_f V changes only through round-off (1e-12 per step, the
    // issue's bound) although ε_f changes in every cell the particles cross
    const auto c = testing::make_case(bed(300, 0.0));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    const auto* gas = sim.gas();
    REQUIRE(gas != nullptr);
    double m0 = gas->solver().gas_mass(gas->state()), worst = 0;
    for (long k = 0; k < c.time.steps; ++k) {
        sim.step();
        if ((k + 1) % gas->substeps() != 0) continue;
        const double m = gas->solver().gas_mass(gas->state());
        worst = std::max(worst, std::abs(m - m0) / m0);
        m0 = m;
    }
    WARN("largest relative gas-mass change per fluid step: " << worst);
    CHECK(worst < 1e-12);
}

namespace {

/// A 4 x 2 x 24 mm column (4 x 2 x 24 cells, so the cuts can only move along z, on the 3-cell
/// bins) with a cost imbalance the particle count does not see: a static, touching lattice bed
/// in the two bottom bins (vertical contacts from its weight; cost 1 + 1.25 per contact end)
/// below a loose lattice of more particles moving at random; gas at 0.1 m/s (below U_mf). The
/// first cuts balance the count; the first load-balance checks find the contacts and move the
/// cuts down, at 2, 3 and 4 ranks.
testing::Scene rebalancing_bed(long steps) {
    testing::Scene s = bed(steps, 0.1);
    s.hi[0] = 0.004;
    const std::string cells = "cells = [6, 2, 24]";
    s.extra.replace(s.extra.find(cells), cells.size(), "cells = [4, 2, 24]");
    s.skin = 2e-5; // frequent rebuilds
    const double dlo[3] = {0, 0, 0}, dhi[3] = {0.004, 0.002, 0.006};
    const double slo[3] = {0, 0, 0.0062}, shi[3] = {0.004, 0.002, 0.024};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0005\n";
    s.inserts += "box_lo_m = " + testing::vec(dlo) + "\nbox_hi_m = " + testing::vec(dhi);
    s.inserts += "\nspacing_m = 0.0005\nvelocity = \"zero\"\n";
    s.inserts += "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0005\n";
    s.inserts += "box_lo_m = " + testing::vec(slo) + "\nbox_hi_m = " + testing::vec(shi);
    s.inserts += "\nspacing_m = 0.000625\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.1\n";
    s.extra += "[parallel]\nrebalance_threshold = 1.01\nrebalance_check_every = 1\n";
    return s;
}

} // namespace

TEST_CASE("the cut planes follow the load with the gas on, results as on 1 rank", "[mpi]") {
    // 40 fluid steps; the cuts move early (the dense bottom's contacts) and maybe again later.
    // The gas fields move bit for bit, so the gas mass is the same right before and after each
    // rebalance (to the round-off of its sum over other blocks), and the run agrees with the
    // 1-rank run (which never rebalances) to the round-off of the partition, as without
    // rebalancing.
    const auto c = testing::make_case(rebalancing_bed(400));
    simulation::GatheredState ref;
    double ref_mass = 0, ref_dp = 0;
    for (int ranks = 1; ranks <= world_size(); ++ranks) {
        MPI_Comm sub = MPI_COMM_NULL;
        MPI_Comm_split(MPI_COMM_WORLD, world_rank() < ranks ? 0 : MPI_UNDEFINED, world_rank(),
                       &sub);
        simulation::GatheredState g;
        std::int64_t rebalances = 0, checked = 0;
        double mass = 0, dp = 0, worst_move = 0;
        if (sub != MPI_COMM_NULL) {
            simulation::Simulation sim(c, sub);
            sim.setup();
            REQUIRE(sim.gas() != nullptr);
            const std::int64_t at_setup = sim.rebalances();
            for (long k = 0; k < c.time.steps; ++k) {
                const std::int64_t before = sim.rebalances();
                const double m0 = sim.gas()->solver().gas_mass(sim.gas()->state());
                const double dp0 = sim.gas()->pressure_drop();
                sim.step();
                // the gas is unchanged in a step without a fluid step, wherever it lives
                if (sim.rebalances() == before || sim.step_count() % sim.gas()->substeps() == 0)
                    continue;
                const double m1 = sim.gas()->solver().gas_mass(sim.gas()->state());
                const double dp1 = sim.gas()->pressure_drop();
                worst_move = std::max(
                    {worst_move, std::abs(m1 - m0) / m0, std::abs(dp1 - dp0) / std::abs(dp0)});
                ++checked;
            }
            rebalances = sim.rebalances() - at_setup;
            mass = sim.gas()->solver().gas_mass(sim.gas()->state());
            dp = sim.gas()->pressure_drop();
            g = sim.gather();
            MPI_Comm_free(&sub);
        }
        if (world_rank() != 0) continue;
        CHECK(g.id.size() == 888);
        if (ranks == 1) {
            CHECK(rebalances == 0);
            ref = g;
            ref_mass = mass;
            ref_dp = dp;
            continue;
        }
        const double ex = testing::max_rel(ref.x, g.x), ev = testing::max_rel(ref.v, g.v);
        const double em = std::abs(mass - ref_mass) / ref_mass;
        const double ep = std::abs(dp - ref_dp) / std::abs(ref_dp);
        WARN(ranks << " ranks: " << rebalances << " rebalance(s) with the gas on (" << checked
                   << " between fluid steps, gas mass / bed dP moved to " << worst_move
                   << "); vs 1 rank: x " << ex << ", v " << ev << ", gas mass " << em << ", bed dP "
                   << ep);
        CHECK(rebalances >= 1);
        CHECK(checked >= 1); // at least one rebalance between fluid steps was checked
        CHECK(worst_move < 1e-13);
        // Against 1 rank: the partition changes the order of the force and deposit sums, 1 ulp
        // (1e-16) per step, which the bed's collisions amplify over the 400 steps: measured at
        // 2-4 ranks x 2.6e-16, v 1.9e-12, gas mass 0, bed dP 3.1e-13 (Zen 3 VM). The bound
        // 1e-10 leaves a factor 50 for another compiler's or library's round-off; a real
        // partition error (a lost force, a doubly counted deposit) is of order 1e-3 or more.
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
        CHECK(em < 1e-10);
        CHECK(ep < 1e-10);
    }
}
