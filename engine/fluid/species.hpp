#pragma once
// Gas species N2 / tar / gas of the thermal gas with tar cracking (PHYSICS.md §2 and §3.5;
// docs/fluid.md "Species and tar cracking"):
//
//   ∂(ε_f ρ_f Y_k)/∂t + ∇·(ε_f ρ_f u Y_k) = ∇·(ε_f ρ_f D(T) ∇Y_k) + S_k ∓ R_crack
//   R_crack = k4(T_f) ε_f ρ_f Y_tar  (tar → gas),  heat −ΔH4 R_crack to the gas energy
//   D(T) = D_ref (T/T_ref)^n,  Y_N2 = 1 − Y_tar − Y_gas
//
// (k = tar, gas; S_k: production by the particles, CouplingInputs::species_source). Split per
// fluid step (Lie):
//  1. crack(): at the start of the step, per cell the exact solution of dY_tar/dt = −k4 Y_tar
//     over Δt at T^n (k4 = chemistry::arrhenius_rate): d = Y_tar (1 − e^{−k4 Δt}),
//     Y_tar −= d, Y_gas += d (tar lost = gas gained, the same number); its heat
//     −ΔH4 (ε ρ)^n d / Δt (W/m³) joins the particles' Q_p in the step's energy equation.
//  2. transport(): after the pressure correction, with the face mass fluxes of the new
//     velocities F = ρ_face ε_face u^{n+1} A (the continuity equation's, which the pressure
//     solve made consistent with (ε ρ)^{n+1}), explicit, discretely conservative:
//       (ε ρ)^{n+1} V Y^{n+1} = (ε ρ)^n V Y' − Δt Σ_f F_f Y_f
//                               + Δt Σ_f ε_f ρ_f D_f (Y_nb − Y_c) A_f/Δx_f + Δt S V
//     Y_f: upwind or van Leer (convection.hpp) as the energy equation; on a domain face the
//     entering gas's composition at velocity inlets and mass-inlet patches, else the boundary
//     cell's. Diffusion ghosts: 2 Y_b − Y_c at inlets and patches, mirrored (no flux) at walls
//     and outlets. The new level's mass (ε ρ)^{n+1} V is the state's, so the tar and gas in the
//     domain, Σ (ε ρ) Y V, change by exactly the step's fluxes and sources (round-off, also
//     across steps); the N2 (derived) absorbs the continuity residual, i.e. the pressure
//     solver's tolerance.
// The energy corrector (gas_energy.hpp) transports the enthalpy with the same face values:
// transport() leaves, per face, c_p of the convected composition Σ_k Y_k,f c_p,k and the
// diffusive enthalpy flow Σ_k c_p,k J_k per kelvin (J_N2 = −J_tar − J_gas), and per cell c_p of
// Y^{n+1} and Σ_k S_k c_p,k (SpeciesEnthalpyFlows). crack() leaves the sensible-enthalpy change
// of the composition it changes, R (c_p,gas − c_p,tar)(T^n − T_ref): with it the energy step
// keeps the temperature form ε ρ c_p DT/Dt = −ΔH4 R (ΔH4 at the local T, not at T_ref).
// Mixture per cell (gas_mixture.hpp rules): M_mix for ρ = p_th M_mix/(R T), c_p and k in the
// energy equation, μ in the momentum equation's stress (edges: the mean of the four cells); Y of
// the step start after cracking (the transport step's Y enter the next step's density: a
// first-order lag, as every explicit splitting).
#include "fluid/gas_params.hpp"
#include "fluid/gas_state.hpp"
#include "grid/field.hpp"

#include <array>
#include <vector>

