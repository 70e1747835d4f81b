#include "fluid/gas_solver.hpp"

#include "fluid/convection.hpp"

#include "base/error.hpp"
#include "grid/halo.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

namespace pyrobed::fluid {

namespace {

using grid::same_storage;

/// The interior cell mirrored by ghost cell index g beyond the low (side < 0) or high wall of
/// an axis with n cells (ghost -1 <-> cell 0, ghost n <-> cell n - 1, ...).
constexpr int mirrored_index(int g, int side, int n) {
    return side < 0 ? -1 - g : 2 * n - 1 - g;
}

using grid::axis_index;
using grid::CellBox;
using grid::Field;
using grid::Index3;
using grid::shifted;

/// Calls op(ghost, mirror, c) for every entry c of box (on f's storage): ghost is c's flat
/// index, mirror the flat index of the entry with coordinate mirror_of(c[e]) along e (the
/// other two the same). Flat offsets along rows of x: the ghost layers of a 4-cell-wide bed
/// hold as many entries as its interior.
template <class MirrorOf, class Op>
void for_each_ghost(const Field& f, const CellBox& box, int e, MirrorOf mirror_of, Op op) {
    const auto st = static_cast<std::ptrdiff_t>(f.stride(e));
    for (int k = box.lo[2]; k < box.hi[2]; ++k)
        for (int j = box.lo[1]; j < box.hi[1]; ++j) {
            auto b = static_cast<std::ptrdiff_t>(f.index(box.lo[0], j, k));
            for (int i = box.lo[0]; i < box.hi[0]; ++i, ++b) {
                const Index3 c{i, j, k};
                const int g = c[axis_index(e)];
                op(b, b + (mirror_of(g) - g) * st, c);
            }
        }
}

/// Calls op(face, cell, c) for every entry c of box, with face and cell the flat indices of c
/// on the storage of faces and of cells (x-rows, both advancing by one).
template <class Op>
void for_each_face_and_cell(const Field& faces, const Field& cells, const CellBox& box, Op op) {
    for (int k = box.lo[2]; k < box.hi[2]; ++k)
        for (int j = box.lo[1]; j < box.hi[1]; ++j) {
            auto f = static_cast<std::ptrdiff_t>(faces.index(box.lo[0], j, k));
            auto c = static_cast<std::ptrdiff_t>(cells.index(box.lo[0], j, k));
            for (int i = box.lo[0]; i < box.hi[0]; ++i, ++f, ++c) op(f, c, Index3{i, j, k});
        }
}

/// The discrete continuity of every owned cell c: r = (ε ρ − ε_prev ρ_prev)/Δt
/// + Σ_d (F(c + e_d) − F(c))/h_d − R(c), with the face mass flux F = ρ_face ε_face u on the
/// faces of u (ρ_face, ε_face: the means of the two cells); use(flat index of c, r). Flat
/// offsets along rows of x; the same arithmetic, term by term, as the textbook form.
template <class Use>
void for_each_continuity(const GasState& s, const std::array<Field, 3>& u, const Field* source,
                         double inv_dt, const std::array<double, 3>& h, Use use) {
    const Field& eps = s.eps_f;
    PYROBED_VERIFY(same_storage(eps, s.rho_f) && same_storage(eps, s.eps_f_prev) &&
                       same_storage(eps, s.rho_f_prev) && (!source || same_storage(eps, *source)),
                   "gas continuity: cell fields on different storage");
    const double *E = eps.data(), *R = s.rho_f.data();
    const double *Ep = s.eps_f_prev.data(), *Rp = s.rho_f_prev.data();
    const double* M = source ? source->data() : nullptr;
    std::array<std::ptrdiff_t, 3> cs{}, fs{};
    for (int d = 0; d < 3; ++d) {
        cs[axis_index(d)] = static_cast<std::ptrdiff_t>(eps.stride(d));
        fs[axis_index(d)] = static_cast<std::ptrdiff_t>(u[axis_index(d)].stride(d));
    }
    const CellBox& box = eps.owned();
    for (int k = box.lo[2]; k < box.hi[2]; ++k)
        for (int j = box.lo[1]; j < box.hi[1]; ++j) {
            const auto c0 = static_cast<std::ptrdiff_t>(eps.index(box.lo[0], j, k));
            std::array<const double*, 3> U0{};
            for (int d = 0; d < 3; ++d)
                U0[axis_index(d)] =
                    u[axis_index(d)].data() + u[axis_index(d)].index(box.lo[0], j, k);
            for (int i = box.lo[0]; i < box.hi[0]; ++i) {
                const std::ptrdiff_t di = i - box.lo[0], c = c0 + di;
                double r = (E[c] * R[c] - Ep[c] * Rp[c]) * inv_dt;
                for (int d = 0; d < 3; ++d) {
                    const std::ptrdiff_t sd = cs[axis_index(d)];
                    const double* U = U0[axis_index(d)] + di;
                    r += (0.5 * (R[c] + R[c + sd]) * (0.5 * (E[c] + E[c + sd])) *
                              U[fs[axis_index(d)]] -
                          0.5 * (R[c - sd] + R[c]) * (0.5 * (E[c - sd] + E[c])) * U[0]) /
                         h[axis_index(d)];
                }
                if (M) r -= M[c];
                use(c, r);
            }
        }
}

double reference_pressure(const GasBoundaryConditions& bc) {
    for (int d = 0; d < 3; ++d)
        for (int s : {-1, +1})
            if (bc.at(d, s).type == GasBcType::pressure_outlet) return bc.at(d, s).pressure;
    return 0.0;
}

PressureBcs gauge_bcs(const GasBoundaryConditions& bc) {
    PressureBcs p = pressure_bcs(bc);
    const double ref = reference_pressure(bc);
    for (auto& axis : p)
        for (auto& f : axis)
            if (f.type == PressureBcType::dirichlet) f.value -= ref;
    return p;
}

double allreduce(double v, MPI_Op op, MPI_Comm comm) {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, op, comm);
    return v;
}

} // namespace

