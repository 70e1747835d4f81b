#pragma once
// The gas-phase state on the staggered grid (docs/fluid.md): cell-centred ε_f, ρ_f, p and the
// previous-step ε_f, ρ_f (for ∂(ε_f ρ_f)/∂t), face-centred velocity components (u_d on the
// faces normal to d). The caller writes the new ε_f (deposited by DPVM) into eps_f before each
// GasSolver::step(); the step rolls eps_f into eps_f_prev at its end.
//
// The thermal model (GasModel::thermal) adds the cell field `temperature` (T_f, K); the
// isothermal state leaves it empty (size 0) and its named fields are those of before.
// `scalars` holds transported cell fields by name: the species mass fractions Y_tar, Y_gas
// (GasParams::species; fluid/species.hpp); a state without species has none.
#include "grid/field.hpp"

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace pyrobed::fluid {

/// A transported cell scalar (the species mass fractions).
struct GasScalar {
    std::string name;     // "Y_tar", "Y_gas"
    grid::Field value;    // cell field
    grid::Field previous; // spare (species: empty; not checkpointed nor moved)
};

struct GasState {
    grid::Field eps_f;      // gas volume fraction at the new level (set by the caller), cell
    grid::Field eps_f_prev; // gas volume fraction at the previous fluid step, cell
    grid::Field rho_f;      // gas density, kg/m³, cell (ideal gas, uniform while T is constant)
    grid::Field rho_f_prev; // density at the previous step, cell
    grid::Field p;          // pressure, Pa, cell (the model-A pressure; outlet value = given)
    std::array<grid::Field, 3> u;   // gas velocity, m/s, u[d] on the faces normal to d
    grid::Field temperature;        // T_f, K, cell; thermal model only (else empty)
    std::vector<GasScalar> scalars; // species mass fractions (empty without species)
    // the face coefficients of the pressure equation the pressure preconditioner was last set
    // up from (PressureSolverParams::preconditioner_every > 1): a restart or a move to new
    // blocks rebuilds the same preconditioner from them, so runs continue bit for bit
    std::array<grid::Field, 3> preconditioner_a;
    double time = 0.0;
    long long step = 0;

    bool thermal() const { return temperature.size() > 0; }
};

/// Every field of the state with its checkpoint name, in one fixed order: checkpoints and the
/// moves between layouts iterate this list. "temperature" follows the isothermal fields only
/// when the state has one (thermal model), then the scalars' values by name (species: Y_tar,
/// Y_gas; their `previous` is not part of the state).
std::vector<std::pair<std::string, grid::Field*>> named_fields(GasState& s);
std::vector<std::pair<std::string, const grid::Field*>> named_fields(const GasState& s);

/// A state on `layout`: ε_f = eps_f (both levels), ρ_f = density, p = pressure, u = 0.
GasState make_gas_state(const grid::Layout& layout, double density, double eps_f = 1.0,
                        double pressure = 0.0);

} // namespace pyrobed::fluid
