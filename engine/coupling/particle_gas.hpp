#pragma once
// The two-way coupling of one fluid step (PHYSICS.md §3.2-3.3, ARCHITECTURE.md §3 steps 1, 2, 4):
//   map()               DPVM stencils of the owned particles (positions of the fluid step)
//   deposit_solid_fraction()  ε_s to cells, reverse-summed to the owners, ghosts refreshed
//   sample_gas()        ε_f, ρ_f, u_f and ∇p at the particles, frozen for the fluid step
//   add_forces()        every DEM sub-step: drag K_i (u_f − v_i) with K_i from the current
//                       slip, and −V_i ∇p, added to the particle forces; sums for the gas
//   deposit_exchange()  the sub-step averages of K_i and K_i v_i to faces (kg/m³/s and
//                       N/m³ per unit velocity): the gas sees F = K_face u_face − S_face
// Deposits use the same DPVM weights as the interpolation; every deposit conserves its total
// (Σ cells = Σ particles) to round-off, on any number of ranks.
#include "coupling/dpvm.hpp"
#include "coupling/drag_models.hpp"
#include "grid/field.hpp"
#include "particles/particle_store.hpp"

#include <array>
#include <vector>

namespace pyrobed::coupling {

class ParticleGasCoupling {
public:
    /// substeps: DEM sub-steps per fluid step (the gas receives their average).
    ParticleGasCoupling(const grid::Layout& layout, DragLaw law, int substeps);

    /// DPVM stencils of the owned particles (after the particles moved, or after a neighbour
    /// rebuild reordered them: call flush() before such a rebuild and map() + sample_gas()
    /// after it).
    void map(const particles::ParticleStore& p);
    /// Moves the per-particle sub-step sums into this rank's cell accumulators (no
    /// communication); the particle order may change afterwards.
    void flush();
    /// eps_s (cell field of this layout) = Σ_i W V_i / V_cell over all ranks' particles; owned
    /// and ghost entries valid on return.
    void deposit_solid_fraction(const particles::ParticleStore& p, grid::Field& eps_s) const;
    /// Gas fields at the owned particles (ghost layers of the fields must be current; p's wall
    /// ghosts hold the boundary values). μ is the gas viscosity (Pa s).
    void sample_gas(const grid::Field& eps_f, const grid::Field& rho_f, const grid::Field& p,
                    const std::array<grid::Field, 3>& u, double mu);
    /// One DEM sub-step: adds drag and pressure-gradient forces to the owned particles and
    /// accumulates K_i and K_i v_i for the gas. NumericalError on non-physical gas values.
    void add_forces(particles::ParticleStore& p);
    /// Sub-step averages to faces: K_face[d], S_face[d] (normal to axis d; zeroed first;
    /// owned and ghost entries valid on return); resets the sums. Cell values are split half to
    /// each of the cell's two faces, so Σ faces = Σ cells = Σ particles.
    void deposit_exchange(std::array<grid::Field, 3>& K_face, std::array<grid::Field, 3>& S_face);
    /// The gas fields last given to sample_gas() (for re-sampling after a rebuild).
    void resample(const particles::ParticleStore& p);

    /// This rank's Σ over owned particles of the sub-step-averaged drag force (N) of the last
    /// deposit_exchange(): minus the momentum the gas receives when F = K_face u − S_face is
    /// evaluated with the velocities the particles saw.
    Vec3 mean_drag() const { return m_mean_drag; }
    const std::vector<DpvmStencil>& stencils() const { return m_stencils; }
    /// The frozen gas at owned particle i (after sample_gas()).
    const Vec3& gas_velocity(std::size_t i) const { return m_uf[i]; }
    const Vec3& pressure_gradient(std::size_t i) const { return m_gradp[i]; }

private:
    grid::Layout m_layout;
    DpvmMapper m_mapper;
    DragLaw m_law;
    std::vector<DpvmStencil> m_stencils;
    // frozen gas at the particles
    std::vector<Vec3> m_uf, m_gradp;
    std::vector<double> m_eps_f, m_rho_f;
    double m_mu = 0;
    const grid::Field *m_gas_eps = nullptr, *m_gas_rho = nullptr, *m_gas_p = nullptr;
    const std::array<grid::Field, 3>* m_gas_u = nullptr;
    // sub-step sums for the gas: per particle, then per cell (flush)
    int m_substeps = 1;
    std::vector<double> m_sum_k;
    std::vector<Vec3> m_sum_kv, m_sum_drag;
    grid::Field m_k_cell;
    std::array<grid::Field, 3> m_s_cell;
    Vec3 m_drag_acc{}, m_mean_drag{};
};

} // namespace pyrobed::coupling
