#include "fluid/gas_guard.hpp"

#include "grid/field.hpp"

#include <cmath>
#include <sstream>

namespace pyrobed::fluid {

namespace {

std::string describe_cell(const grid::GridGeometry& g, int i, int j, int k) {
    std::ostringstream os;
    os.precision(4);
    os << "cell (" << i << ", " << j << ", " << k << ") at (" << g.centre(0, i) << ", "
       << g.centre(1, j) << ", " << g.centre(2, k) << ") m";
    return os.str();
}

} // namespace

std::string check_gas_thermo(const grid::Layout& layout, const GasState& s, double dt,
                             const std::string& at) {
    if (!s.thermal()) return "";
    const auto& g = layout.geometry();
    std::string problem;
    grid::Field::for_each(s.rho_f.owned(), [&](int i, int j, int k) {
        if (!problem.empty()) return;
        const double T = s.temperature(i, j, k), rho = s.rho_f(i, j, k);
        // T_f in (0, 1e5) K, the range of the particles' guard; ρ_f > 0 (both false for NaN)
        if (T > 0.0 && T < 1e5 && rho > 0.0 && std::isfinite(rho)) return;
        std::ostringstream os;
        os.precision(4);
        os << "gas temperature " << T << " K and density " << rho << " kg/m3 in "
           << describe_cell(g, i, j, k) << " after the energy step" << at
           << ": not physical (T_f must be in (0, 1e5) K, rho_f > 0). Likely cause: a heat or "
              "mass source too large for the fluid step (the releases of fast-reacting "
              "particles, a huge reaction or convection heat in few cells) or an unstable "
              "fluid step; remedy: reduce gas.dt_s (now "
           << dt << " s), e.g. to " << dt / 10 << " s, or check the source's inputs";
        problem = os.str();
    });
    return problem;
}

std::string check_gas_velocity(const grid::Layout& layout, const GasState& s, double dt,
                               double cfl_error, const std::string& at) {
    const auto& g = layout.geometry();
    const double h[3] = {g.spacing(0), g.spacing(1), g.spacing(2)};
    // the cell with the largest convective number (NaN counts as the worst)
    double worst = -1.0, worst_u = 0.0, worst_rate = 0.0;
    grid::Index3 at_cell{0, 0, 0};
    grid::Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        const grid::Index3 c{i, j, k};
        double rate = 0.0, umax = 0.0; // Σ_d max|u_d| / Δx_d (1/s), the largest face speed
        for (int d = 0; d < 3; ++d) {
            const grid::Field& u = s.u[grid::axis_index(d)];
            const double a = std::max(std::abs(u(c)), std::abs(u(grid::shifted(c, d, 1))));
            rate += a / h[d];
            umax = std::max(umax, a);
        }
        const double cfl = rate * dt;
        if (cfl > worst || (std::isnan(cfl) && !std::isnan(worst))) {
            worst = cfl, worst_u = umax, worst_rate = rate, at_cell = c;
        }
    });
    if (worst <= cfl_error) return ""; // false for NaN: a non-finite velocity stops too
    std::ostringstream os;
    os.precision(4);
    if (!std::isfinite(worst)) {
        os << "non-finite gas velocity in " << describe_cell(g, at_cell[0], at_cell[1], at_cell[2])
           << at
           << ". Likely cause: an unstable fluid step (convective or viscous limit) or a source "
              "of momentum, mass or heat that is not finite; remedy: reduce gas.dt_s (now "
           << dt << " s) and check the sources";
        return os.str();
    }
    os << "gas velocity " << worst_u << " m/s in "
       << describe_cell(g, at_cell[0], at_cell[1], at_cell[2]) << at
       << ": convective number sum_d |u_d| dt/dx_d = " << worst << " with gas.dt_s = " << dt
       << " s, above " << cfl_error
       << ", where the explicit convection is unstable. Likely cause: a burst of gas (released "
          "by fast-reacting particles, or a heat source) or a bubble faster than the fluid step "
          "resolves; remedy: reduce gas.dt_s to at most "
       << (std::isfinite(worst_rate) && worst_rate > 0 ? 0.5 / worst_rate : 0.0)
       << " s (convective number 0.5 in this cell)";
    return os.str();
}

} // namespace pyrobed::fluid