std::string describe_time_step(const TimeStepCheck& c) {
    std::ostringstream os;
    os.precision(4);
    os << "gas time step dt = " << c.dt << " s: CFL " << c.cfl << " (limit " << c.cfl_max
       << ", ratio " << c.cfl_ratio << ", largest dt " << c.dt_convective << " s), viscous number "
       << c.viscous_number << " (limit 1, largest dt " << c.dt_viscous << " s)";
    if (c.thermal)
        os << ", thermal diffusion number " << c.thermal_number << " (limit 1, largest dt "
           << c.dt_thermal << " s)";
    if (c.ok()) {
        os << ": within the limits";
    } else {
        const bool conv = c.cfl_ratio >= c.viscous_number && c.cfl_ratio >= c.thermal_number;
        const bool visc = !conv && c.viscous_number >= c.thermal_number;
        double largest = std::min(c.dt_convective, c.dt_viscous);
        if (c.thermal) largest = std::min(largest, c.dt_thermal);
        os << ": exceeds the "
           << (conv   ? "convective (CFL)"
               : visc ? "viscous (explicit diffusion)"
                      : "thermal (explicit heat conduction)")
           << " limit; reduce the fluid time step to at most " << largest << " s";
    }
    return os.str();
}

GasSolver::GasSolver(const grid::Layout& layout, const GasParams& params,
                     const GasBoundaryConditions& bc)
    : m_layout(layout)
    , m_params(params)
    , m_bc(bc)
    , m_p_ref(reference_pressure(bc))
    , m_psolve((validate(params, bc, layout.geometry(), layout.periodic()), layout), gauge_bcs(bc),
               params.pressure) {
    if (layout.ghost_width() < 2)
        throw InputError("gas solver: the grid layout needs at least 2 ghost layers (has " +
                         std::to_string(layout.ghost_width()) + ")");
    for (int d = 0; d < 3; ++d) {
        m_mass_flux[axis_index(d)] = Field(layout, grid::face_stagger(d));
        m_ustar[axis_index(d)] = Field(layout, grid::face_stagger(d));
        m_coef[axis_index(d)] = Field(layout, grid::face_stagger(d), 1.0);
    }
    m_rhs = Field(layout, grid::Stagger::cell);
    m_p_gauge = Field(layout, grid::Stagger::cell);
    for (const MassInletPatch& p : m_bc.mass_inlets)
        m_patch_faces.push_back(patch_faces(p, layout.geometry()));
    if (m_params.thermal()) m_energy.emplace(layout, m_params, m_bc);
    if (m_params.species) m_species.emplace(layout, m_params, m_bc);
}

void GasSolver::set_mass_inlet_flow(std::size_t patch, double mass_flow) {
    PYROBED_VERIFY(patch < m_bc.mass_inlets.size(), "set_mass_inlet_flow: no such patch");
    PYROBED_VERIFY(mass_flow >= 0.0 && std::isfinite(mass_flow),
                   "set_mass_inlet_flow: the mass flow must be finite and >= 0");
    m_bc.mass_inlets[patch].mass_flow = mass_flow;
}

void GasSolver::set_inlet_velocity(int axis, int side, double velocity) {
    GasFaceBc& bc = m_bc.at(axis, side);
    PYROBED_VERIFY(bc.type == GasBcType::velocity_inlet,
                   "set_inlet_velocity on a face that is not a velocity inlet");
    bc.velocity = velocity;
}

void GasSolver::set_dt(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt))
        throw InputError("gas phase: time step dt = " + std::to_string(dt) +
                         " s must be positive and finite");
    m_params.dt = dt;
}

GasState GasSolver::make_state(double eps_f, double pressure) const {
    if (m_energy) {
        GasState s =
            make_gas_state(m_layout, m_energy->density(m_params.temperature), eps_f, pressure);
        s.temperature = Field(m_layout, grid::Stagger::cell, m_params.temperature);
        if (m_species) m_species->add_fields(s); // pure N2: the density above is the mixture's
        complete_ghosts(s);
        return s;
    }
    GasState s = make_gas_state(m_layout, m_params.density(), eps_f, pressure);
    complete_ghosts(s);
    return s;
}

// ---- boundary conditions in the wall ghosts ----

