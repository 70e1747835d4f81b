#pragma once
// The gas phase of a scene and its two-way coupling to the particles (ARCHITECTURE.md §3):
// every DEM sub-step the particles feel drag and the pressure gradient of the gas frozen at the
// last fluid step; every n sub-steps the sub-step-averaged momentum exchange and the new ε_s go
// to the gas, which takes one fluid step and is sampled at the particles again.
// Two layouts of the grid: the gas solver works on its own blocks of near-equal cell counts
// (grid::balanced_layout), the coupling on the particles' blocks, so each rank maps its own
// particles; the fields cross between them with grid::redistribute (docs/grid.md, "Layouts").
#include "coupling/convection.hpp"
#include "coupling/particle_gas.hpp"
#include "fluid/gas_solver.hpp"
#include "simulation/case.hpp"
#include "simulation/scene_fields.hpp"

#include <memory>
#include <optional>

namespace pyrobed::simulation {

class GasPhase {
public:
    /// The cut planes of dec must lie on cell faces (grid::make_decomposition). convection:
    /// the particles exchange heat with the gas (heat.convection; fields.thermal present).
    /// chemistry (a reactive scene, fields.chemistry present): the particles' releases of the
    /// fluid step (chemistry::ParticleFields tar_released, gas_released) become the gas's mass,
    /// species, momentum and heat sources at each deposit (receive_particles()).
    GasPhase(const GasCase& c, const grid::GridGeometry& geometry,
             const decomposition::Decomposition& dec, const SceneFields& fields,
             bool convection = false, const ChemistryCase* chemistry = nullptr);

    /// Initial ε_f from the particles and the gas at rest (hydrostatic pressure is found by the
    /// first steps); samples the gas at the particles.
    void start(particles::ParticleStore& p);
    /// With heat.convection: the convective heat of the owned particles in the last
    /// receive_particles() (their heat_convection, W) and their h A (W/K); the gas (a thermal
    /// one) received minus that heat, cell by cell. The caller applies it to T_p over Δt_f.
    const std::vector<double>& convection_conductance() const { return m_conductance; }
    /// Drag and pressure-gradient forces on the owned particles (every DEM sub-step).
    void add_forces(particles::ParticleStore& p) const { m_coupling.add_forces(p); }
    /// One fluid step after the sub-steps, in the order the step pipeline runs (and times)
    /// them: receive_particles() maps the particles (DPVM), sets ε_f and the sub-step averages
    /// of the drag exchange, exchanges heat with them (heat.convection: their heat_convection
    /// and, with a thermal gas, the energy equation's source) and applies the inlet ramps;
    /// predict(), project() (the pressure solve) and
    /// correct() advance the gas (fluid::GasSolver); sample() freezes the new gas at the
    /// particles for the next sub-steps.
    void receive_particles(particles::ParticleStore& p);
    void predict();
    fluid::PressureSolveResult project();
    fluid::GasStepReport correct();
    void sample(particles::ParticleStore& p);
    /// Rank-local problems of the coupling (an overfilled cell, non-physical gas values at a
    /// particle, a non-finite slip) are recorded, not thrown, and the rank continues with safe
    /// values; sample() ends with the agreement point, agree_failures(): one MPI_Allreduce of
    /// one int per fluid step, a NumericalError on every rank when any rank has a problem
    /// (base/agreed_failure.hpp). project() reports such a problem in place of the pressure
    /// solver's (agreed) failure it may have caused.
    void agree_failures() const;
    /// The problem this rank recorded since the last agreement point (Simulation::check_health
    /// agrees it with the guards').
    const LocalFailure& pending_failure() const { return m_coupling.failure(); }

    const fluid::GasState& state() const { return m_state; }
    /// Checkpoint restore: the caller fills the owned entries of state(), then calls
    /// restart(), which completes the ghosts (the frozen gas at the particles and the drag sums
    /// are particle fields, restored with the particles).
    fluid::GasState& state() { return m_state; }
    void restart();
    /// After a rebalance, on a gas phase just built on the new decomposition: take `old`'s
    /// state (the same grid on other cuts). Every field's owned entries move to their new
    /// owners bit for bit (grid::redistribute), time and step carry over (so do the inlet
    /// ramps, functions of the time), then restart() completes the ghosts: the same as a
    /// checkpoint restart, so runs continue as they would after a resume. Collective.
    void take_state(const GasPhase& old);
    const fluid::GasSolver& solver() const { return m_solver; }
    const grid::Layout& layout() const { return m_layout; }
    int substeps() const { return m_substeps; }
    /// Pressure difference between the bottom and the top cell layers along axis d, each
    /// averaged over its cells (Pa; the bed pressure drop for d = z). Collective.
    double pressure_drop(int d = 2) const;
    /// Reactive scenes: this rank's Σ over its owned cells of R_f V Δt_f of the last deposit
    /// (kg; the mass the gas receives from the particles over the fluid step), and of R_tar V
    /// Δt_f, R_gas V Δt_f. Zeros otherwise.
    std::array<double, 3> released_mass_received() const { return m_release_received; }
    /// The sources of the last deposit (reactive scenes), on the coupling's layout.
    const grid::Field& mass_source() const { return m_r_c; }

