#include "fluid/pressure_solver.hpp"

#include "base/agreed_failure.hpp"
#include "base/error.hpp"
#include "grid/halo.hpp"

#include <HYPRE_struct_ls.h>
#include <HYPRE_struct_mv.h>
#include <HYPRE_utilities.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace pyrobed::fluid {
namespace {

constexpr int stencil_size = 4; // symmetric storage: centre and the three lower neighbours
constexpr HYPRE_Int offsets[stencil_size][3] = {{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};

double global_sum(double v, MPI_Comm comm) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm);
    return v;
}

const char* bc_name(PressureBcType t) {
    switch (t) {
    case PressureBcType::neumann:
        return "neumann";
    case PressureBcType::dirichlet:
        return "dirichlet";
    case PressureBcType::periodic:
        return "periodic";
    }
    return "?";
}

} // namespace

struct PressureSolver::Impl {
    grid::Layout layout;
    PressureBcs bc;
    PressureSolverParams params;
    bool singular = true;
    std::array<HYPRE_Int, 3> ilower{}, iupper{};
    std::size_t ncells = 0;
    long long global_cells = 0;
    std::vector<double> boundary_rhs; // Σ 2 a p_b / dx² of Dirichlet faces, per owned cell
    bool have_matrix = false;

    HYPRE_StructGrid hgrid = nullptr;
    HYPRE_StructStencil stencil = nullptr;
    HYPRE_StructMatrix A = nullptr;
    HYPRE_StructVector b = nullptr, x = nullptr, r = nullptr;
    HYPRE_StructSolver pcg = nullptr, pfmg = nullptr;

    HYPRE_StructVector make_vector() {
        HYPRE_StructVector v = nullptr;
        HYPRE_StructVectorCreate(layout.comm(), hgrid, &v);
        HYPRE_StructVectorInitialize(v);
        std::vector<double> zeros(ncells, 0.0);
        HYPRE_StructVectorSetBoxValues(v, ilower.data(), iupper.data(), zeros.data());
        HYPRE_StructVectorAssemble(v);
        return v;
    }
    void set(HYPRE_StructVector v, std::vector<double>& values) {
        HYPRE_StructVectorSetBoxValues(v, ilower.data(), iupper.data(), values.data());
        HYPRE_StructVectorAssemble(v);
    }
    void get(HYPRE_StructVector v, std::vector<double>& values) {
        values.resize(ncells);
        HYPRE_StructVectorGetBoxValues(v, ilower.data(), iupper.data(), values.data());
    }
    /// ||b - A x||_2 (global) with the current b and x.
    double residual_norm() {
        std::vector<double> tmp;
        get(b, tmp);
        set(r, tmp);
        HYPRE_StructMatrixMatvec(-1.0, A, x, 1.0, r);
        get(r, tmp);
        double s = 0.0;
        for (double v : tmp) s += v * v;
        return std::sqrt(global_sum(s, layout.comm()));
    }
    void destroy_solvers() {
        if (pcg) HYPRE_StructPCGDestroy(pcg);
        if (pfmg) HYPRE_StructPFMGDestroy(pfmg);
        pcg = pfmg = nullptr;
    }
    ~Impl() {
        destroy_solvers();
        if (A) HYPRE_StructMatrixDestroy(A);
        if (b) HYPRE_StructVectorDestroy(b);
        if (x) HYPRE_StructVectorDestroy(x);
        if (r) HYPRE_StructVectorDestroy(r);
        if (stencil) HYPRE_StructStencilDestroy(stencil);
        if (hgrid) HYPRE_StructGridDestroy(hgrid);
    }
};

