#pragma once
// Run-time guards of the gas state (docs/stability.md). The fluid step's own limits are tested
// once at the start (GasSolver::check_time_step(), an InputError); during the run the state can
// still leave them: a release of gas from fast-reacting particles or a huge heat source makes the
// explicit energy step overshoot (T_f, and with it ρ_f = p_th M / (R T_f), negative or wild), and
// the velocities of a bubble or of such a release can pass the convective limit. Each check below
// is rank-local (this rank's owned cells) and returns the first problem as a message naming the
// cell (global index and centre), the values, the likely cause and the remedy, or "" when there is
// none; the caller agrees on it over the ranks (agree_failure, base/agreed_failure.hpp) before
// the next collective that would use the state (the pressure solve, the next fluid step).
#include "fluid/gas_state.hpp"
#include "grid/layout.hpp"

#include <string>

namespace pyrobed::fluid {

/// After the predictor (T_f^{n+1}, ρ_f^{n+1} set; thermal models only, else ""): T_f in
/// (0, 1e5) K and ρ_f > 0, both finite, in every owned cell. `at` ("at step N (t = ... s)") and
/// dt (gas.dt_s) go into the message.
std::string check_gas_thermo(const grid::Layout& layout, const GasState& s, double dt,
                             const std::string& at);

/// After the corrector (u^{n+1}): every owned cell's face velocities finite and its
/// convective number Σ_d max(|u_d|) Δt / Δx_d (the measure of GasSolver::check_time_step()) at
/// most cfl_error: above 1 the explicit convection of the next step is unstable.
std::string check_gas_velocity(const grid::Layout& layout, const GasState& s, double dt,
                               double cfl_error, const std::string& at);

} // namespace pyrobed::fluid
