#include "fluid/gas_energy.hpp"

#include "fluid/convection.hpp"

#include "base/error.hpp"
#include "grid/halo.hpp"

#include <mpi.h>

#include <array>
#include <initializer_list>
#include <utility>

namespace pyrobed::fluid {

namespace {

using grid::axis_index;
using grid::CellBox;
using grid::Field;
using grid::Index3;
using grid::same_storage;
using grid::shifted;

} // namespace

GasEnergy::GasEnergy(const grid::Layout& layout, const GasParams& params,
                     const GasBoundaryConditions& bc)
    : m_layout(layout)
    , m_bc(bc)
    , m_scheme(params.convection)
    , m_p_thermo(params.p_thermo)
    , m_t_ref(params.temperature)
    , m_start(layout, grid::Stagger::cell)
    , m_start_enthalpy(layout, grid::Stagger::cell, 0.0) {
    const GasSpecies carrier{"N2", params.molar_mass, params.heat_capacity, params.viscosity,
                             params.conductivity};
    const double y = 1.0;
    m_mixture = mixture_properties({&carrier, 1}, {&y, 1});
    for (const MassInletPatch& p : m_bc.mass_inlets)
        m_patch_faces.push_back(patch_faces(p, layout.geometry()));
}

GasEnergy::FaceCondition GasEnergy::face_condition(int d, int side, const Index3& c) const {
    const GasFaceBc& bc = m_bc.at(d, side);
    switch (bc.type) {
    case GasBcType::velocity_inlet:
        return {true, true, bc.temperature};
    case GasBcType::no_slip_wall:
    case GasBcType::free_slip_wall: {
        const auto& geom = m_layout.geometry();
        for (std::size_t q = 0; q < m_patch_faces.size(); ++q) {
            const MassInletPatch& p = m_bc.mass_inlets[q];
            if (p.axis != d || p.side != side) continue;
            const PatchFaces& pf = m_patch_faces[q];
            bool inside = true;
            for (std::size_t t = 0; t < 2; ++t) {
                const int e = pf.axis[t], ne = geom.n[axis_index(e)];
                int i = c[axis_index(e)];
                if (m_layout.periodic()[axis_index(e)]) i = ((i % ne) + ne) % ne;
                inside = inside && i >= pf.first[t] && i < pf.last[t];
            }
            if (inside) return {true, true, p.temperature};
        }
        if (bc.thermal == WallThermal::fixed) return {true, false, bc.temperature};
        return {};
    }
    default: // pressure outlet: zero gradient; periodic: not a domain face
        return {};
    }
}

void GasEnergy::complete_ghosts(Field& T) const {
    grid::exchange(T);
    const auto& n = m_layout.geometry().n;
    for (int e = 0; e < 3; ++e)
        for (int side : {-1, +1}) {
            if (!T.layout().at_wall(e, side)) continue;
            const int ne = n[axis_index(e)];
            CellBox box = T.allocated();
            if (side < 0)
                box.hi[axis_index(e)] = 0;
            else
                box.lo[axis_index(e)] = ne;
            Field::for_each(box, [&](int i, int j, int k) {
                const Index3 g{i, j, k};
                Index3 m = g; // the mirrored interior cell
                m[axis_index(e)] = side < 0 ? -1 - g[axis_index(e)] : 2 * ne - 1 - g[axis_index(e)];
                const FaceCondition fc = face_condition(e, side, g);
                T(g) = fc.dirichlet ? 2.0 * fc.temperature - T(m) : T(m);
            });
        }
}

template <class CellFn>
void GasEnergy::sweep(const GasState& s, const Field& rho, const Field& eps, const Field& T,
                      const MixtureFields& mixture, const SpeciesEnthalpy* species,
                      CellFn&& fn) const {
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const auto& periodic = m_layout.periodic();
    const double vol = geom.cell_volume();
    const std::array<double, 3> h{geom.spacing(0), geom.spacing(1), geom.spacing(2)};
    const std::array<double, 3> area{vol / h[0], vol / h[1], vol / h[2]};
    const double t_ref = m_t_ref, cp = m_mixture.heat_capacity, k = m_mixture.conductivity;
    // per-cell mixture (species): k of a face the mean of its two cells; c_p of a face in the
    // corrector the convected composition's (the species transport's face values), in the
    // predictor the mean of the two cells; without species the constants (the mean of equal
    // values is exact)
    const Field* CP = mixture.heat_capacity;
    const Field* KF = mixture.conductivity;
    const std::array<Field, 3>* FCP = species ? species->face_heat_capacity : nullptr;
    const std::array<Field, 3>* FDH = species ? species->diffusion_heat_flow : nullptr;
    // flat offsets along rows of x (the species transport's way): the cell fields share the
    // storage of eps, the d-faces that of u[d] (checked); per face the arithmetic of the
    // textbook form, computed alike by the two cells of an interior face
    for (const Field* f : {&rho, &T, CP, KF})
        PYROBED_VERIFY(!f || same_storage(*f, eps), "gas energy: cell fields on different storage");
    for (int d = 0; d < 3; ++d)
        for (const std::array<Field, 3>* ff : {FCP, FDH})
            PYROBED_VERIFY(!ff || same_storage((*ff)[axis_index(d)], s.u[axis_index(d)]),
                           "gas energy: face fields on different storage");
    const double *R = rho.data(), *E = eps.data(), *TT = T.data();
    const double* CPd = CP ? CP->data() : nullptr;
    const double* KFd = KF ? KF->data() : nullptr;
    std::array<std::ptrdiff_t, 3> cs{}, fs{};
    for (int d = 0; d < 3; ++d) {
        cs[axis_index(d)] = static_cast<std::ptrdiff_t>(eps.stride(d));
        fs[axis_index(d)] = static_cast<std::ptrdiff_t>(s.u[axis_index(d)].stride(d));
    }
    auto th = [&](std::ptrdiff_t q) { return TT[q] - t_ref; };
    const CellBox& box = eps.owned();
    for (int k3 = box.lo[2]; k3 < box.hi[2]; ++k3)
        for (int j = box.lo[1]; j < box.hi[1]; ++j) {
            const auto c0 = static_cast<std::ptrdiff_t>(eps.index(box.lo[0], j, k3));
            std::array<const double*, 3> U0{}, FC{}, FD{};
            for (int d = 0; d < 3; ++d) {
                const std::size_t f0 = s.u[axis_index(d)].index(box.lo[0], j, k3);
                U0[axis_index(d)] = s.u[axis_index(d)].data() + f0;
                if (FCP) FC[axis_index(d)] = (*FCP)[axis_index(d)].data() + f0;
                if (FDH) FD[axis_index(d)] = (*FDH)[axis_index(d)].data() + f0;
            }
            for (int i = box.lo[0]; i < box.hi[0]; ++i) {
                const std::ptrdiff_t di = i - box.lo[0], cc = c0 + di;
                const Index3 c{i, j, k3};
                CellFlows r;
                for (int d = 0; d < 3; ++d) {
                    const std::ptrdiff_t sd = cs[axis_index(d)];
                    for (int side : {-1, +1}) {
                        // the face: its hi cell f and lo cell lc (flat), its u entry fi
                        const std::ptrdiff_t f = side < 0 ? cc : cc + sd, lc = f - sd;
                        const std::ptrdiff_t fi = di + (side < 0 ? 0 : fs[axis_index(d)]);
                        // F = (ρ ε)_face u A: the mass flux of the continuity equation, kg/s
                        const double ef = 0.5 * (E[lc] + E[f]);
                        const double flux =
                            0.5 * (R[lc] + R[f]) * ef * U0[axis_index(d)][fi] * area[axis_index(d)];
                        const int fd = c[axis_index(d)] + (side < 0 ? 0 : 1);
                        const bool boundary =
                            !periodic[axis_index(d)] && (fd == 0 || fd == n[axis_index(d)]);
                        double face_theta;
                        if (boundary) {
                            const int bside = fd == 0 ? -1 : +1;
                            const bool entering = bside < 0 ? flux > 0.0 : flux < 0.0;
                            const FaceCondition fc = face_condition(d, bside, c);
                            face_theta =
                                entering && fc.prescribed_inflow ? fc.temperature - t_ref : th(cc);
                        } else {
                            face_theta =
                                face_value(m_scheme, flux, th(lc - sd), th(lc), th(f), th(f + sd));
                        }
                        const double cpf =
                            FCP ? FC[axis_index(d)][fi] : (CPd ? 0.5 * (CPd[lc] + CPd[f]) : cp);
                        const double kf = KFd ? 0.5 * (KFd[lc] + KFd[f]) : k;
                        const double conv = cpf * flux * face_theta; // W along +d
                        const double cond = kf * ef * (th(lc) - th(f)) / h[axis_index(d)] *
                                            area[axis_index(d)]; // W, +d
                        const double diff =
                            FDH ? FD[axis_index(d)][fi] * (0.5 * (th(lc) + th(f))) : 0.0; // W, +d
                        if (side < 0) {
                            r.mass_out -= flux;
                            r.conv_out -= conv;
                            r.cond_in += cond;
                            r.diff_in += diff;
                        } else {
                            r.mass_out += flux;
                            r.conv_out += conv;
                            r.cond_in -= cond;
                            r.diff_in -= diff;
                        }
                        if (boundary) { // into the gas
                            const double into = fd == 0 ? 1.0 : -1.0;
                            r.boundary_conv += into * conv;
                            r.boundary_cond += into * cond;
                            r.boundary_diff += into * diff;
                        }
                    }
                }
                fn(cc, r);
            }
        }
}

void GasEnergy::predict(GasState& s, const Field* heat_source, double dt,
                        const MixtureFields& mixture) {
    PYROBED_VERIFY(s.thermal(), "gas energy: the state has no temperature field");
    const double vol = m_layout.geometry().cell_volume();
    for (const Field* f : std::initializer_list<const Field*>{
             heat_source, mixture.reaction_heat, mixture.heat_capacity, &s.temperature,
             &s.rho_f_prev, &m_start, &m_start_enthalpy})
        PYROBED_VERIFY(!f || same_storage(*f, s.eps_f_prev),
                       "gas energy: cell fields on different storage");
    const double* Q = heat_source ? heat_source->data() : nullptr;
    const double* QR = mixture.reaction_heat ? mixture.reaction_heat->data() : nullptr;
    const double* CP = mixture.heat_capacity ? mixture.heat_capacity->data() : nullptr;
    const double *T = s.temperature.data(), *R = s.rho_f_prev.data(), *E = s.eps_f_prev.data();
    double *TN = m_start.data(), *HN = m_start_enthalpy.data();
    const double cp = m_mixture.heat_capacity, t_ref = m_t_ref;
    sweep(s, s.rho_f_prev, s.eps_f_prev, s.temperature, mixture, nullptr,
          [&](std::ptrdiff_t c, const CellFlows& fl) {
              const double q = (Q ? Q[c] : 0.0) + (QR ? QR[c] : 0.0);
              const double cpc = CP ? CP[c] : cp;
              const double m_n = E[c] * R[c] * vol;          // kg
              const double m_hat = m_n - dt * fl.mass_out;   // kg
              const double h_n = m_n * cpc * (T[c] - t_ref); // J
              HN[c] = h_n;
              TN[c] =
                  t_ref + (h_n - dt * fl.conv_out + dt * (fl.cond_in + q * vol)) / (cpc * m_hat);
          });
    std::swap(s.temperature, m_start); // m_start: T^n with its ghosts
    complete_ghosts(s.temperature);
}

GasHeatBudget GasEnergy::correct(GasState& s, const Field* heat_source, const Field* mass_source,
                                 double dt, const SpeciesEnthalpy& species) {
    PYROBED_VERIFY(s.thermal(), "gas energy: the state has no temperature field");
    const double vol = m_layout.geometry().cell_volume();
    const bool with_species = species.heat_capacity != nullptr;
    for (const Field* f : std::initializer_list<const Field*>{
             heat_source, mass_source, species.start.reaction_heat, species.composition_heat,
             species.heat_capacity, species.source_heat_capacity, &s.temperature, &s.rho_f,
             &m_start, &m_start_enthalpy})
        PYROBED_VERIFY(!f || same_storage(*f, s.eps_f),
                       "gas energy: cell fields on different storage");
    auto ptr = [](const Field* f) { return f ? f->data() : nullptr; };
    const double *Q = ptr(heat_source), *RM = ptr(mass_source);
    const double *QR = ptr(species.start.reaction_heat), *QC = ptr(species.composition_heat);
    const double *CPN = ptr(species.heat_capacity), *CPS = ptr(species.source_heat_capacity);
    const double *R = s.rho_f.data(), *E = s.eps_f.data(), *HS = m_start_enthalpy.data();
    double* T = s.temperature.data();
    const double cp = m_mixture.heat_capacity, t_ref = m_t_ref;
    // sums of this rank: Q, boundary convection, boundary conduction, boundary diffusion,
    // R-enthalpy, H before, H after, ΔH, reaction heat, composition heat
    std::array<double, 10> sum{};
    sweep(s, s.rho_f, s.eps_f, m_start, species.start, with_species ? &species : nullptr,
          [&](std::ptrdiff_t c, const CellFlows& fl) {
              const double qp = Q ? Q[c] : 0.0;
              const double qr = QR ? QR[c] : 0.0;
              const double qc = QC ? QC[c] : 0.0;
              // C_S: the released gas's heat capacity rate, W/m³/K
              const double cs = CPS ? CPS[c] : (RM ? RM[c] : 0.0) * cp;
              const double cpn = CPN ? CPN[c] : cp;
              const double m_new = E[c] * R[c] * vol; // kg, the state's
              // m^n c_p(Y') θ^n, J: with the cracked composition's c_p, i.e. with its
              // sensible change
              const double h_start = HS[c];
              const double rhs =
                  h_start - dt * fl.conv_out + dt * (fl.cond_in + fl.diff_in + (qp + qr) * vol);
              const double th_new = rhs / (m_new * cpn - dt * cs * vol);
              const double h_new = m_new * cpn * th_new;
              // the state's enthalpy at the start, before the cracking changed c_p: h_start
              // less the composition's sensible change (= m^n c_p(Y^n) θ^n to round-off)
              const double h_n = h_start - dt * qc * vol;
              T[c] = t_ref + th_new;
              sum[0] += qp * vol;
              sum[1] += fl.boundary_conv;
              sum[2] += fl.boundary_cond;
              sum[3] += fl.boundary_diff;
              sum[4] += cs * vol * th_new;
              sum[5] += h_n;
              sum[6] += h_new;
              sum[7] += h_new - h_n;
              sum[8] += qr * vol;
              sum[9] += qc * vol;
          });
    complete_ghosts(s.temperature);
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM,
                  m_layout.comm());
    GasHeatBudget b;
    b.dt = dt;
    b.heat_source = sum[0];
    b.boundary_convection = sum[1];
    b.boundary_conduction = sum[2];
    b.boundary_diffusion = sum[3];
    b.mass_source_enthalpy = sum[4];
    b.enthalpy_before = sum[5];
    b.enthalpy_after = sum[6];
    b.enthalpy_change = sum[7];
    b.reaction_heat = sum[8];
    b.composition_heat = sum[9];
    return b;
}

double GasEnergy::enthalpy(const GasState& s) const {
    PYROBED_VERIFY(s.thermal(), "gas enthalpy: the state has no temperature field");
    double e = 0.0;
    Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        e += s.eps_f(i, j, k) * s.rho_f(i, j, k) * (s.temperature(i, j, k) - m_t_ref);
    });
    MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, m_layout.comm());
    return e * m_mixture.heat_capacity * m_layout.geometry().cell_volume();
}

} // namespace pyrobed::fluid