PressureSolver::PressureSolver(const grid::Layout& layout, const PressureBcs& bc,
                               const PressureSolverParams& params)
    : m(std::make_unique<Impl>()) {
    m->layout = layout;
    m->bc = bc;
    m->params = params;
    if (!(params.tolerance > 0.0) || params.max_iterations < 1 || params.pfmg_relax_sweeps < 0)
        throw InputError("pressure solver: tolerance must be > 0, max_iterations >= 1, "
                         "pfmg_relax_sweeps >= 0");
    const auto& geom = layout.geometry();
    for (int d = 0; d < 3; ++d) {
        const auto a = static_cast<std::size_t>(d);
        for (int s = 0; s < 2; ++s) {
            const PressureBcType t = bc[a][static_cast<std::size_t>(s)].type;
            if ((t == PressureBcType::periodic) != layout.periodic()[a]) {
                std::ostringstream os;
                os << "pressure solver: boundary "
                   << "xyz"[d] << (s == 0 ? "-lo" : "-hi") << " is " << bc_name(t)
                   << " but the grid axis is "
                   << (layout.periodic()[a] ? "periodic" : "not periodic");
                throw InputError(os.str());
            }
            if (t == PressureBcType::dirichlet) m->singular = false;
        }
    }
    const auto& own = layout.owned_cells();
    for (std::size_t d = 0; d < 3; ++d) {
        m->ilower[d] = own.lo[d];
        m->iupper[d] = own.hi[d] - 1;
    }
    m->ncells = static_cast<std::size_t>(own.cells());
    m->global_cells = static_cast<long long>(geom.n[0]) * geom.n[1] * geom.n[2];

    HYPRE_StructGridCreate(layout.comm(), 3, &m->hgrid);
    HYPRE_StructGridSetExtents(m->hgrid, m->ilower.data(), m->iupper.data());
    HYPRE_Int periodic[3];
    for (std::size_t d = 0; d < 3; ++d) periodic[d] = layout.periodic()[d] ? geom.n[d] : 0;
    HYPRE_StructGridSetPeriodic(m->hgrid, periodic);
    HYPRE_StructGridAssemble(m->hgrid);

    HYPRE_StructStencilCreate(3, stencil_size, &m->stencil);
    for (int e = 0; e < stencil_size; ++e)
        HYPRE_StructStencilSetElement(m->stencil, e, const_cast<HYPRE_Int*>(offsets[e]));

    HYPRE_StructMatrixCreate(layout.comm(), m->hgrid, m->stencil, &m->A);
    HYPRE_StructMatrixSetSymmetric(m->A, 1);
    HYPRE_StructMatrixInitialize(m->A);
    m->b = m->make_vector();
    m->x = m->make_vector();
    m->r = m->make_vector();
}

PressureSolver::~PressureSolver() = default;
PressureSolver::PressureSolver(PressureSolver&&) noexcept = default;
PressureSolver& PressureSolver::operator=(PressureSolver&&) noexcept = default;

bool PressureSolver::singular() const {
    return m->singular;
}
const PressureSolverParams& PressureSolver::params() const {
    return m->params;
}

bool PressureSolver::has_preconditioner() const {
    return m->have_matrix;
}

void PressureSolver::update_coefficients(const std::array<grid::Field, 3>& a) {
    PYROBED_VERIFY(m->have_matrix, "PressureSolver::update_coefficients() before set-up");
    assemble(a);
}

void PressureSolver::set_coefficients(const std::array<grid::Field, 3>& a) {
    assemble(a);
    set_up_solvers();
}

