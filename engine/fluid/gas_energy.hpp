#pragma once
// The gas energy equation of the thermal model (PHYSICS.md §2; docs/fluid.md "Energy"):
//
//   ε_f ρ_f c_p (∂T/∂t + u·∇T) = ∇·(ε_f k_f ∇T) + Q_p,   ρ_f = p_th M/(R T)
//
// (Q_p: heat from the particles, W/m³), solved for θ = T − T_ref (T_ref = GasParams::temperature,
// the initial temperature; the offset keeps the round-off relative to the temperature
// differences) in the conservative form of the enthalpy E = ε_f ρ_f c_p θ V, twice per step:
//
// 1. predict(), before the momentum predictor, with the face mass fluxes the previous step's
//    continuity carried, F_f = ½(ρ_L+ρ_R)^n ½(ε_L+ε_R)^n u^n A_f (kg/s, outward):
//      m̂ c_p θ* = m^n V c_p θ^n − Δt Σ_f F_f c_p θ_f + Δt [Σ_f ε k (θ_nb − θ_c) A_f/Δx_f + Q V]
//      m̂ = m^n V − Δt Σ_f F_f,   m^n = (ε_f ρ_f)^n
//    T* only gives the density ρ^{n+1} = p_th M/(R T*) of the pressure equation.
// 2. correct(), after the pressure correction (and the species transport), with the fluxes of
//    the new velocities F^{n+1} (which the pressure solve made consistent with (ε ρ)^{n+1}) and
//    the state's new mass m^{n+1} = (ε_f ρ_f)^{n+1} V:
//      m^{n+1} c_p^{n+1} θ^{n+1} = m^n V c_p θ^n − Δt Σ_f F_f c_p,f θ_f
//          + Δt [Σ_f ε k (θ_nb − θ_c) A_f/Δx_f + Σ_f θ̄_f H_f + (Q_p + Q_r) V] + Δt C_S V θ^{n+1}
//    θ^n at the faces (explicit); c_p,f: the convected composition's Σ_k Y_k,f c_p,k (species,
//    the species transport's own face values) or the carrier's; H_f = Σ_k c_p,k J_k the species
//    diffusion's enthalpy per kelvin at the face mean θ̄_f; Q_r the tar cracking's heat and the
//    sensible change of its composition; C_S = Σ_k S_k c_p,k (without species R_f c_p): the
//    released gas enters at the cell's new temperature (its enthalpy relative to the particle
//    is in Q_p). T^{n+1} is the state's temperature.
// The corrector's enthalpy after the step is the state's, Σ (ε ρ)^{n+1} c_p(Y^{n+1}) θ^{n+1} V,
// and the next step starts from it, so the gas enthalpy changes by exactly the heat of the
// steps, also across steps (round-off). The price: ρ^{n+1} is that of T*, not of T^{n+1} (an
// equation-of-state lag of T^{n+1} − T*, which the next step's density takes up; it does not
// accumulate), as M_mix lags by the step's composition change. A uniform θ stays uniform to the
// continuity residual of the pressure solve (its tolerance), which the corrector's mass carries.
// θ_f: the upwind or van Leer value of the momentum equation's schemes (convection.hpp); on a
// domain face the entering gas's temperature at velocity inlets and mass-inlet patches, else
// the boundary cell's (outlets either way). Conduction through the ghost cells: mirrored (zero
// flux) at adiabatic walls and outlets, 2 T_b − T_c (Dirichlet at the face) at fixed walls,
// velocity inlets and patches. Summed over the cells, the interior fluxes cancel (each is
// computed by both cells with the same arithmetic), so per step, to round-off,
//   H^{n+1} − H^n = Δt (Σ (Q_p + Q_r) V + boundary convection + boundary conduction
//                       + boundary species-diffusion enthalpy + Σ C_S V θ^{n+1}).
// In a closed box the fixed p_th makes the pressure equation incompatible (the gas would need
// to expand): the EOS mass then changes with T while the enthalpy is conserved, so T absorbs
// the difference; the reactor has an outlet.
#include "fluid/gas_mixture.hpp"
#include "fluid/gas_params.hpp"
#include "fluid/gas_state.hpp"
#include "grid/field.hpp"

#include <array>
#include <vector>

namespace pyrobed::fluid {

/// The heat budget of one energy step (global sums over the domain). Heat flows in W,
/// enthalpies in J relative to T_ref, positive into the gas.
struct GasHeatBudget {
    double dt = 0.0;                  // s
    double heat_source = 0.0;         // Σ Q_p V, W (heat from the particles)
    double boundary_convection = 0.0; // Σ over domain faces of F c_p,f (T_b − T_ref) into the gas
    double boundary_conduction = 0.0;  // Σ over domain faces of ε k ∂T/∂n A into the gas
    double boundary_diffusion = 0.0;   // Σ over domain faces of θ̄ Σ_k c_p,k J_k into the gas
    double mass_source_enthalpy = 0.0; // Σ C_S V (T^{n+1} − T_ref), W
    double enthalpy_before = 0.0;      // Σ (ε ρ)^n c_p(Y^n) (T^n − T_ref) V, J (the state's)
    double enthalpy_after = 0.0;       // Σ (ε ρ)^{n+1} c_p(Y^{n+1}) (T^{n+1} − T_ref) V, J
    double enthalpy_change = 0.0;      // Σ (after − before), cell by cell, J
    double reaction_heat = 0.0;        // Σ −ΔH4 R_crack V, W (tar cracking in the gas)
    double composition_heat = 0.0;     // Σ R_crack (c_p,gas − c_p,tar)(T^n − T_ref) V, W

