#pragma once
// The non-reacting volume-averaged gas phase (PHYSICS.md §2, "model A"), isothermal or, with
// GasModel::thermal, with the energy equation of gas_energy.hpp (ρ_f = p_th M/(R T_f) per cell):
//
//   ∂(ε_f ρ_f)/∂t + ∇·(ε_f ρ_f u) = R_f
//   ∂(ε_f ρ_f u)/∂t + ∇·(ε_f ρ_f u u) = −ε_f ∇p − F_fp + ε_f ρ_f g + ∇·(ε_f τ)
//   F_fp = K u − S   (K = Σ V_p β/ε_s W / V_cell, S = Σ K_p v_p W / V_cell, given per face)
//
// on the MAC grid of grid/ with one fractional step per call (docs/fluid.md has the
// derivation):
//   predictor   m u* = m u^n + Δt [−C(u^n) + D(u^n) + m g + S] − Δt K u*,   m = (ε_f ρ_f)^{n+1}
//               C: convection in non-conservative flux form, first-order upwind or van Leer
//               TVD; D: the full viscous stress ∇·(ε_f μ (∇u + ∇uᵀ − ⅔ ∇·u I)), explicit
//   pressure    ∇·(a ∇p) = ∇·(ρ_f ε_f u*) + [(ε_f ρ_f)^{n+1} − (ε_f ρ_f)^n]/Δt − R_f,
//               a = ρ_f ε_f² Δt / (ε_f ρ_f + Δt K)   on the faces
//   correction  u^{n+1} = u* − Δt ε_f / (ε_f ρ_f + Δt K) ∇p
// Thermal model: the energy predictor comes first, with the fluxes of u^n, giving T* and
// ρ^{n+1} = p_th M/(R T*); the predictor then uses m = (ε_f ρ_f)^{n+1} and the pressure
// equation the density change; after the correction the energy corrector gives T^{n+1} with
// the new fluxes and (ε_f ρ_f)^{n+1}, so the gas enthalpy is conserved across steps. p is the full
// (non-incremental) pressure; its previous value is the PCG initial guess. The solve works on p -
// p_ref (p_ref: the first pressure outlet's value, else 0), so that the relative PCG tolerance
// measures the flow, not the atmospheric offset. Every face and cell loop runs over owned entries,
// followed by grid::exchange and the boundary conditions in the wall ghosts, so results do not
// depend on the rank count beyond the pressure-solver tolerance. Species (GasParams::species,
// species.hpp): the tar cracking before the energy step (its heat joins Q_p), the mixture M_mix,
// c_p, k per cell for the density and the energy equation, and the transport of Y_tar, Y_gas after
// the correction with the new fluxes, before the energy corrector, which convects the enthalpy with
// the transport's face compositions.
#include "fluid/gas_energy.hpp"
#include "fluid/gas_params.hpp"
#include "fluid/gas_state.hpp"
#include "fluid/pressure_solver.hpp"
#include "fluid/species.hpp"
#include "grid/field.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::fluid {

/// The interphase terms the particles give the gas for one fluid step (sub-step averaged).
/// Null pointers mean zero. Face fields: only the owned faces are read.
struct CouplingInputs {
    const std::array<grid::Field, 3>* drag_coefficient = nullptr; // K, kg/m³/s, faces
    const std::array<grid::Field, 3>* drag_source = nullptr;      // S = Σ K v_p, N/m³, faces
    const grid::Field* mass_source = nullptr; // R_f, kg/m³/s, cells: gas released by the
                                              // particles (continuity; energy at T^{n+1})
    const grid::Field* heat_source = nullptr; // Q_p, W/m³, cells: heat from the particles
                                              // (thermal model; owned cells read)
    /// Production of the transported species by the particles (pyrolysis tar and gas),
    /// kg/m³/s, cells, one field per transported species in the order of the gas's species
    /// table after the carrier (N2): [0] tar, [1] gas. Null = 0. Their sum is part of
    /// mass_source (the caller sets both; R_f = Σ_k R_k).
    const std::vector<grid::Field>* species_source = nullptr;
};

struct GasStepReport {
    PressureSolveResult pressure;     // iterations, residuals, rhs_mean_removed (kg/m³/s)
    double continuity_residual = 0.0; // max over cells |∂(ερ)/∂t + ∇·(ερu) − R| Δt/(ερ)
    double net_outflow = 0.0;         // kg/s leaving through the domain faces (inlets < 0)
    GasHeatBudget heat;               // thermal model: the energy step's budget (else zeros)
    SpeciesBudget species;            // species: the tar and gas budget (else zeros)
};

/// Time-step limits from the state. Ratios > 1 exceed the limit.
struct TimeStepCheck {
    double dt = 0.0;
    double cfl = 0.0;            // max over cells Σ_d |u_d| Δt/Δx_d (faces of the cell, max)
    double cfl_max = 0.0;        // the limit (GasParams::cfl_max)
    double cfl_ratio = 0.0;      // cfl / cfl_max
    double dt_convective = 0.0;  // Δt at which cfl = cfl_max (inf for a quiescent gas)
    double viscous_number = 0.0; // 2 ν_max Δt Σ_d 1/Δx_d²  (explicit diffusion limit 1)
    double dt_viscous = 0.0;     // Δt at which viscous_number = 1
    bool thermal = false;        // thermal model: the next two are set
    double thermal_number = 0.0; // 2 α_max Δt Σ_d 1/Δx_d², α = k/(ρ_min c_p) (limit 1);
                                 // species: α = max(α, D(T_max)) (species diffusion)
    double dt_thermal = 0.0;     // Δt at which thermal_number = 1
    double ratio() const {
        const double r = cfl_ratio > viscous_number ? cfl_ratio : viscous_number;
        return r > thermal_number ? r : thermal_number;
    }
    bool ok() const { return ratio() <= 1.0; }
};

