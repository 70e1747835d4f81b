#pragma once
// The gas energy equation of the thermal model (PHYSICS.md §2; docs/fluid.md "Energy"):
//
//   ε_f ρ_f c_p (∂T/∂t + u·∇T) = ∇·(ε_f k_f ∇T) + Q_p
//
// (Q_p: heat from the particles, W/m³). Explicit, in the discretely conservative form with the
// face mass fluxes of the continuity equation, F_f = (ρ_f ε_f)^n_face u^n A_f (the fluxes the
// previous step's continuity carried, kg/s), for θ = T − T_ref (T_ref = GasParams::temperature,
// the initial temperature; the offset only keeps the round-off relative to the temperature
// differences, the scheme is the same for any T_ref):
//
//   m̂ c_p θ^{n+1} = m^n V c_p θ^n − Δt Σ_f F_f c_p θ_f + Δt [Σ_f ε_face k (θ_nb − θ_c) A_f/Δx_f
//                   + Q_p V],
//   m̂ = m^n V − Δt Σ_f F_f,   m^n = (ε_f ρ_f)^n,   m̃ = m̂ + Δt R_f V
//
// (Σ_f over the cell's faces, F_f outward). θ_f: the upwind or van Leer value of the momentum
// equation's schemes (convection.hpp); on a domain face the entering gas's temperature at
// velocity inlets and mass-inlet patches, else the boundary cell's (outlets either way). Mass
// released by the particles (R_f) enters at the cell's new temperature: m̃ θ^{n+1} = m̂ θ^{n+1}
// + Δt R_f V θ^{n+1} (the enthalpy relative to the particles is the source's business, in Q_p).
// Conduction through the ghost cells: mirrored (zero flux) at adiabatic walls and outlets,
// 2 T_b − T_c (Dirichlet at the face) at fixed walls, velocity inlets and patches.
// Summed over the cells, the interior fluxes cancel (each is computed by both cells with the
// same arithmetic), so per step, to round-off,
//   Σ m̃ c_p θ^{n+1} − Σ m^n V c_p θ^n = Δt (Σ Q_p V + boundary convection + boundary conduction
//                                        + Σ R_f V c_p θ^{n+1}).
// The gas enthalpy of that statement is the transported one, H = Σ m c_p (T − T_ref): with
// ρ = p_th M/(R T) at a fixed p_th, ρ T is constant and Σ ε ρ c_p T of the EOS density could
// not change in a closed box (docs/fluid.md).
#include "fluid/gas_mixture.hpp"
#include "fluid/gas_params.hpp"
#include "fluid/gas_state.hpp"
#include "grid/field.hpp"

#include <vector>

namespace pyrobed::fluid {

/// The heat budget of one energy step (global sums over the domain). Heat flows in W,
/// enthalpies in J relative to T_ref, positive into the gas.
struct GasHeatBudget {
    double dt = 0.0;                   // s
    double heat_source = 0.0;          // Σ Q_p V, W (heat from the particles)
    double boundary_convection = 0.0;  // Σ over domain faces of F c_p (T_b − T_ref) into the gas
    double boundary_conduction = 0.0;  // Σ over domain faces of ε k ∂T/∂n A into the gas
    double mass_source_enthalpy = 0.0; // Σ R_f V c_p (T^{n+1} − T_ref), W
    double enthalpy_before = 0.0;      // Σ m^n V c_p (T^n − T_ref), J
    double enthalpy_after = 0.0;       // Σ m̃ c_p (T^{n+1} − T_ref), J
    double enthalpy_change = 0.0;      // Σ (m̃ c_p θ^{n+1} − m^n V c_p θ^n), cell by cell, J
    double reaction_heat = 0.0;        // Σ −ΔH4 R_crack V, W (tar cracking in the gas)

    /// Total heat flow into the gas, W.
    double heat_in() const {
        return heat_source + boundary_convection + boundary_conduction + mass_source_enthalpy +
               reaction_heat;
    }
    /// enthalpy_change − Δt heat_in(), J (round-off).
    double residual() const { return enthalpy_change - dt * heat_in(); }
};

/// Per-cell mixture and the gas-phase reaction heat (species, species.hpp); null members: the
/// constant c_p, k of the carrier and no reaction heat.
struct MixtureFields {
    const grid::Field* heat_capacity = nullptr; // c_p, J/kg/K, cells (stored entries)
    const grid::Field* conductivity = nullptr;  // k, W/m/K, cells (stored entries)
    const grid::Field* reaction_heat = nullptr; // W/m³, cells (owned), added to Q_p
};

class GasEnergy {
public:
    /// The mixture (today N2 with GasParams' c_p and k, Y = 1) is evaluated once here.
    GasEnergy(const grid::Layout& layout, const GasParams& params, const GasBoundaryConditions& bc);

    /// Halo exchange of T, then the wall ghosts (mirror at adiabatic walls and outlets,
    /// 2 T_b − T_c at fixed walls, velocity inlets and mass-inlet patches). Collective.
    void complete_ghosts(grid::Field& temperature) const;

    /// One explicit step of the energy equation: s.temperature (owned and ghosts complete)
    /// from T^n to T^{n+1} with the fluxes of s.u and (ε_f ρ_f) of s.eps_f_prev, s.rho_f_prev,
    /// ghosts complete on return. heat_source Q_p (W/m³) and mass_source R_f (kg/m³/s): cell
    /// fields, owned entries read, null = 0. Collective (the budget's sums).
    /// mixture: species (per-cell c_p, face k = mean of the two cells, the reaction heat).
    GasHeatBudget advance(GasState& s, const grid::Field* heat_source,
                          const grid::Field* mass_source, double dt,
                          const MixtureFields& mixture = {});

    /// Σ ε_f ρ_f c_p (T − T_ref) V of the state, J (c_p per cell when given). Collective.
    double enthalpy(const GasState& s, const grid::Field* heat_capacity = nullptr) const;

    /// The ideal-gas density at temperature T, p_thermo M_mix / (R T), kg/m³.
    double density(double temperature) const {
        return m_p_thermo * m_mixture.molar_mass / (universal_gas_constant * temperature);
    }
    const MixtureProperties& mixture() const { return m_mixture; }
    double reference_temperature() const { return m_t_ref; }

private:
    /// The thermal condition on the domain face (d, side) next to the cell (or ghost cell) c:
    /// a Dirichlet value (fixed wall, inlet, patch) or zero gradient; whether gas entering
    /// there has a prescribed temperature (inlets, patches).
    struct FaceCondition {
        bool dirichlet = false;
        bool prescribed_inflow = false;
        double temperature = 0.0; // K
    };
    FaceCondition face_condition(int d, int side, const grid::Index3& c) const;

    grid::Layout m_layout;
    GasBoundaryConditions m_bc;
    std::vector<PatchFaces> m_patch_faces;
    ConvectionScheme m_scheme;
    MixtureProperties m_mixture;
    double m_p_thermo;
    double m_t_ref;
    grid::Field m_next; // T^{n+1} while the step reads T^n
};

} // namespace pyrobed::fluid
