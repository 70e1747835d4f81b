#pragma once
// The two-way coupling of one fluid step (PHYSICS.md §3.2-3.3, ARCHITECTURE.md §3 steps 1, 2, 4):
//   map()               DPVM stencils of the owned particles at their current positions
//                       (compact: DpvmSplits, expanded in each loop)
//   deposit_solid_fraction()  ε_s to cells, reverse-summed to the owners, ghosts refreshed
//   sample_gas()        ε_f, ρ_f, u_f and ∇p at the particles (particle fields gas_*), frozen
//                       for the next fluid step
//   add_forces()        every DEM sub-step: drag K_i (u_f − v_i) with K_i from the current
//                       slip, and −V_i ∇p, added to the particle forces; the sums for the gas
//                       accumulate in the particle fields drag_*_sum
//   deposit_exchange()  the sub-step averages of K_i and K_i v_i to faces (kg/m³/s and N/m³):
//                       the gas sees F = K_face u_face − S_face; the sums restart at zero
// The frozen gas and the sums are particle fields that migrate with their particle, so
// neighbour rebuilds (migration, sorting) never touch the coupling and results do not depend
// on when they happen. Deposits use the DPVM weights of the positions at deposit time; each
// conserves its total (Σ cells = Σ particles) to round-off on any number of ranks.
#include "base/agreed_failure.hpp"
#include "coupling/convection.hpp"
#include "coupling/dpvm.hpp"
#include "coupling/drag_models.hpp"
#include "coupling/particle_fields.hpp"
#include "grid/field.hpp"
#include "particles/particle_store.hpp"
#include "thermal/particle_fields.hpp"

#include <array>
#include <span>
#include <vector>

namespace pyrobed::coupling {

/// The mass the particles released over one fluid step (pyrolysis tar and gas) and where its
/// sources go (cells of the coupling's layout, zeroed first; owned and ghost entries valid on
/// return): R_k = Σ_i W m_k,i / (Δt_f V_cell) (kg/m³/s) for k = tar, gas, and R_f = Σ_k R_k.
struct MassReleases {
    std::span<const double> tar, gas; ///< kg released by each owned particle over the step
    double dt = 0.0;                  ///< the fluid step Δt_f, s
    grid::Field* mass = nullptr;      ///< R_f
    grid::Field *tar_source = nullptr, *gas_source = nullptr; ///< R_tar, R_gas
    /// heat: the enthalpy of the released gas at T_p relative to the cell, Σ R_k c_p,k (T_p −
    /// T_f) W/m³, goes with the convection exchange into its heat density (exchange_heat())
    double tar_heat_capacity = 0.0, gas_heat_capacity = 0.0; ///< J/kg/K
};

/// The gas's properties per cell, for a gas of species (pyrolysis: N2, tar, gas): μ, k, c_p of
/// the mixture in the cells of the coupling's layout (owned entries and one ghost layer
/// current). The drag (sample_gas) and the convection (exchange_heat) then use the values
/// interpolated to the particle from the cells of its DPVM stencil, the way ε_f and ρ_f are;
/// without it (null) they use the gas's constants (viscosity, GasHeatProperties), bit for bit
/// as before.
struct MixtureProperties {
    const grid::Field* viscosity = nullptr;     ///< μ, Pa s
    const grid::Field* conductivity = nullptr;  ///< k, W/(m K)
    const grid::Field* heat_capacity = nullptr; ///< c_p, J/(kg K)
    /// Pr^⅓ = (c_p μ / k)^⅓ of the cell's mixture: the convection interpolates it like μ and k
    /// (one cube root per cell and fluid step instead of one per particle)
    const grid::Field* prandtl_cbrt = nullptr;
};

class ParticleGasCoupling {
public:
    /// substeps: DEM sub-steps per fluid step (the gas receives their average); viscosity: μ_f
    /// of the gas (Pa s); fields: the coupling's particle fields (ParticleFields::declare).
    ParticleGasCoupling(const grid::Layout& layout, DragLaw law, int substeps, double viscosity,
                        const ParticleFields& fields);