/// A one-line message: the Δt, both numbers against their limits, the largest allowed Δt,
/// and which limit is exceeded ("gas time step 1e-3 s exceeds the convective (CFL) limit: ...").
std::string describe_time_step(const TimeStepCheck& check);

class GasSolver {
public:
    /// Checks params and BCs (InputError); collective over layout.comm() (pressure solver).
    GasSolver(const grid::Layout& layout, const GasParams& params, const GasBoundaryConditions& bc);

    /// A state on this layout: ρ_f from the ideal-gas law, ε_f, p, u = 0, ghosts complete;
    /// thermal model: T_f = GasParams::temperature uniform; species: pure N2 (Y_tar = Y_gas = 0).
    GasState make_state(double eps_f = 1.0, double pressure = 0.0) const;

    /// Boundary values and ghosts of every state field: wall-normal velocities (walls, inlets,
    /// patches, from the current ε_f), halo exchange, then the wall ghosts (mirror / odd
    /// reflection / Dirichlet for p). Collective. step() calls it first.
    void complete_ghosts(GasState& s) const;

    /// One fluid step from t to t + Δt (see the header comment). Collective. Throws
    /// NumericalError from the pressure solver.
    GasStepReport step(GasState& s, const CouplingInputs& in = {});
    /// step() in its three phases, for callers that time them apart (the same results):
    /// predict() the velocities u* and the coefficients and right-hand side of the pressure
    /// equation; project() solves it (hypre) for the new p; correct() the velocities with ∇p,
    /// the boundary values, the diagnostics, and advances the time. Collective.
    void predict(GasState& s, const CouplingInputs& in = {});
    PressureSolveResult project(GasState& s);
    GasStepReport correct(GasState& s, const CouplingInputs& in = {});

    /// CFL and viscous numbers of the state for params().dt. Collective.
    TimeStepCheck check_time_step(const GasState& s) const;

    /// Σ ε_f ρ_f V over the domain, kg. Collective.
    double gas_mass(const GasState& s) const;
    /// Thermal model: Σ ε_f ρ_f c_p (T_f − T_ref) V, J (T_ref = GasParams::temperature; c_p
    /// of the state's Y with species; the budget's enthalpy_before at the start of a step and
    /// its enthalpy_after at the end). InternalError otherwise. Collective.
    double gas_enthalpy(const GasState& s) const;
    /// The energy equation (thermal model), else null.
    const GasEnergy* energy() const { return m_energy ? &*m_energy : nullptr; }
    /// The species equations (GasParams::species), else null.
    const SpeciesTransport* species() const { return m_species ? &*m_species : nullptr; }
    /// Species: Σ ε_f ρ_f Y_k V, kg (k = 0 tar, 1 gas). InternalError otherwise. Collective.
    double species_mass(const GasState& s, std::size_t k) const;

    /// Face averages of a cell field (e.g. K and S deposited in cells): exchanges `cell` and
    /// mirrors it into the wall ghosts, then faces[d] = ½ (left + right) on the owned faces
    /// (the boundary cell's value on domain faces). Collective.
    void cell_to_faces(grid::Field& cell, std::array<grid::Field, 3>& faces) const;

    const GasParams& params() const { return m_params; }
    void set_dt(double dt);
    /// Changes the superficial velocity of a velocity_inlet face (e.g. a start-up ramp); the
    /// next step uses it. InternalError if the face is not an inlet.
    void set_inlet_velocity(int axis, int side, double velocity);
    /// Changes the mass flow ṁ (kg/s, >= 0) of mass-inlet patch `patch` (a start-up ramp); the
    /// next step uses it. InternalError for a bad index or value.
    void set_mass_inlet_flow(std::size_t patch, double mass_flow);
    const GasBoundaryConditions& boundary_conditions() const { return m_bc; }
    const grid::Layout& layout() const { return m_layout; }

private:
    void apply_velocity_bcs(GasState& s) const;
    /// pressure: Dirichlet ghosts 2 (p_b - offset) - p_c at outlets (offset p_ref for p - p_ref).
    void mirror_cell(grid::Field& f, bool pressure, double offset = 0.0) const;
    void mirror_face(grid::Field& f) const;
    bool on_patch(int wall_axis, int side, int component, const grid::Index3& ghost) const;
    /// A boundary face whose normal velocity is set (walls, inlets) rather than computed.
    bool is_fixed_face(int d, const grid::Index3& c) const;

    grid::Layout m_layout;
    GasParams m_params;
    GasBoundaryConditions m_bc;
    double m_p_ref = 0.0; // the pressure solve works on p - p_ref (first outlet's pressure)
    std::vector<PatchFaces> m_patch_faces; // per mass-inlet patch (global face ranges)
    PressureSolver m_psolve;
    std::optional<GasEnergy> m_energy;         // thermal model
    GasHeatBudget m_heat;                      // of the last energy step (thermal model)
    std::optional<SpeciesTransport> m_species; // species (thermal model)
    // work fields
    std::array<grid::Field, 3> m_mass_flux, m_ustar, m_coef;
    grid::Field m_rhs, m_p_gauge;
};

} // namespace pyrobed::fluid