    /// Total heat flow into the gas, W.
    double heat_in() const {
        return heat_source + boundary_convection + boundary_conduction + boundary_diffusion +
               mass_source_enthalpy + reaction_heat + composition_heat;
    }
    /// enthalpy_change − Δt heat_in(), J (round-off).
    double residual() const { return enthalpy_change - dt * heat_in(); }
};

/// Per-cell mixture and the gas-phase reaction heat (species, species.hpp) for predict(); null
/// members: the constant c_p, k of the carrier and no reaction heat.
struct MixtureFields {
    const grid::Field* heat_capacity = nullptr; // c_p, J/kg/K, cells (stored entries)
    const grid::Field* conductivity = nullptr;  // k, W/m/K, cells (stored entries)
    const grid::Field* reaction_heat = nullptr; // W/m³, cells (owned), added to Q_p
};

/// What correct() takes of the species (species.hpp): the mixture of predict() (c_p, k of the
/// step start, the reaction heat), the sensible change of the cracked composition and the
/// transport's enthalpy flows. Null: the carrier alone.
struct SpeciesEnthalpy {
    MixtureFields start;                                             // as given to predict()
    const grid::Field* composition_heat = nullptr;                   // W/m³, owned cells
    const std::array<grid::Field, 3>* face_heat_capacity = nullptr;  // J/kg/K, faces
    const std::array<grid::Field, 3>* diffusion_heat_flow = nullptr; // W/K along +d, faces
    const grid::Field* heat_capacity = nullptr;                      // c_p of Y^{n+1}, owned cells
    const grid::Field* source_heat_capacity = nullptr; // Σ_k S_k c_p,k, W/m³/K, owned cells
};

class GasEnergy {
public:
    /// The mixture (today N2 with GasParams' c_p and k, Y = 1) is evaluated once here.
    GasEnergy(const grid::Layout& layout, const GasParams& params, const GasBoundaryConditions& bc);

    /// Halo exchange of T, then the wall ghosts (mirror at adiabatic walls and outlets,
    /// 2 T_b − T_c at fixed walls, velocity inlets and mass-inlet patches). Collective.
    void complete_ghosts(grid::Field& temperature) const;

    /// Step 1: T* from s.temperature (T^n, owned and ghosts complete) with the fluxes of s.u
    /// and (ε_f ρ_f) of s.eps_f_prev, s.rho_f_prev; s.temperature = T* (ghosts complete) on
    /// return, T^n and m^n c_p θ^n kept for correct(). heat_source Q_p (W/m³): cell field,
    /// owned entries read, null = 0 (the released mass enters at the new temperature: no term
    /// in T*). Collective (halo exchange).
    void predict(GasState& s, const grid::Field* heat_source, double dt,
                 const MixtureFields& mixture = {});
    /// Step 2: T^{n+1} from the kept T^n with the fluxes of s.u (new level) and (ε_f ρ_f)^{n+1}
    /// of s.eps_f, s.rho_f into s.temperature (ghosts complete); the same heat_source as
    /// predict(), mass_source R_f (kg/m³/s, cells, null = 0). Returns the step's budget.
    /// Collective.
    GasHeatBudget correct(GasState& s, const grid::Field* heat_source,
                          const grid::Field* mass_source, double dt,
                          const SpeciesEnthalpy& species = {});

    /// Σ ε_f ρ_f c_p (T − T_ref) V of the state with the carrier's c_p, J (species:
    /// SpeciesTransport::enthalpy). Collective.
    double enthalpy(const GasState& s) const;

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

    /// The face sums of one cell of a step: fluxes with (ρ, ε) and u of s, θ of `T` (with
    /// ghosts), face c_p and species-diffusion enthalpy of `species` (null: the mean of the
    /// cells' c_p of `mixture`, or the carrier's).
    struct CellFlows {
        double mass_out = 0.0; // Σ_f F_f outward, kg/s
        double conv_out = 0.0; // Σ_f F_f c_p,f θ_f outward, W
        double cond_in = 0.0;  // conduction into the cell, W
        double diff_in = 0.0;  // species-diffusion enthalpy into the cell, W
        double boundary_conv = 0.0, boundary_cond = 0.0, boundary_diff = 0.0; // into the gas
    };
    /// fn(flat cell offset, CellFlows) for every owned cell, in storage order.
    template <class CellFn>
    void sweep(const GasState& s, const grid::Field& rho, const grid::Field& eps,
               const grid::Field& T, const MixtureFields& mixture, const SpeciesEnthalpy* species,
               CellFn&& fn) const;

    grid::Layout m_layout;
    GasBoundaryConditions m_bc;
    std::vector<PatchFaces> m_patch_faces;
    ConvectionScheme m_scheme;
    MixtureProperties m_mixture;
    double m_p_thermo;
    double m_t_ref;
    grid::Field m_start;          // T^n (ghosts complete) from predict() to correct()
    grid::Field m_start_enthalpy; // m^n V c_p θ^n per cell of predict(), J (owned)
};

} // namespace pyrobed::fluid
