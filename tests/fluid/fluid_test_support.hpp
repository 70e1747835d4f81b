#pragma once
// Shared set-up of the gas-phase tests: layouts with uneven cuts (grid/grid_test_support.hpp),
// boundary-condition builders and global reductions.
#include "fluid/gas_solver.hpp"
#include "grid/grid_test_support.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>

namespace pyrobed::fluid::test {

inline grid::GridGeometry box(Vec3 hi, grid::Index3 n) {
    grid::GridGeometry g;
    g.lo = {0.0, 0.0, 0.0};
    g.hi = hi;
    g.n = n;
    return g;
}

inline grid::Layout layout(const grid::GridGeometry& g, std::array<bool, 3> periodic, MPI_Comm comm,
                           std::array<int, 3> dims = {0, 0, 0}) {
    const auto dec = grid::test::uneven(g, periodic, comm, dims);
    return grid::Layout(g, dec, 2);
}

inline GasFaceBc wall() {
    return {GasBcType::no_slip_wall, 0.0, 0.0};
}
inline GasFaceBc periodic() {
    return {GasBcType::periodic, 0.0, 0.0};
}
inline GasFaceBc inlet(double u) {
    return {GasBcType::velocity_inlet, u, 0.0};
}
inline GasFaceBc outlet(double p) {
    return {GasBcType::pressure_outlet, 0.0, p};
}

inline GasBoundaryConditions all(GasFaceBc f) {
    GasBoundaryConditions bc;
    for (int d = 0; d < 3; ++d)
        for (int s : {-1, 1}) bc.at(d, s) = f;
    return bc;
}

inline double max_all(double v, MPI_Comm comm) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm);
    return v;
}

/// Air-like gas at 300 K (ρ = 1.138 kg/m³ with N2's molar mass), no gravity.
inline GasParams air(double dt) {
    GasParams p;
    p.viscosity = 1.8e-5;
    p.temperature = 300.0;
    p.gravity = {0.0, 0.0, 0.0};
    p.dt = dt;
    p.pressure.tolerance = 1e-12;
    p.pressure.max_iterations = 300;
    return p;
}

} // namespace pyrobed::fluid::test