void GasSolver::mirror_cell(Field& f, bool pressure, double offset) const {
    const auto& n = m_layout.geometry().n;
    double* F = f.data();
    for (int e = 0; e < 3; ++e)
        for (int side : {-1, +1}) {
            if (!f.layout().at_wall(e, side)) continue;
            const GasFaceBc& bc = m_bc.at(e, side);
            const bool dirichlet = pressure && bc.type == GasBcType::pressure_outlet;
            const double twice_b = 2.0 * (bc.pressure - offset);
            CellBox box = f.allocated();
            const int ne = n[axis_index(e)];
            if (side < 0)
                box.hi[axis_index(e)] = 0;
            else
                box.lo[axis_index(e)] = ne;
            for_each_ghost(
                f, box, e, [&](int g) { return mirrored_index(g, side, ne); },
                [&](std::ptrdiff_t gc, std::ptrdiff_t mc, const Index3&) {
                    F[gc] = dirichlet ? twice_b - F[mc] : F[mc];
                });
        }
}

void GasSolver::mirror_face(Field& f) const {
    const auto& n = m_layout.geometry().n;
    const int d = f.normal_axis();
    double* F = f.data();
    for (int e = 0; e < 3; ++e)
        for (int side : {-1, +1}) {
            if (!f.layout().at_wall(e, side)) continue;
            const GasBcType type = m_bc.at(e, side).type;
            const int ne = n[axis_index(e)];
            CellBox box = f.allocated();
            if (e == d) { // normal component: ghost faces beyond the wall face fw
                const int fw = side < 0 ? 0 : ne;
                if (side < 0)
                    box.hi[axis_index(e)] = 0;
                else
                    box.lo[axis_index(e)] = ne + 1;
                const auto st = static_cast<std::ptrdiff_t>(f.stride(e));
                const bool outlet = type == GasBcType::pressure_outlet;
                for_each_ghost(
                    f, box, e, [&](int g) { return 2 * fw - g; },
                    [&](std::ptrdiff_t gc, std::ptrdiff_t mc, const Index3& c) {
                        const double wall = F[gc + (fw - c[axis_index(e)]) * st];
                        // outlet: zero normal gradient; walls and inlets: odd about the wall
                        F[gc] = outlet ? wall : 2.0 * wall - F[mc];
                    });
            } else { // tangential component: ghost cells beyond the wall
                const bool odd =
                    type == GasBcType::no_slip_wall || type == GasBcType::velocity_inlet;
                const bool patches = type == GasBcType::free_slip_wall && !m_patch_faces.empty();
                if (side < 0)
                    box.hi[axis_index(e)] = 0;
                else
                    box.lo[axis_index(e)] = ne;
                for_each_ghost(
                    f, box, e, [&](int g) { return mirrored_index(g, side, ne); },
                    [&](std::ptrdiff_t gc, std::ptrdiff_t mc, const Index3& c) {
                        F[gc] = odd || (patches && on_patch(e, side, d, c)) ? -F[mc] : F[mc];
                    });
            }
        }
}

bool GasSolver::on_patch(int wall_axis, int side, int component, const Index3& ghost) const {
    // A tangential ghost of a free-slip wall is odd (u = 0 on the wall) where it lies on a
    // patch: its cell index in [first, last) or, along its own axis, its face index touching a
    // patch face, first <= i <= last.
    const auto& geom = m_layout.geometry();
    for (std::size_t q = 0; q < m_patch_faces.size(); ++q) {
        const MassInletPatch& p = m_bc.mass_inlets[q];
        if (p.axis != wall_axis || p.side != side) continue;
        const PatchFaces& pf = m_patch_faces[q];
        bool inside = true;
        for (std::size_t t = 0; t < 2; ++t) {
            const int e = pf.axis[t], ne = geom.n[axis_index(e)];
            int i = ghost[axis_index(e)];
            if (m_layout.periodic()[axis_index(e)]) i = ((i % ne) + ne) % ne;
            inside =
                inside && i >= pf.first[t] && (e == component ? i <= pf.last[t] : i < pf.last[t]);
        }
        if (inside) return true;
    }
    return false;
}

