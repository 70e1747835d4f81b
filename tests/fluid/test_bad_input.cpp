// Bad input: missing and contradictory boundary conditions, periodic mismatch, patches off a
// wall (outside it, over no face centre, overlapping, ṁ <= 0), and a time step beyond the CFL
// limit, each with a message naming face and remedy.
#include "fluid_test_support.hpp"

#include "base/error.hpp"

#include <catch2/catch.hpp>

using namespace pyrobed;
using namespace pyrobed::fluid;
using Catch::Matchers::Contains;

TEST_CASE("bad gas boundary conditions are rejected with clear messages", "[unit][bad_input]") {
    const auto geom = test::box({0.01, 0.01, 0.02}, {4, 4, 8});
    const GasParams prm = test::air(1e-5);
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(0, -1) = bc.at(0, +1) = test::periodic();
    bc.at(2, -1) = test::inlet(0.3);
    bc.at(2, +1) = test::outlet(101325.0);
    REQUIRE_NOTHROW(validate(prm, bc, geom, {true, false, false}));

    GasBoundaryConditions missing = bc;
    missing.at(2, +1) = GasFaceBc{};
    CHECK_THROWS_WITH(validate(prm, missing, geom, {true, false, false}),
                      Contains("missing on face z-hi") &&
                          Contains("allowed: velocity_inlet, pressure_outlet, no_slip_wall"));

    GasBoundaryConditions one_sided = bc;
    one_sided.at(0, +1) = test::wall();
    CHECK_THROWS_WITH(validate(prm, one_sided, geom, {true, false, false}),
                      Contains("face x-lo is periodic but face x-hi is no_slip_wall"));

    CHECK_THROWS_WITH(validate(prm, bc, geom, {false, false, false}),
                      Contains("the grid is not periodic along x"));
    CHECK_THROWS_WITH(validate(prm, bc, geom, {true, true, false}),
                      Contains("the grid is periodic along y but face y-lo is no_slip_wall"));

    GasBoundaryConditions patch = bc;
    patch.mass_inlets.push_back({2, +1, {0.0, 0.0}, {0.005, 0.005}, 0.1});
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("on face z-hi: the face is pressure_outlet"));
    patch.mass_inlets[0] = {1, -1, {0.0, 0.0}, {0.005, 0.03}, 0.1};
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("the rectangle along z [0, 0.03] m must be non-empty and inside"));
    patch.mass_inlets[0] = {1, -1, {0.0, 0.0}, {0.005, 0.02}, 0.0};
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("on face y-lo: mass flow 0 kg/s must be positive and finite "
                               "(allowed (0, inf) kg/s)"));
    patch.mass_inlets[0].mass_flow = -1e-6;
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("mass flow -1e-06 kg/s must be positive"));
    patch.mass_inlets[0] = {1, -1, {0.0026, 0.0}, {0.0036, 0.02}, 1e-6}; // between centres
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("on face y-lo: the rectangle x [0.0026, 0.0036] m, z [0, 0.02] m "
                               "contains no face centre (centres at x = 0.00125 + 0.0025 i, z = "
                               "0.00125 + 0.0025 j)"));
    patch.mass_inlets[0] = {1, -1, {0.0, 0.0}, {0.005, 0.02}, 1e-6};
    patch.mass_inlets.push_back({1, -1, {0.004, 0.01}, {0.01, 0.02}, 1e-6});
    CHECK_THROWS_WITH(validate(prm, patch, geom, {true, false, false}),
                      Contains("gas mass-inlet patch 1 overlaps patch 0 on face y-lo"));
    patch.mass_inlets.pop_back();
    CHECK_NOTHROW(validate(prm, patch, geom, {true, false, false}));

    GasParams bad = prm;
    bad.viscosity = 0.0;
    CHECK_THROWS_AS(validate(bad, bc, geom, {true, false, false}), InputError);
}

TEST_CASE("a time step beyond the CFL limit is reported", "[unit][bad_input][mpi]") {
    const auto geom = test::box({0.004, 0.004, 0.012}, {4, 4, 12});
    const auto L =
        test::layout(geom, {true, true, false}, MPI_COMM_WORLD, {1, 1, grid::test::world_size()});
    GasBoundaryConditions bc = test::all(test::periodic());
    bc.at(2, -1) = test::inlet(1.0);
    bc.at(2, +1) = test::outlet(101325.0);
    GasSolver solver(L, test::air(1e-3), bc);            // 1 m/s over 1 mm cells: CFL 1 at ε = 1
    const GasState s = solver.make_state(0.5, 101325.0); // inlet u = U/ε = 2 m/s
    const TimeStepCheck c = solver.check_time_step(s);
    CHECK(c.cfl == Approx(2.0));
    CHECK_FALSE(c.ok());
    const std::string msg = describe_time_step(c);
    CHECK_THAT(msg, Contains("exceeds the convective (CFL) limit") &&
                        Contains("reduce the fluid time step to at most 0.00025 s"));
    GasSolver ok(L, test::air(1e-5), bc);
    CHECK(ok.check_time_step(ok.make_state(0.5, 101325.0)).ok());
    CHECK_THAT(describe_time_step(ok.check_time_step(ok.make_state(0.5, 101325.0))),
               Contains("within the limits"));
}

TEST_CASE("bad thermal gas input is rejected with clear messages", "[unit][bad_input][energy]") {
    const auto geom = test::box({0.01, 0.01, 0.02}, {4, 4, 8});
    GasParams prm = test::air(1e-5);
    prm.model = GasModel::thermal;
    prm.heat_capacity = 1121.0;
    prm.conductivity = 0.0565;
    GasBoundaryConditions bc = test::all(test::wall());
    bc.at(2, -1) = test::inlet(0.3);
    bc.at(2, -1).temperature = 773.0;
    bc.at(2, +1) = test::outlet(101325.0);
    REQUIRE_NOTHROW(validate(prm, bc, geom, {false, false, false}));

    GasParams no_cp = prm;
    no_cp.heat_capacity = 0.0;
    CHECK_THROWS_WITH(validate(no_cp, bc, geom, {false, false, false}),
                      Contains("heat capacity c_p = 0 J/kg/K must be positive and finite"));
    GasParams negative_k = prm;
    negative_k.conductivity = -0.1;
    CHECK_THROWS_WITH(validate(negative_k, bc, geom, {false, false, false}),
                      Contains("conductivity k = -0.1 W/m/K must be finite and >= 0 (allowed "
                               "[0, inf) W/m/K)"));
    GasBoundaryConditions cold_inlet = bc;
    cold_inlet.at(2, -1).temperature = 0.0;
    CHECK_THROWS_WITH(validate(prm, cold_inlet, geom, {false, false, false}),
                      Contains("gas velocity inlet z-lo: temperature 0 K must be positive"));
    GasBoundaryConditions wall = bc;
    wall.at(0, -1).thermal = WallThermal::fixed;
    CHECK_THROWS_WITH(validate(prm, wall, geom, {false, false, false}),
                      Contains("gas wall x-lo (fixed): temperature 0 K must be positive"));
    CHECK_THROWS_WITH(validate(test::air(1e-5), wall, geom, {false, false, false}),
                      Contains("face x-lo: a fixed-temperature wall needs the thermal gas model"));
    GasBoundaryConditions patch = bc;
    patch.mass_inlets.push_back({0, -1, {0.0, 0.0}, {0.005, 0.01}, 1e-6}); // no temperature
    CHECK_THROWS_WITH(validate(prm, patch, geom, {false, false, false}),
                      Contains("gas mass-inlet patch 0 on face x-lo: temperature 0 K must be "
                               "positive and finite"));
}