void PressureSolver::assemble(const std::array<grid::Field, 3>& a_in) {
    const grid::Layout& L = m->layout;
    const auto& geom = L.geometry();
    const auto& own = L.owned_cells();
    std::array<grid::Field, 3> a = a_in; // the shared high faces of the block are ghosts here
    for (int d = 0; d < 3; ++d) {
        PYROBED_VERIFY(a[static_cast<std::size_t>(d)].normal_axis() == d,
                       "pressure coefficient " << d << " is not a face field normal to axis " << d);
        grid::exchange(a[static_cast<std::size_t>(d)]);
    }
    std::vector<double> values(m->ncells * stencil_size, 0.0);
    m->boundary_rhs.assign(m->ncells, 0.0);
    int bad = 0;
    std::ostringstream where;
    std::size_t c = 0;
    grid::Field::for_each(own, [&](int i, int j, int k) {
        const grid::Index3 ijk{i, j, k};
        double diag = 0.0;
        for (int d = 0; d < 3; ++d) {
            const auto ad = static_cast<std::size_t>(d);
            const double inv_dx2 = 1.0 / (geom.spacing(d) * geom.spacing(d));
            grid::Index3 up = ijk;
            up[ad] += 1;
            const double a_lo = a[ad](ijk), a_hi = a[ad](up);
            for (int s = 0; s < 2; ++s) {
                const double af = s == 0 ? a_lo : a_hi;
                const bool wall =
                    !L.periodic()[ad] && (s == 0 ? ijk[ad] == 0 : up[ad] == geom.n[ad]);
                const PressureBc& bc = m->bc[ad][static_cast<std::size_t>(s)];
                if (wall && bc.type == PressureBcType::neumann) continue; // no flux, a unused
                if (!(af > 0.0) || !std::isfinite(af)) {
                    if (bad++ == 0)
                        where << "a = " << af << " on the "
                              << "xyz"[d] << " face " << (s == 0 ? "below" : "above") << " cell ("
                              << i << ", " << j << ", " << k << ")";
                    continue;
                }
                const double w = af * inv_dx2;
                if (wall) { // Dirichlet: ghost p_g = 2 p_b - p_c
                    diag += 2.0 * w;
                    m->boundary_rhs[c] += 2.0 * w * bc.value;
                } else {
                    diag += w;
                    if (s == 0) values[c * stencil_size + 1 + ad] = -w;
                }
            }
        }
        // Singular problems: pin cell (0, 0, 0) by doubling its diagonal (as if it had a
        // Dirichlet face with p = 0). With the compatible (mean-free) rhs of solve(), the
        // pinned system's unique solution is the singular one with p_000 = 0: PCG + PFMG on
        // the singular matrix itself can break down (the V-cycle is not exactly consistent).
        if (m->singular && i == 0 && j == 0 && k == 0) diag *= 2.0;
        values[c * stencil_size] = diag;
        ++c;
    });
    int bad_total = bad;
    MPI_Allreduce(MPI_IN_PLACE, &bad_total, 1, MPI_INT, MPI_SUM, L.comm());
    if (bad_total > 0) { // known on every rank: the same error, with the lowest bad rank's face
        std::ostringstream os;
        os << "pressure solver: " << bad_total
           << " face coefficient(s) are not positive and finite";
        const std::string all = os.str();
        if (bad > 0) os << " (rank " << L.rank() << ": " << where.str() << ")";
        raise_agreed(L.comm(), bad > 0 ? os.str() : std::string(), all);
    }
    HYPRE_Int entries[stencil_size] = {0, 1, 2, 3};
    HYPRE_StructMatrixSetBoxValues(m->A, m->ilower.data(), m->iupper.data(), stencil_size, entries,
                                   values.data());
    HYPRE_StructMatrixAssemble(m->A);
}

void PressureSolver::set_up_solvers() {
    m->destroy_solvers();
    const MPI_Comm comm = m->layout.comm();
    HYPRE_StructPCGCreate(comm, &m->pcg);
    HYPRE_StructPCGSetMaxIter(m->pcg, m->params.max_iterations);
    HYPRE_StructPCGSetTol(m->pcg, m->params.tolerance);
    HYPRE_StructPCGSetTwoNorm(m->pcg, 1);
    HYPRE_StructPCGSetRelChange(m->pcg, 0);
    HYPRE_StructPCGSetLogging(m->pcg, 1);
    HYPRE_StructPFMGCreate(comm, &m->pfmg);
    HYPRE_StructPFMGSetMaxIter(m->pfmg, 1); // one V-cycle per PCG iteration
    HYPRE_StructPFMGSetTol(m->pfmg, 0.0);
    HYPRE_StructPFMGSetZeroGuess(m->pfmg);
    // With a periodic axis: Galerkin coarse operators (RAP type 0) with weighted Jacobi
    // smoothing (relax type 1); with a symmetric smoother and A_c = R A P the V-cycle is an
    // SPD preconditioner on any grid. Without one: symmetric red-black Gauss-Seidel (relax
    // type 2), for which hypre's PFMG setup silently takes its non-Galerkin (ParFlow) coarse
    // operators. That V-cycle is not a usable PCG preconditioner once a periodic axis is
    // coarsened to 1 cell while another still has several (8 x 8 x 16 or 4 x 4 x 24 periodic
    // in x, y, Dirichlet top: PCG stagnated at 5e-2 / 2e-7 in 300 iterations or broke down
    // after 2; docs/grid.md), but converges on walled grids, in about one more iteration at
    // less cost per V-cycle (paper bed: -7 % of the pressure task at 1 rank, -14 % at 2).
    const bool any_periodic =
        m->layout.periodic()[0] || m->layout.periodic()[1] || m->layout.periodic()[2];
    HYPRE_StructPFMGSetRAPType(m->pfmg, 0);
    HYPRE_StructPFMGSetRelaxType(m->pfmg, any_periodic ? 1 : 2);
    HYPRE_StructPFMGSetNumPreRelax(m->pfmg, m->params.pfmg_relax_sweeps);
    HYPRE_StructPFMGSetNumPostRelax(m->pfmg, m->params.pfmg_relax_sweeps);
    HYPRE_StructPCGSetPrecond(m->pcg, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, m->pfmg);
    HYPRE_StructPCGSetup(m->pcg, m->A, m->b, m->x);
    m->have_matrix = true;
}