void GasSolver::apply_velocity_bcs(GasState& s) const {
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    for (int d = 0; d < 3; ++d) {
        Field& u = s.u[axis_index(d)];
        for (int side : {-1, +1}) {
            if (!m_layout.at_wall(d, side)) continue;
            const GasFaceBc& bc = m_bc.at(d, side);
            if (bc.type == GasBcType::pressure_outlet) continue; // computed by the step
            const int fw = side < 0 ? 0 : n[axis_index(d)];
            const int cell = side < 0 ? 0 : n[axis_index(d)] - 1;
            const double into = side < 0 ? 1.0 : -1.0;
            CellBox box = m_layout.owned_faces(d);
            box.lo[axis_index(d)] = fw;
            box.hi[axis_index(d)] = fw + 1;
            const bool inlet = bc.type == GasBcType::velocity_inlet;
            if (inlet && m_energy) {
                // thermal: the superficial velocity U at the inlet temperature, mass flux
                // ρ(T_in) U = (ρ_f ε_f)_face u with the boundary cell's ρ_f ε_f
                const double rho_in =
                    m_species ? m_species->density(bc.temperature,
                                                   m_species->molar_mass_of(bc.mass_fractions))
                              : m_energy->density(bc.temperature);
                Field::for_each(box, [&](int i, int j, int k) {
                    Index3 c{i, j, k};
                    c[axis_index(d)] = cell;
                    u(i, j, k) = into * (rho_in * bc.velocity) / (s.rho_f(c) * s.eps_f(c));
                });
            } else {
                Field::for_each(box, [&](int i, int j, int k) {
                    Index3 c{i, j, k};
                    c[axis_index(d)] = cell;
                    u(i, j, k) = inlet ? into * bc.velocity / s.eps_f(c) : 0.0;
                });
            }
            // Mass-inlet patches: each of the N faces carries G = ṁ / (N A_face), and
            // u_n = G / (ρ_f ε_f) of the boundary cell, which is exactly the (ρ_f ε_f)_face of
            // the fluxes (average with the mirrored ghost), so Σ ρ_f ε_f u_n A_face = ṁ.
            const double area = geom.cell_volume() / geom.spacing(d);
            for (std::size_t q = 0; q < m_patch_faces.size(); ++q) {
                const MassInletPatch& p = m_bc.mass_inlets[q];
                if (p.axis != d || p.side != side) continue;
                const PatchFaces& pf = m_patch_faces[q];
                CellBox pb = box; // the owned faces of the patch
                for (std::size_t t = 0; t < 2; ++t) {
                    const auto e = axis_index(pf.axis[t]);
                    pb.lo[e] = std::max(pb.lo[e], pf.first[t]);
                    pb.hi[e] = std::min(pb.hi[e], pf.last[t]);
                }
                const double G = p.mass_flow / (static_cast<double>(pf.count()) * area);
                Field::for_each(pb, [&](int i, int j, int k) {
                    Index3 c{i, j, k};
                    c[axis_index(d)] = cell;
                    u(i, j, k) = into * G / (s.rho_f(c) * s.eps_f(c));
                });
            }
        }
        grid::exchange(u);
        mirror_face(u);
    }
}

void GasSolver::complete_ghosts(GasState& s) const {
    for (Field* f : {&s.eps_f, &s.eps_f_prev, &s.rho_f, &s.rho_f_prev}) {
        grid::exchange(*f);
        mirror_cell(*f, false);
    }
    grid::exchange(s.p);
    mirror_cell(s.p, true);
    apply_velocity_bcs(s);
    if (m_energy) {
        PYROBED_VERIFY(s.thermal(), "gas solver (thermal model): the state has no temperature");
        m_energy->complete_ghosts(s.temperature);
    }
    if (m_species) m_species->complete_ghosts(s);
}

void GasSolver::cell_to_faces(Field& cell, std::array<Field, 3>& faces) const {
    grid::exchange(cell);
    mirror_cell(cell, false);
    for (int d = 0; d < 3; ++d) {
        Field& f = faces[axis_index(d)];
        if (f.size() == 0 || f.normal_axis() != d) f = Field(m_layout, grid::face_stagger(d));
        Field::for_each(f.owned(), [&](int i, int j, int k) {
            const Index3 c{i, j, k};
            f(c) = 0.5 * (cell(shifted(c, d, -1)) + cell(c));
        });
    }
}

// ---- the step ----

bool GasSolver::is_fixed_face(int d, const Index3& c) const {
    // a boundary face whose normal velocity is set (walls, inlets), not computed
    if (m_layout.periodic()[axis_index(d)]) return false;
    const int n = m_layout.geometry().n[axis_index(d)];
    if (c[axis_index(d)] == 0) return m_bc.at(d, -1).type != GasBcType::pressure_outlet;
    if (c[axis_index(d)] == n) return m_bc.at(d, +1).type != GasBcType::pressure_outlet;
    return false;
}

GasStepReport GasSolver::step(GasState& s, const CouplingInputs& in) {
    predict(s, in);
    const PressureSolveResult pressure = project(s);
    GasStepReport report = correct(s, in);
    report.pressure = pressure;
    return report;
}