namespace pyrobed::fluid {

/// The species budget of one fluid step (global sums), per transported species k (0 tar,
/// 1 gas): masses in kg, flows in kg/s, positive into the gas.
struct SpeciesBudget {
    double dt = 0.0;                                           // s
    std::array<double, transported_species> mass_before{};     // Σ (ε ρ)^n Y^n V
    std::array<double, transported_species> mass_after{};      // Σ (ε ρ)^{n+1} Y^{n+1} V
    std::array<double, transported_species> change{};          // Σ cell by cell (after − before)
    std::array<double, transported_species> particle_source{}; // Σ S_k V
    std::array<double, transported_species> boundary_convection{}; // Σ domain faces F Y_b in
    std::array<double, transported_species> boundary_diffusion{}; // Σ domain faces ερD∂Y/∂n A
    double cracking = 0.0;      // tar converted to gas over the step / Δt, kg/s
    double cracking_heat = 0.0; // −ΔH4 cracking, W into the gas

    /// Total flow of species k into the gas, kg/s (cracking: − for tar, + for gas).
    double inflow(std::size_t k) const {
        return particle_source[k] + boundary_convection[k] + boundary_diffusion[k] +
               (k == 0 ? -cracking : cracking);
    }
    /// change − Δt inflow(k), kg (round-off).
    double residual(std::size_t k) const { return change[k] - dt * inflow(k); }
    /// Outflow of species k through the domain faces, kg/s (convection and diffusion).
    double outflow(std::size_t k) const {
        return -(boundary_convection[k] + boundary_diffusion[k]);
    }
};

/// What the step's transport leaves for the energy corrector (GasEnergy::correct).
struct SpeciesEnthalpyFlows {
    std::array<grid::Field, 3> face_heat_capacity;  // Σ_k Y_k,f c_p,k of the convected Y_f, J/kg/K
    std::array<grid::Field, 3> diffusion_heat_flow; // Σ_k c_p,k J_k along +d, W/K
    grid::Field heat_capacity;                      // c_p of Y^{n+1}, J/kg/K, owned cells
    grid::Field source_heat_capacity; // Σ_k S_k c_p,k of the particles' sources, W/m³/K, owned
};

/// c_p = (1 − Y_tar − Y_gas) c_p,N2 + Y_tar c_p,tar + Y_gas c_p,gas, J/kg/K.
inline double mixture_heat_capacity(const std::array<GasSpecies, 3>& t, double y_tar,
                                    double y_gas) {
    return (1.0 - y_tar - y_gas) * t[0].heat_capacity + y_tar * t[1].heat_capacity +
           y_gas * t[2].heat_capacity;
}

/// M_mix = 1 / (Y_tar/M_tar + Y_gas/M_gas + (1 − Y_tar − Y_gas)/M_N2), kg/kmol.
inline double mixture_molar_mass(const std::array<GasSpecies, 3>& t, double y_tar, double y_gas) {
    return 1.0 / ((1.0 - y_tar - y_gas) / t[0].molar_mass + y_tar / t[1].molar_mass +
                  y_gas / t[2].molar_mass);
}

class SpeciesTransport {
public:
    /// params.species must be set (the solver checked params).
    SpeciesTransport(const grid::Layout& layout, const GasParams& params,
                     const GasBoundaryConditions& bc);

    /// Adds Y_tar and Y_gas to s.scalars (0: pure N2), unless present. `previous` stays empty.
    void add_fields(GasState& s) const;
    /// The two mass-fraction fields of the state (InternalError if absent).
    static grid::Field& mass_fraction(GasState& s, std::size_t k);
    static const grid::Field& mass_fraction(const GasState& s, std::size_t k);

    /// Halo exchange of Y_tar, Y_gas, then the wall ghosts (2 Y_b − Y_c at inlets and
    /// patches, mirrored elsewhere). Collective.
    void complete_ghosts(GasState& s) const;