PressureSolveResult PressureSolver::solve(grid::Field& p, const grid::Field& rhs) {
    PYROBED_VERIFY(m->have_matrix, "PressureSolver::solve() before set_coefficients()");
    PYROBED_VERIFY(p.normal_axis() < 0 && rhs.normal_axis() < 0,
                   "pressure and rhs must be cell-centred fields");
    const grid::Layout& L = m->layout;
    const MPI_Comm comm = L.comm();
    const auto& own = L.owned_cells();
    PressureSolveResult res;

    std::vector<double> bv(m->ncells), xv(m->ncells);
    std::size_t c = 0;
    double local_sum = 0.0;
    grid::Field::for_each(own, [&](int i, int j, int k) {
        bv[c] = rhs(i, j, k);
        xv[c] = p(i, j, k);
        local_sum += bv[c];
        ++c;
    });
    if (m->singular) { // compatibility: Σ rhs = 0 is required for a solution
        res.rhs_mean_removed = global_sum(local_sum, comm) / static_cast<double>(m->global_cells);
        for (double& v : bv) v -= res.rhs_mean_removed;
    }
    // A = -∇·(a∇) (positive), so A p = -rhs + Dirichlet terms.
    double bnorm2 = 0.0;
    for (std::size_t n = 0; n < m->ncells; ++n) {
        bv[n] = -bv[n] + m->boundary_rhs[n];
        bnorm2 += bv[n] * bv[n];
    }
    const double bnorm = std::sqrt(global_sum(bnorm2, comm));
    // agreed: the norm is a global sum (a non-finite entry on any rank makes it non-finite on
    // every rank); so is the convergence test below (hypre's and our residual norms are global)
    if (!std::isfinite(bnorm))
        throw NumericalError("pressure solver: the right-hand side is not finite (NaN or Inf)");
    m->set(m->b, bv);
    m->set(m->x, xv);

    const double r0 = m->residual_norm();
    res.initial_relative_residual = bnorm > 0.0 ? r0 / bnorm : r0;
    HYPRE_StructPCGSolve(m->pcg, m->A, m->b, m->x);
    HYPRE_Int iters = 0;
    HYPRE_Real hypre_rel = 0.0;
    HYPRE_StructPCGGetNumIterations(m->pcg, &iters);
    HYPRE_StructPCGGetFinalRelativeResidualNorm(m->pcg, &hypre_rel);
    HYPRE_ClearAllErrors(); // a "not converged" flag is handled below
    res.iterations = static_cast<int>(iters);
    const double rn = m->residual_norm();
    res.relative_residual = bnorm > 0.0 ? rn / bnorm : rn;
    // Converged when hypre's recursive residual met the tolerance; the recomputed residual
    // may differ from it by round-off only (allow 10x before calling it a failure).
    const bool ok = std::isfinite(res.relative_residual) &&
                    (bnorm == 0.0 || (static_cast<double>(hypre_rel) <= m->params.tolerance &&
                                      res.relative_residual <= 10.0 * m->params.tolerance));
    if (!ok) {
        std::ostringstream os;
        os << "pressure solver: PCG+PFMG did not converge: relative residual "
           << res.initial_relative_residual << " -> " << res.relative_residual << " (hypre "
           << hypre_rel << ") after " << res.iterations << " of " << m->params.max_iterations
           << " iterations, tolerance " << m->params.tolerance << ", ||b|| = " << bnorm
           << (m->singular ? ", singular (no Dirichlet face)" : "")
           << "; check the face coefficients and the right-hand side, or raise max_iterations";
        throw NumericalError(os.str());
    }
    m->get(m->x, xv);
    if (m->singular) { // fix the free constant: zero mean
        double s = 0.0;
        for (double v : xv) s += v;
        const double mean = global_sum(s, comm) / static_cast<double>(m->global_cells);
        for (double& v : xv) v -= mean;
    }
    c = 0;
    grid::Field::for_each(own, [&](int i, int j, int k) { p(i, j, k) = xv[c++]; });
    return res;
}

} // namespace pyrobed::fluid
