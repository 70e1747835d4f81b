#pragma once
// The gas phase of a scene and its two-way coupling to the particles (ARCHITECTURE.md §3):
// every DEM sub-step the particles feel drag and the pressure gradient of the gas frozen at the
// last fluid step; every n sub-steps the sub-step-averaged momentum exchange and the new ε_s go
// to the gas, which takes one fluid step and is sampled at the particles again.
#include "coupling/particle_gas.hpp"
#include "fluid/gas_solver.hpp"
#include "simulation/case.hpp"

#include <memory>

namespace pyrobed::simulation {

class GasPhase {
public:
    /// The cut planes of dec must lie on cell faces (grid::make_decomposition).
    GasPhase(const GasCase& c, const grid::GridGeometry& geometry,
             const decomposition::Decomposition& dec);

    /// Initial ε_f from the particles and the gas at rest (hydrostatic pressure is found by the
    /// first steps); samples the gas at the particles.
    void start(particles::ParticleStore& p);
    /// Drag and pressure-gradient forces on the owned particles (every DEM sub-step).
    void add_forces(particles::ParticleStore& p) const { m_coupling.add_forces(p); }
    /// One fluid step after the sub-steps; returns the solver's report.
    fluid::GasStepReport fluid_step(particles::ParticleStore& p);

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
    /// This rank's Σ drag on owned particles averaged over the last fluid step's sub-steps (N).
    Vec3 mean_drag() const { return m_coupling.mean_drag(); }

private:
    void update_volume_fraction(const particles::ParticleStore& p);
    /// Inlet velocities of the ramps at the gas time of the next step.
    void apply_ramps();

    grid::Layout m_layout;
    fluid::GasSolver m_solver;
    fluid::GasState m_state;
    coupling::ParticleGasCoupling m_coupling;
    grid::Field m_eps_s;
    std::array<grid::Field, 3> m_k, m_s;
    int m_substeps = 1;
    GasCase m_case;
};

} // namespace pyrobed::simulation
