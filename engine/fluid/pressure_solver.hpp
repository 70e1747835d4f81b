#pragma once
// The pressure equation of the projection step (PHYSICS.md §2), distributed with hypre:
//
//     ∇·(a ∇p) = rhs      on the cell centres, a > 0 on the faces (e.g. ε_f Δt / ρ_f)
//
// discretised with the 7-point stencil (second order on the uniform grid)
//     Σ_d [a_{i+1/2} (p_{i+1} - p_i) - a_{i-1/2} (p_i - p_{i-1})] / dx_d² = rhs_i.
// Boundaries per domain face: Neumann (zero normal gradient: the boundary face has no flux),
// Dirichlet (p = value on the face, ghost p_g = 2 value - p_i) or periodic (must match the
// layout). The matrix of -∇·(a∇) is symmetric positive (semi-)definite: hypre Struct, PCG
// preconditioned by one PFMG V-cycle (with a periodic axis: Galerkin coarse operators, weighted
// Jacobi; without: red-black Gauss-Seidel, docs/grid.md). Without any
// Dirichlet face the problem is singular: the mean of rhs is removed first (reported as
// rhs_mean_removed, the discrete incompatibility, e.g. a gas mass imbalance in a closed box), one
// cell is pinned (cell (0,0,0) gets a doubled diagonal: with a mean-free rhs this selects the
// solution with p_000 = 0 exactly) and the solution is returned with zero mean. hypre stays inside
// the .cpp.
#include "grid/field.hpp"

#include <array>
#include <memory>

namespace pyrobed::fluid {

enum class PressureBcType { neumann, dirichlet, periodic };

struct PressureBc {
    PressureBcType type = PressureBcType::neumann;
    double value = 0.0; // Dirichlet: p on the face (Pa)
};

/// Boundary types per domain face: bc[axis][0] at lo, bc[axis][1] at hi.
using PressureBcs = std::array<std::array<PressureBc, 2>, 3>;

struct PressureSolverParams {
    double tolerance = 1e-8; // PCG stops when ||r||_2 / ||b||_2 < tolerance
    int max_iterations = 200;
    int pfmg_relax_sweeps = 1; // pre- and post-smoothing sweeps
    // Fluid steps between set-ups of the PFMG hierarchy (GasSolver::project()); in between the
    // matrix is updated and PCG keeps the preconditioner of the last set-up (1: every step)
    int preconditioner_every = 1;
};

struct PressureSolveResult {
    int iterations = 0;
    double relative_residual = 0.0; // ||b - A p||_2 / ||b||_2 at the end (recomputed)
    double initial_relative_residual = 0.0;
    double rhs_mean_removed = 0.0; // singular problems: mean of rhs removed for compatibility
};

class PressureSolver {
public:
    /// Collective over layout.comm(). Periodic entries of bc must match layout.periodic().
    PressureSolver(const grid::Layout& layout, const PressureBcs& bc,
                   const PressureSolverParams& params);
    ~PressureSolver();
    PressureSolver(PressureSolver&&) noexcept;
    PressureSolver& operator=(PressureSolver&&) noexcept;
    PressureSolver(const PressureSolver&) = delete;
    PressureSolver& operator=(const PressureSolver&) = delete;

    /// Assemble the matrix from face coefficients a[d] (faces normal to d; owned values are
    /// read, ghosts are exchanged internally on a copy) and set up PCG + PFMG. Call again when
    /// a changes (every fluid step). Collective.
    void set_coefficients(const std::array<grid::Field, 3>& a);
    /// The matrix from new coefficients, keeping the preconditioner of the last
    /// set_coefficients(): a V-cycle of the older operator is still a symmetric positive
    /// definite preconditioner, PCG's products and its convergence test use the new matrix,
    /// and the set-up (Galerkin coarse operators, ~25 % of a solve) is saved. Collective.
    void update_coefficients(const std::array<grid::Field, 3>& a);
    bool has_preconditioner() const;
    /// Solve for p (cell field; its owned values are the initial guess and the result; ghosts
    /// are not touched: exchange and apply boundary conditions afterwards). rhs: cell field,
    /// owned values. Throws NumericalError (same on every rank) when PCG does not reach the
    /// tolerance in max_iterations or the result is not finite. Collective.
    PressureSolveResult solve(grid::Field& p, const grid::Field& rhs);

    /// No Dirichlet face: the constant is in the null space (see the header comment).
    bool singular() const;
    const PressureSolverParams& params() const;

private:
    void assemble(const std::array<grid::Field, 3>& a); // matrix and Dirichlet terms
    void set_up_solvers();                              // PCG + PFMG on the matrix
    struct Impl;
    std::unique_ptr<Impl> m;
};

} // namespace pyrobed::fluid