void GasSolver::predict(GasState& s, const CouplingInputs& in) {
    complete_ghosts(s);
    if (m_energy) {
        // the energy predictor first, with the fluxes of u^n: T*, then ρ^{n+1} = p_th M/(R T*)
        // and the prescribed normal velocities (inlets, patches) for the new ρ; correct()
        // makes T^{n+1} with the new fluxes (gas_energy.hpp)
        if (m_species) {
            // species: the tar cracking over the step (its heat joins Q_p), then the mixture of
            // the cracked composition for the energy equation and the density
            m_species->crack(s, m_params.dt);
            m_species->update_mixture(s);
            const MixtureFields mix{&m_species->heat_capacity(), &m_species->conductivity(),
                                    m_species->cracking_heat()};
            m_energy->predict(s, in.heat_source, m_params.dt, mix);
            const Field& T = s.temperature;
            const Field& M = m_species->molar_mass();
            Field::for_each(s.rho_f.owned(), [&](int i, int j, int k) {
                s.rho_f(i, j, k) = m_species->density(T(i, j, k), M(i, j, k));
            });
        } else {
            m_energy->predict(s, in.heat_source, m_params.dt);
            const Field& T = s.temperature;
            Field::for_each(s.rho_f.owned(), [&](int i, int j, int k) {
                s.rho_f(i, j, k) = m_energy->density(T(i, j, k));
            });
        }
        grid::exchange(s.rho_f);
        mirror_cell(s.rho_f, false);
        apply_velocity_bcs(s);
    }
    const auto& geom = m_layout.geometry();
    // the spacings once (geom.spacing() divides; a store to a field might alias geom for the
    // compiler, so it would divide again at every use)
    const std::array<double, 3> h{geom.spacing(0), geom.spacing(1), geom.spacing(2)};
    // and their reciprocals: the momentum stencil has ~25 quotients by a spacing per face,
    // which as divisions were a third of the predictor's time
    const std::array<double, 3> inv_h{1.0 / h[0], 1.0 / h[1], 1.0 / h[2]};
    const double dt = m_params.dt, mu = m_params.viscosity;
    const Field* mix_mu = m_species ? &m_species->viscosity() : nullptr;
    PYROBED_VERIFY(!mix_mu || same_storage(*mix_mu, s.eps_f),
                   "gas predictor: mixture viscosity on other storage");
    const ConvectionScheme scheme = m_params.convection;
    const Field& eps = s.eps_f;
    const Field& rho = s.rho_f;

    // Mass fluxes of the previous step, G = (ρ ε)_face u^n, on every stored face with both
    // cells stored (the convecting fluxes of the momentum control volumes).
    PYROBED_VERIFY(same_storage(s.rho_f_prev, s.eps_f_prev), "gas predictor: ρ, ε storage");
    for (int d = 0; d < 3; ++d) {
        PYROBED_VERIFY(same_storage(s.u[axis_index(d)], m_mass_flux[axis_index(d)]),
                       "gas predictor: mass flux storage");
        Field& G = m_mass_flux[axis_index(d)];
        const Field& u = s.u[axis_index(d)];
        G.fill(0.0);
        CellBox b = G.allocated();
        b.lo[axis_index(d)] += 1;
        b.hi[axis_index(d)] -= 1;
        // flat offsets along rows: G shares u's storage, ρ and ε the cells' (checked below)
        const double *R = s.rho_f_prev.data(), *E = s.eps_f_prev.data(), *U = u.data();
        double* Gd = G.data();
        const auto cd = static_cast<std::ptrdiff_t>(s.eps_f_prev.stride(d));
        for_each_face_and_cell(
            G, s.eps_f_prev, b, [&](std::ptrdiff_t f, std::ptrdiff_t c, const Index3&) {
                Gd[f] = 0.5 * (R[c - cd] + R[c]) * (0.5 * (E[c - cd] + E[c])) * U[f];
            });
    }

    auto fixed_face = [&](int d, const Index3& c) { return is_fixed_face(d, c); };

    // Predictor: u* and the face coefficients a of the pressure equation. The stencil reads
    // go through flat offsets from the face (F[o] is F at the face shifted by o, o a sum of
    // ±strides): the fields of one stagger share their layout (checked), so one index per
    // stagger and face replaces some eighty index computations. The arithmetic is the
    // textbook form's, term by term, with products by 1/h for the quotients by h.
    std::array<std::array<std::ptrdiff_t, 3>, 3> fs{}; // fs[e][a]: stride along a, face_e
    std::array<std::ptrdiff_t, 3> cs{};                // stride along a, cell fields
    for (int e = 0; e < 3; ++e)
        for (int q = 0; q < 3; ++q) {
            fs[axis_index(e)][axis_index(q)] =
                static_cast<std::ptrdiff_t>(s.u[axis_index(e)].stride(q));
            cs[axis_index(q)] = static_cast<std::ptrdiff_t>(eps.stride(q));
        }
    for (int e = 0; e < 3; ++e)
        PYROBED_VERIFY(same_storage(s.u[axis_index(e)], m_mass_flux[axis_index(e)]) &&
                           same_storage(s.u[axis_index(e)], m_ustar[axis_index(e)]) &&
                           same_storage(s.u[axis_index(e)], m_coef[axis_index(e)]) &&
                           same_storage(eps, rho),
                       "gas predictor: fields of one stagger on different storage");
    for (int d = 0; d < 3; ++d) {
        const Field& ux = s.u[axis_index(d)];
        Field& us = m_ustar[axis_index(d)];
        Field& a = m_coef[axis_index(d)];
        const double inv_hd = inv_h[axis_index(d)];
        const double gd = m_params.gravity[d];
        const Field* K = in.drag_coefficient ? &(*in.drag_coefficient)[axis_index(d)] : nullptr;
        const Field* S = in.drag_source ? &(*in.drag_source)[axis_index(d)] : nullptr;
        const auto& su = fs[axis_index(d)]; // strides of the d-faces
        // with_mixture: the species' per-cell μ (a compile-time branch, so that the constant-μ
        // loop stays the arithmetic it was: -march=native contracts products into FMAs per
        // expression, and a run-time choice of μ changed those contractions)
        auto predict_faces = [&](auto with_mixture) {
            Field::for_each(us.owned(), [&](int i, int j, int k) {
                const Index3 c{i, j, k};
                if (fixed_face(d, c)) {
                    us(c) = ux(c);
                    a(c) = 1.0; // not used (Neumann face)
                    return;
                }
                // the face c of every stagger, and the cell c
                const double* U = ux.data() + ux.index(i, j, k);
                const double* E = eps.data() + eps.index(i, j, k);
                const double* R = rho.data() + (E - eps.data());
                // species: the mixture viscosity per cell
                [[maybe_unused]] const double* MU =
                    with_mixture ? mix_mu->data() + (E - eps.data()) : nullptr;
                std::array<const double*, 3> Ue{}, Ge{};
                for (int e = 0; e < 3; ++e) {
                    const std::size_t at = s.u[axis_index(e)].index(i, j, k);
                    Ue[axis_index(e)] = s.u[axis_index(e)].data() + at;
                    Ge[axis_index(e)] = m_mass_flux[axis_index(e)].data() + at;
                }
                const std::ptrdiff_t cd = cs[axis_index(d)];
                // τ_dd ε at cell q = c + shift e_d (shift 0 or -1), with ∇·u at q
                auto tau_normal = [&](std::ptrdiff_t shift) {
                    double div = 0.0;
                    for (int e = 0; e < 3; ++e) {
                        const std::ptrdiff_t qe =
                            shift * fs[axis_index(e)][axis_index(d)]; // q on the e-faces
                        div += (Ue[axis_index(e)][qe + fs[axis_index(e)][axis_index(e)]] -
                                Ue[axis_index(e)][qe]) *
                               inv_h[axis_index(e)];
                    }
                    const std::ptrdiff_t qc = shift * cs[axis_index(d)],
                                         qu = shift * su[axis_index(d)];
                    if constexpr (decltype(with_mixture)::value)
                        return E[qc] * MU[qc] *
                               (2.0 * (U[qu + su[axis_index(d)]] - U[qu]) * inv_hd -
                                (2.0 / 3.0) * div);
                    else
                        return E[qc] * mu *
                               (2.0 * (U[qu + su[axis_index(d)]] - U[qu]) * inv_hd -
                                (2.0 / 3.0) * div);
                };
                const double u0 = U[0];
                const double ef = 0.5 * (E[-cd] + E[0]), rf = 0.5 * (R[-cd] + R[0]), m = ef * rf;
                double conv = 0.0, visc = 0.0;
                for (int e = 0; e < 3; ++e) {
                    const double inv_he = inv_h[axis_index(e)];
                    const double* G = Ge[axis_index(e)];
                    const auto& sg = fs[axis_index(e)]; // strides of the e-faces
                    const std::ptrdiff_t ue_ = su[axis_index(e)];
                    double phi_up, phi_lo;
                    if (e == d) {
                        phi_up = 0.5 * (G[0] + G[sg[axis_index(d)]]);
                        phi_lo = 0.5 * (G[-sg[axis_index(d)]] + G[0]);
                    } else {
                        phi_up = 0.5 *
                                 (G[sg[axis_index(e)]] + G[-sg[axis_index(d)] + sg[axis_index(e)]]);
                        phi_lo = 0.5 * (G[0] + G[-sg[axis_index(d)]]);
                    }
                    const double vm2 = U[-2 * ue_], vm1 = U[-ue_];
                    const double vp1 = U[ue_], vp2 = U[2 * ue_];
                    const double fu = face_value(scheme, phi_up, vm1, u0, vp1, vp2);
                    const double fl = face_value(scheme, phi_lo, vm2, vm1, u0, vp1);
                    conv += (phi_up * (fu - u0) - phi_lo * (fl - u0)) * inv_he;

                    if (e == d) {
                        visc += (tau_normal(0) - tau_normal(-1)) * inv_hd;
                    } else {
                        const double* Uo = Ue[axis_index(e)];
                        const std::ptrdiff_t ce = cs[axis_index(e)];
                        // ε τ_de at the d-e edge of the d-face q: offsets of q for the cell
                        // fields (qc), the d-faces (qu) and the e-faces (qo)
                        auto tau_shear = [&](std::ptrdiff_t qc, std::ptrdiff_t qu,
                                             std::ptrdiff_t qo) {
                            const std::ptrdiff_t qdc = qc - cd; // qd = q - e_d
                            const double ee = 0.25 * (E[qc] + E[qdc] + E[qc - ce] + E[qdc - ce]);
                            if constexpr (decltype(with_mixture)::value) {
                                const double me =
                                    0.25 * (MU[qc] + MU[qdc] + MU[qc - ce] + MU[qdc - ce]);
                                return ee * me *
                                       ((U[qu] - U[qu - ue_]) * inv_he +
                                        (Uo[qo] - Uo[qo - sg[axis_index(d)]]) * inv_hd);
                            } else
                                return ee * mu *
                                       ((U[qu] - U[qu - ue_]) * inv_he +
                                        (Uo[qo] - Uo[qo - sg[axis_index(d)]]) * inv_hd);
                        };
                        visc +=
                            (tau_shear(ce, ue_, sg[axis_index(e)]) - tau_shear(0, 0, 0)) * inv_he;
                    }
                }
                const double kf = K ? (*K)(c) : 0.0;
                const double sf = S ? (*S)(c) : 0.0;
                const double denom = m + dt * kf;
                const double inv_denom = 1.0 / denom;
                us(c) = (m * u0 + dt * (-conv + visc + m * gd + sf)) * inv_denom;
                a(c) = rf * ef * ef * dt * inv_denom;
            });
        };
        if (mix_mu)
            predict_faces(std::true_type{});
        else
            predict_faces(std::false_type{});
        grid::exchange(us);
    }

    // Pressure equation: ∇·(a∇p) = ∇·(ρ ε u*) + ∂(ερ)/∂t − R_f.
    const double inv_dt = 1.0 / dt;
    PYROBED_VERIFY(same_storage(m_rhs, eps), "gas predictor: rhs on other storage");
    double* rhs = m_rhs.data();
    for_each_continuity(s, m_ustar, in.mass_source, inv_dt, h,
                        [&](std::ptrdiff_t c, double r) { rhs[c] = r; });
}