    /// This rank's Σ drag on owned particles averaged over the last fluid step's sub-steps (N).
    Vec3 mean_drag() const { return m_coupling.mean_drag(); }

    /// The gas solver's blocks (balanced by cell count) and the particles' blocks, on which
    /// the coupling maps, deposits and samples; when every rank has the same cells in both the
    /// coupling works on the gas state directly.
    const grid::Layout& coupling_layout() const { return m_coupling_layout; }
    bool shares_blocks() const { return m_shared; }

private:
    /// map() and deposit_solid_fraction() of the particles, then set_gas_fraction() (start-up).
    void update_volume_fraction(const particles::ParticleStore& p);
    /// ε_f = 1 − ε_s on the owned cells; where the particles fill a cell, the problem is
    /// recorded (m_coupling.failure()) and ε_f = 1 there until the agreement point.
    void set_gas_fraction();
    /// Test-only fault injection (PYROBED_FAULT_INJECT, base/agreed_failure.hpp): ε_s = 1.25
    /// in the first owned cell at the first fluid step at or after the DEM step asked for.
    void inject_overfilled_cell();
    /// ε_f and the drag exchange from the particles' blocks to the gas solver's (one
    /// MPI_Alltoallv; nothing when the blocks are shared).
    void to_gas_blocks();
    /// T_f to the particles' blocks (m_t_c) for the heat exchange (not shared blocks).
    void copy_temperature();
    /// Convection of this fluid step on the stencils of the last map() (thermal scenes).
    void exchange_heat(particles::ParticleStore& p);
    /// A gas of species: μ, k, c_p of the mixture per cell from the state's mass fractions (the
    /// rule of fluid::SpeciesTransport::update_mixture), on the particles' blocks with one ghost
    /// layer, for the drag and the convection (docs/coupling.md). Collective; nothing without
    /// species.
    void update_mixture_properties();
    /// The mixture's fields for the coupling (the particles' blocks), none without species.
    std::optional<coupling::MixtureProperties> mixture() const;
    /// Inlet velocities of the ramps at the gas time of the next step.
    void apply_ramps();
    /// The interphase terms of this fluid step on the gas solver's blocks.
    fluid::CouplingInputs coupling_inputs() const;
    /// The releases of the owned particles for deposit_exchange() and exchange_heat().
    std::optional<coupling::MassReleases> releases(const particles::ParticleStore& p);

    grid::Layout m_layout;          // the gas solver's blocks
    grid::Layout m_coupling_layout; // the particles' blocks
    bool m_shared = true;           // the same cells on every rank in both
    fluid::GasSolver m_solver;
    fluid::GasState m_state;
    coupling::ParticleFields m_fields;
    std::optional<thermal::ParticleFields> m_heat_fields; // with heat.convection
    coupling::GasHeatProperties m_heat_properties;
    std::vector<double> m_conductance; // h A of the owned particles, W/K
    coupling::ParticleGasCoupling m_coupling;
    grid::Field m_eps_s;
    std::array<grid::Field, 3> m_k, m_s; // drag exchange on the particles' blocks
    // not shared: the drag exchange on the gas blocks, and the gas copied to the particles'
    // blocks for sampling (ε_f there first, from the particles)
    std::array<grid::Field, 3> m_k_gas, m_s_gas, m_u_c;
    grid::Field m_eps_f_c, m_rho_f_c, m_p_c;
    // heat exchange with a thermal gas: the particles' heat (W/m³) on the particles' blocks and
    // (not shared) on the gas blocks; T_f copied to the particles' blocks for sampling
    grid::Field m_q_c, m_q_gas, m_t_c;
    // reactive scenes: R_f, R_tar, R_gas on the particles' blocks and (not shared) on the gas
    // blocks; the species sources as the solver takes them ([0] tar, [1] gas)
    std::optional<chemistry::ParticleFields> m_chem_fields;
    double m_tar_cp = 0.0, m_gas_cp = 0.0;
    grid::Field m_r_c, m_r_gas;
    std::vector<grid::Field> m_species_c, m_species_gas;
    std::array<double, 3> m_release_received{};
    // a gas of species: the mixture's μ, k, c_p on the gas blocks and (not shared) on the
    // particles' blocks
    bool m_mixture_on = false;
    std::array<grid::Field, 4> m_mix_gas, m_mix_c; // μ, k, c_p, Pr^⅓
    int m_substeps = 1;
    GasCase m_case;
    std::int64_t m_inject_gas_fraction = -1; // test-only fault injection: DEM step, or -1
};

} // namespace pyrobed::simulation