    /// Step 1: the tar cracking over dt at s.temperature with (ε ρ) of s.eps_f_prev,
    /// s.rho_f_prev; ghosts of Y complete on return; cracking_rate() and cracking_heat() of
    /// this step. Starts the step's budget. Collective.
    void crack(GasState& s, double dt);
    /// Per cell (stored entries, ghosts too): M_mix, c_p, k, μ of the state's Y (ghosts
    /// complete). Every predict() calls it (before: the carrier's values, pure N2).
    void update_mixture(const GasState& s);
    /// Step 2: the transport (see the header comment) with s.u (new level, boundary values
    /// set), (ε ρ)^{n+1} of s.eps_f, s.rho_f and (ε ρ)^n of s.eps_f_prev, s.rho_f_prev,
    /// T of s.temperature for D. source: CouplingInputs::species_source (null = 0). Ghosts of
    /// Y complete on return. Returns the step's budget (with crack()'s part). Collective.
    SpeciesBudget transport(GasState& s, const std::vector<grid::Field>* source, double dt);

    /// Σ ε_f ρ_f Y_k V, kg. Collective.
    double species_mass(const GasState& s, std::size_t k) const;

    /// The ideal-gas density p_th M/(R T), kg/m³.
    double density(double temperature, double molar_mass) const {
        return m_p_thermo * molar_mass / (universal_gas_constant * temperature);
    }
    /// M_mix of an entering gas with mass fractions (tar, gas).
    double molar_mass_of(const std::array<double, transported_species>& y) const {
        return mixture_molar_mass(m_params.table, y[0], y[1]);
    }
    const grid::Field& molar_mass() const { return m_molar_mass; }       // kg/kmol
    const grid::Field& heat_capacity() const { return m_heat_capacity; } // J/kg/K
    const grid::Field& conductivity() const { return m_conductivity; }   // W/m/K
    const grid::Field& viscosity() const { return m_viscosity; }         // Pa s
    /// The cracking rate of the last crack(), R = (ε ρ)^n d/Δt, kg/m³/s, owned cells.
    const grid::Field& cracking_rate() const { return m_cracking_rate; }
    /// Its heat −ΔH4 R, W/m³, owned cells; null without tar cracking.
    const grid::Field* cracking_heat() const { return m_cracking ? &m_cracking_heat : nullptr; }
    /// The sensible-enthalpy change of its composition change at T^n, R (c_p,gas − c_p,tar)
    /// (T^n − T_ref), W/m³, owned cells; null without tar cracking.
    const grid::Field* cracking_composition_heat() const {
        return m_cracking ? &m_composition_heat : nullptr;
    }
    /// The last transport()'s face c_p, diffusive enthalpy flows, new c_p and source c_p.
    const SpeciesEnthalpyFlows& enthalpy_flows() const { return m_enthalpy; }
    /// Σ ε_f ρ_f c_p(Y) (T − T_ref) V of the state, c_p from the state's Y, J. Collective.
    double enthalpy(const GasState& s) const;
    const SpeciesParams& params() const { return m_params; }
    bool cracking() const { return m_cracking.has_value(); }

private:
    /// The species condition of the domain face (d, side) next to (ghost) cell c: a Dirichlet
    /// composition (inlets, patches) or zero gradient.
    struct FaceCondition {
        bool dirichlet = false;
        std::array<double, transported_species> y{};
    };
    FaceCondition face_condition(int d, int side, const grid::Index3& c) const;

    grid::Layout m_layout;
    GasBoundaryConditions m_bc;
    std::vector<PatchFaces> m_patch_faces;
    SpeciesParams m_params;
    std::optional<chemistry::Arrhenius> m_cracking;
    ConvectionScheme m_scheme;
    double m_p_thermo;
    double m_t_ref; // GasParams::temperature, the energy equation's T_ref
    grid::Field m_molar_mass, m_heat_capacity, m_conductivity, m_viscosity, m_diffusivity;
    grid::Field m_cracking_rate, m_cracking_heat, m_composition_heat;
    SpeciesEnthalpyFlows m_enthalpy;
    std::array<grid::Field, transported_species> m_next;
    SpeciesBudget m_budget; // of the current step (crack() starts it)
};

} // namespace pyrobed::fluid