PressureSolveResult GasSolver::project(GasState& s) {
    // a new PFMG hierarchy every preconditioner_every steps (counted from step 0, so a resumed
    // run refreshes when the uninterrupted one would); in between only the matrix changes
    const int every = m_params.pressure.preconditioner_every;
    if (every <= 1 || s.step % every == 0) {
        m_psolve.set_coefficients(m_coef);
        if (every > 1) s.preconditioner_a = m_coef;
    } else {
        // after a restart or a move to new blocks: the hierarchy of the last refresh
        if (!m_psolve.has_preconditioner()) m_psolve.set_coefficients(s.preconditioner_a);
        m_psolve.update_coefficients(m_coef);
    }
    Field::for_each(s.p.owned(),
                    [&](int i, int j, int k) { m_p_gauge(i, j, k) = s.p(i, j, k) - m_p_ref; });
    const PressureSolveResult result = m_psolve.solve(m_p_gauge, m_rhs);
    Field::for_each(s.p.owned(),
                    [&](int i, int j, int k) { s.p(i, j, k) = m_p_gauge(i, j, k) + m_p_ref; });
    grid::exchange(s.p);
    mirror_cell(s.p, true);
    grid::exchange(m_p_gauge);
    mirror_cell(m_p_gauge, true, m_p_ref);
    return result;
}