    /// DPVM stencils of the owned particles (before deposits and sampling). While failure() is
    /// set no particle is mapped (its state may not be finite): the deposits and the sampling
    /// of this rank then touch no particle, and its collectives still run.
    void map(const particles::ParticleStore& p);
    /// eps_s (cell field of this layout) = Σ_i W V_i / V_cell over all ranks' particles; owned
    /// and ghost entries valid on return.
    void deposit_solid_fraction(const particles::ParticleStore& p, grid::Field& eps_s) const;
    /// Gas fields at the owned particles into their gas_* fields (ghost layers of the fields
    /// must be current; p's wall ghosts hold the boundary values). A particle whose gas values
    /// are not physical is recorded in failure() (no throw: the caller is in collective code)
    /// and gets no drag until the failure is agreed. With mixture: the drag law is frozen with
    /// the mixture's μ at the particle (interpolated over the same stencil as ε_f, ρ_f).
    void sample_gas(particles::ParticleStore& p, const grid::Field& eps_f, const grid::Field& rho_f,
                    const grid::Field& pressure, const std::array<grid::Field, 3>& u,
                    const MixtureProperties* mixture = nullptr);
    /// One DEM sub-step: adds drag and pressure-gradient forces to the owned particles and
    /// accumulates their drag sums. A non-finite slip is recorded in failure() and that
    /// particle gets no coupling force (rank-local: no throw).
    void add_forces(particles::ParticleStore& p) const;
    /// Sub-step averages to faces: K_face[d], S_face[d] (normal to axis d; zeroed first; owned
    /// and ghost entries valid on return); the particles' sums restart at zero. Cell values
    /// are split half to each of the cell's two faces, so Σ faces = Σ cells = Σ particles.
    /// With eps_s, also deposit_solid_fraction() into it in the same pass over the stencils
    /// (the same sums in the same order).
    /// With releases: the sources of MassReleases in the same pass, and the momentum of the
    /// released mass at the particle velocity, Σ W R v_p, added to S (the interphase term
    /// I_pf: the gas sees F = K u − S); Σ cells R V Δt = Σ particles released to round-off.
    void deposit_exchange(particles::ParticleStore& p, std::array<grid::Field, 3>& K_face,
                          std::array<grid::Field, 3>& S_face, grid::Field* eps_s = nullptr,
                          const MassReleases* releases = nullptr);

    /// Convection over one fluid step (convection.hpp), on the stencils of map(): each owned
    /// particle's heat_convection = Σ_c h A W_c (T_c − T_p) (W) from the cell temperatures
    /// `gas_temperature` (cells of this layout, ghosts current), or h A (T_uniform − T_p) for a
    /// gas of uniform temperature (gas_temperature = nullptr: a bath, heat_density unused);
    /// heat_density (cells, zeroed first; owned and ghost entries valid on return) gets
    /// −Σ h A W_c (T_c − T_p) / V_cell (W/m³) over all ranks' particles; conductance_sum[i] += h A.
    /// With releases (and a gas temperature field): heat_density also gets the released gas's
    /// enthalpy relative to the cell, Σ W (m_tar c_p,tar + m_gas c_p,gas)(T_p − T_c)/(Δt V_cell).
    /// With mixture: h A from the mixture's μ, k and Pr^⅓ interpolated over the particle's
    /// stencil (the cells it exchanges with), instead of gas's constants.
    void exchange_heat(particles::ParticleStore& p, const thermal::ParticleFields& heat_fields,
                       const GasHeatProperties& gas, const grid::Field* gas_temperature,
                       double uniform_temperature, grid::Field* heat_density,
                       std::vector<double>& conductance_sum, const MassReleases* releases = nullptr,
                       const MixtureProperties* mixture = nullptr) const;
    /// The mixture's properties at owned particle i (map()'s stencil), the interpolation of
    /// sample_gas() (base + Σ_k w_k (φ_k − base), exact for constant fields).
    GasHeatProperties mixture_at(std::size_t i, const MixtureProperties& mixture) const;
    /// This rank's Σ over owned particles of the sub-step-averaged drag force (N) of the last
    /// deposit_exchange(), (u_f Σ K − Σ K v) / n (u_f is frozen over the sub-steps): minus the
    /// momentum the gas receives when F = K_face u − S_face is evaluated with the velocities
    /// the particles saw.
    Vec3 mean_drag() const { return m_mean_drag; }

    /// The first rank-local problem of sample_gas() or add_forces() (non-physical gas values
    /// at a particle, a non-finite slip), for the caller's agreement point (agree_failure()).
    const LocalFailure& failure() const { return m_failure; }
    LocalFailure& failure() { return m_failure; }

private:
    grid::Layout m_layout;
    ParticleFields m_fields;
    DpvmMapper m_mapper;
    DragLaw m_law;
    int m_substeps = 1;
    double m_mu = 0;
    std::vector<DpvmSplits> m_splits;    // map(): the owned particles' compact DPVM stencils
    grid::Field m_k_cell;                // deposit_exchange(): Σ K W / V_cell per cell
    std::array<grid::Field, 3> m_s_cell; // and Σ K v W / V_cell
    Vec3 m_mean_drag{};
    static constexpr int table_width = 8; // sample_gas(): ε_f, ρ_f, u_f (3), ∇p (3) per cell
    std::vector<double> m_table;
    mutable LocalFailure m_failure; // add_forces() records in it
};

} // namespace pyrobed::coupling