GasStepReport GasSolver::correct(GasState& s, const CouplingInputs& in) {
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const std::array<double, 3> h{geom.spacing(0), geom.spacing(1), geom.spacing(2)}; // once
    const double dt = m_params.dt;
    const double inv_dt = 1.0 / dt;
    const Field& eps = s.eps_f;
    const Field& rho = s.rho_f;
    auto favg = [](const Field& f, const Index3& c, int d) {
        return 0.5 * (f(shifted(c, d, -1)) + f(c));
    };
    auto fixed_face = [&](int d, const Index3& c) { return is_fixed_face(d, c); };

    // Correction on the computed faces with ∇(p - p_ref): the differences of the absolute p
    // (~1e5 Pa) would lose ~1e-11 Pa, i.e. 1e-12 of the outlet mass flow. Boundary values and
    // ghosts after.
    for (int d = 0; d < 3; ++d) {
        Field& u = s.u[axis_index(d)];
        const Field& us = m_ustar[axis_index(d)];
        const Field& a = m_coef[axis_index(d)];
        const double dxd = h[axis_index(d)];
        PYROBED_VERIFY(same_storage(u, us) && same_storage(u, a) && same_storage(eps, rho) &&
                           same_storage(eps, m_p_gauge),
                       "gas corrector: fields of one stagger on different storage");
        // flat offsets along rows (the cell below face c is one stride down)
        const double *US = us.data(), *A = a.data(), *R = rho.data(), *E = eps.data();
        const double* P = m_p_gauge.data();
        double* U = u.data();
        const auto cd = static_cast<std::ptrdiff_t>(eps.stride(d));
        for_each_face_and_cell(
            u, eps, u.owned(), [&](std::ptrdiff_t f, std::ptrdiff_t c, const Index3& q) {
                if (fixed_face(d, q)) return;
                const double m = 0.5 * (R[c - cd] + R[c]) * (0.5 * (E[c - cd] + E[c]));
                U[f] = US[f] - A[f] / m * (P[c] - P[c - cd]) / dxd;
            });
    }
    apply_velocity_bcs(s);
    // species: Y_tar, Y_gas with the new fluxes and (ε_f ρ_f)^{n+1} (species.hpp)
    SpeciesBudget species;
    if (m_species) species = m_species->transport(s, in.species_source, dt);
    // energy: T^{n+1} with the same fluxes and (ε_f ρ_f)^{n+1} (gas_energy.hpp)
    if (m_energy) {
        SpeciesEnthalpy se;
        if (m_species) {
            const SpeciesEnthalpyFlows& fl = m_species->enthalpy_flows();
            se.start = {&m_species->heat_capacity(), &m_species->conductivity(),
                        m_species->cracking_heat()};
            se.composition_heat = m_species->cracking_composition_heat();
            se.face_heat_capacity = &fl.face_heat_capacity;
            se.diffusion_heat_flow = &fl.diffusion_heat_flow;
            se.heat_capacity = &fl.heat_capacity;
            se.source_heat_capacity = &fl.source_heat_capacity;
        }
        m_heat = m_energy->correct(s, in.heat_source, in.mass_source, dt, se);
    }

    // Diagnostics: the discrete continuity residual and the net outflow.
    double worst = 0.0;
    {
        const double *E = eps.data(), *R = rho.data();
        for_each_continuity(s, s.u, in.mass_source, inv_dt, h, [&](std::ptrdiff_t c, double r) {
            worst = std::max(worst, std::abs(r) * dt / (E[c] * R[c]));
        });
    }
    double outflow = 0.0;
    for (int d = 0; d < 3; ++d)
        for (int side : {-1, +1}) {
            if (!m_layout.at_wall(d, side)) continue;
            const double area = geom.cell_volume() / h[axis_index(d)];
            CellBox box = m_layout.owned_faces(d);
            const int fw = side < 0 ? 0 : n[axis_index(d)];
            box.lo[axis_index(d)] = fw;
            box.hi[axis_index(d)] = fw + 1;
            Field::for_each(box, [&](int i, int j, int k) {
                const Index3 c{i, j, k};
                outflow += side * favg(rho, c, d) * favg(eps, c, d) * s.u[axis_index(d)](c) * area;
            });
        }
    const MPI_Comm comm = m_layout.comm();
    GasStepReport report;
    report.continuity_residual = allreduce(worst, MPI_MAX, comm);
    report.net_outflow = allreduce(outflow, MPI_SUM, comm);
    if (m_energy) report.heat = m_heat;
    report.species = species;

    s.eps_f_prev = s.eps_f;
    s.rho_f_prev = s.rho_f;
    s.time += dt;
    ++s.step;
    return report;
}

TimeStepCheck GasSolver::check_time_step(const GasState& s) const {
    const auto& geom = m_layout.geometry();
    double cfl = 0.0, rho_min = std::numeric_limits<double>::infinity();
    Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        const Index3 c{i, j, k};
        double v = 0.0;
        for (int d = 0; d < 3; ++d) {
            const Field& u = s.u[axis_index(d)];
            v += std::max(std::abs(u(c)), std::abs(u(shifted(c, d, 1)))) / geom.spacing(d);
        }
        cfl = std::max(cfl, v);
        rho_min = std::min(rho_min, s.rho_f(c));
    });
    const MPI_Comm comm = m_layout.comm();
    TimeStepCheck t;
    t.dt = m_params.dt;
    const double rate = allreduce(cfl, MPI_MAX, comm); // 1/s
    rho_min = allreduce(rho_min, MPI_MIN, comm);
    t.cfl = rate * t.dt;
    t.cfl_max = m_params.cfl_max;
    t.cfl_ratio = t.cfl / t.cfl_max;
    t.dt_convective = rate > 0.0 ? t.cfl_max / rate : std::numeric_limits<double>::infinity();
    double inv2 = 0.0;
    for (int d = 0; d < 3; ++d) inv2 += 1.0 / (geom.spacing(d) * geom.spacing(d));
    const double nu = m_params.viscosity / rho_min;
    t.viscous_number = 2.0 * nu * t.dt * inv2;
    t.dt_viscous = 1.0 / (2.0 * nu * inv2);
    if (m_energy) {
        const MixtureProperties& mix = m_energy->mixture();
        double alpha = mix.conductivity / (rho_min * mix.heat_capacity);
        if (m_species) {
            // species diffusion has the same explicit limit: the larger of α and D(T_max)
            double t_max = 0.0;
            Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
                t_max = std::max(t_max, s.temperature(i, j, k));
            });
            t_max = allreduce(t_max, MPI_MAX, comm);
            alpha = std::max(alpha, m_species->params().diffusivity_at(t_max));
        }
        t.thermal = true;
        t.thermal_number = 2.0 * alpha * t.dt * inv2;
        t.dt_thermal =
            alpha > 0.0 ? 1.0 / (2.0 * alpha * inv2) : std::numeric_limits<double>::infinity();
    }
    return t;
}

double GasSolver::gas_enthalpy(const GasState& s) const {
    PYROBED_VERIFY(m_energy, "gas_enthalpy: the gas model is not thermal");
    return m_species ? m_species->enthalpy(s) : m_energy->enthalpy(s);
}

double GasSolver::species_mass(const GasState& s, std::size_t k) const {
    PYROBED_VERIFY(m_species && k < transported_species, "species_mass: no such gas species");
    return m_species->species_mass(s, k);
}

double GasSolver::gas_mass(const GasState& s) const {
    double m = 0.0;
    Field::for_each(s.eps_f.owned(),
                    [&](int i, int j, int k) { m += s.eps_f(i, j, k) * s.rho_f(i, j, k); });
    return allreduce(m, MPI_SUM, m_layout.comm()) * m_layout.geometry().cell_volume();
}

} // namespace pyrobed::fluid
