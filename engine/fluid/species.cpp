#include "fluid/species.hpp"

#include "fluid/convection.hpp"

#include "base/error.hpp"
#include "grid/halo.hpp"

#include <mpi.h>

#include <cmath>
#include <initializer_list>
#include <utility>

namespace pyrobed::fluid {

namespace {

using grid::axis_index;
using grid::CellBox;
using grid::Field;
using grid::Index3;
using grid::shifted;

} // namespace

SpeciesTransport::SpeciesTransport(const grid::Layout& layout, const GasParams& params,
                                   const GasBoundaryConditions& bc)
    : m_layout(layout)
    , m_bc(bc)
    , m_params(params.species.value())
    , m_cracking(params.tar_cracking)
    , m_scheme(params.convection)
    , m_p_thermo(params.p_thermo)
    , m_t_ref(params.temperature)
    , m_molar_mass(layout, grid::Stagger::cell, params.molar_mass)
    , m_heat_capacity(layout, grid::Stagger::cell, params.heat_capacity)
    , m_conductivity(layout, grid::Stagger::cell, params.conductivity)
    , m_viscosity(layout, grid::Stagger::cell, params.viscosity)
    , m_diffusivity(layout, grid::Stagger::cell)
    , m_cracking_rate(layout, grid::Stagger::cell, 0.0)
    , m_cracking_heat(layout, grid::Stagger::cell, 0.0)
    , m_composition_heat(layout, grid::Stagger::cell, 0.0) {
    for (Field& f : m_next) f = Field(layout, grid::Stagger::cell);
    for (int d = 0; d < 3; ++d) {
        m_enthalpy.face_heat_capacity[axis_index(d)] = Field(layout, grid::face_stagger(d), 0.0);
        m_enthalpy.diffusion_heat_flow[axis_index(d)] = Field(layout, grid::face_stagger(d), 0.0);
    }
    m_enthalpy.heat_capacity = Field(layout, grid::Stagger::cell, params.heat_capacity);
    m_enthalpy.source_heat_capacity = Field(layout, grid::Stagger::cell, 0.0);
    for (const MassInletPatch& p : m_bc.mass_inlets)
        m_patch_faces.push_back(patch_faces(p, layout.geometry()));
}

Field& SpeciesTransport::mass_fraction(GasState& s, std::size_t k) {
    for (GasScalar& sc : s.scalars)
        if (sc.name == species_field_names[k]) return sc.value;
    PYROBED_VERIFY(false, "gas species: the state has no mass fraction field");
    return s.scalars.front().value; // not reached
}

const Field& SpeciesTransport::mass_fraction(const GasState& s, std::size_t k) {
    for (const GasScalar& sc : s.scalars)
        if (sc.name == species_field_names[k]) return sc.value;
    PYROBED_VERIFY(false, "gas species: the state has no mass fraction field");
    return s.scalars.front().value; // not reached
}

void SpeciesTransport::add_fields(GasState& s) const {
    for (const char* name : species_field_names) {
        bool present = false;
        for (const GasScalar& sc : s.scalars) present = present || sc.name == name;
        if (!present) s.scalars.push_back({name, Field(m_layout, grid::Stagger::cell, 0.0), {}});
    }
}

SpeciesTransport::FaceCondition SpeciesTransport::face_condition(int d, int side,
                                                                 const Index3& c) const {
    const GasFaceBc& bc = m_bc.at(d, side);
    if (bc.type == GasBcType::velocity_inlet) return {true, bc.mass_fractions};
    if (!is_wall(bc.type)) return {};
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
        if (inside) return {true, p.mass_fractions};
    }
    return {};
}

void SpeciesTransport::complete_ghosts(GasState& s) const {
    const auto& n = m_layout.geometry().n;
    for (std::size_t q = 0; q < transported_species; ++q) {
        Field& Y = mass_fraction(s, q);
        grid::exchange(Y);
        for (int e = 0; e < 3; ++e)
            for (int side : {-1, +1}) {
                if (!Y.layout().at_wall(e, side)) continue;
                const int ne = n[axis_index(e)];
                CellBox box = Y.allocated();
                if (side < 0)
                    box.hi[axis_index(e)] = 0;
                else
                    box.lo[axis_index(e)] = ne;
                Field::for_each(box, [&](int i, int j, int k) {
                    const Index3 g{i, j, k};
                    Index3 m = g; // the mirrored interior cell
                    m[axis_index(e)] =
                        side < 0 ? -1 - g[axis_index(e)] : 2 * ne - 1 - g[axis_index(e)];
                    const FaceCondition fc = face_condition(e, side, g);
                    Y(g) = fc.dirichlet ? 2.0 * fc.y[q] - Y(m) : Y(m);
                });
            }
    }
}

void SpeciesTransport::crack(GasState& s, double dt) {
    PYROBED_VERIFY(s.thermal(), "gas species: the state has no temperature field");
    const double vol = m_layout.geometry().cell_volume();
    Field& yt = mass_fraction(s, 0);
    Field& yg = mass_fraction(s, 1);
    // sums: tar before, gas before, tar change, gas change, converted (kg)
    std::array<double, 5> sum{};
    const double dh = m_cracking ? m_cracking->enthalpy_j_per_kg : 0.0;
    const double dcp = m_params.table[2].heat_capacity - m_params.table[1].heat_capacity;
    Field::for_each(yt.owned(), [&](int i, int j, int k) {
        const double m = s.eps_f_prev(i, j, k) * s.rho_f_prev(i, j, k) * vol; // kg
        const double t0 = yt(i, j, k), g0 = yg(i, j, k);
        sum[0] += m * t0;
        sum[1] += m * g0;
        if (!m_cracking) return;
        // exact: Y_tar(Δt) = Y_tar e^{−k4 Δt}; d = Y_tar (1 − e^{−k4 Δt}) = −Y_tar expm1(−k4 Δt)
        const double k4 = chemistry::arrhenius_rate(*m_cracking, s.temperature(i, j, k));
        const double d = -t0 * std::expm1(-k4 * dt);
        const double t1 = t0 - d, g1 = g0 + d;
        yt(i, j, k) = t1;
        yg(i, j, k) = g1;
        const double rate = m * d / (vol * dt); // kg/m³/s
        m_cracking_rate(i, j, k) = rate;
        m_cracking_heat(i, j, k) = -dh * rate; // W/m³ (ΔH4 < 0: exothermic, heats the gas)
        m_composition_heat(i, j, k) = rate * dcp * (s.temperature(i, j, k) - m_t_ref);
        sum[2] += m * t1 - m * t0;
        sum[3] += m * g1 - m * g0;
        sum[4] += m * d;
    });
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM,
                  m_layout.comm());
    m_budget = {};
    m_budget.dt = dt;
    m_budget.mass_before = {sum[0], sum[1]};
    m_budget.change = {sum[2], sum[3]};
    m_budget.cracking = sum[4] / dt;
    m_budget.cracking_heat = -dh * m_budget.cracking;
    complete_ghosts(s);
}

void SpeciesTransport::update_mixture(const GasState& s) {
    const Field& yt = mass_fraction(s, 0);
    const Field& yg = mass_fraction(s, 1);
    const auto& t = m_params.table;
    Field::for_each(yt.allocated(), [&](int i, int j, int k) {
        const double a = yt(i, j, k), b = yg(i, j, k), c = 1.0 - a - b;
        m_molar_mass(i, j, k) = mixture_molar_mass(t, a, b);
        m_heat_capacity(i, j, k) = mixture_heat_capacity(t, a, b);
        m_conductivity(i, j, k) =
            c * t[0].conductivity + a * t[1].conductivity + b * t[2].conductivity;
        m_viscosity(i, j, k) = c * t[0].viscosity + a * t[1].viscosity + b * t[2].viscosity;
    });
}

SpeciesBudget SpeciesTransport::transport(GasState& s, const std::vector<Field>* source,
                                          double dt) {
    PYROBED_VERIFY(!source || source->size() == transported_species,
                   "gas species: one source field per transported species (tar, gas)");
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const auto& periodic = m_layout.periodic();
    const std::array<double, 3> h{geom.spacing(0), geom.spacing(1), geom.spacing(2)};
    const double vol = geom.cell_volume();
    const std::array<double, 3> area{vol / h[0], vol / h[1], vol / h[2]};
    const Field& rho = s.rho_f;
    const Field& eps = s.eps_f;
    const Field& T = s.temperature;
    // D per cell (a ghost beyond a Dirichlet face may hold 2 T_b − T_c <= 0: no D there; the
    // domain faces take D of the face temperature ½ (T_ghost + T_c) = T_b instead)
    Field::for_each(m_diffusivity.allocated(), [&](int i, int j, int k) {
        const double t = T(i, j, k);
        m_diffusivity(i, j, k) = t > 0.0 ? m_params.diffusivity_at(t) : 0.0;
    });
    const std::array<const Field*, 2> Y{&mass_fraction(std::as_const(s), 0),
                                        &mass_fraction(std::as_const(s), 1)};
    // sums: mass after (2), change (2), particle source (2), boundary convection (2),
    // boundary diffusion (2)
    std::array<double, 10> sum{};
    // flat offsets along rows of x (the momentum predictor's way): every cell field shares the
    // storage of eps (checked), the d-faces the storage of u[d]; per face the arithmetic of the
    // textbook form, computed alike by the two cells of an interior face
    const Field& Yt = *Y[0];
    for (const Field* f :
         std::initializer_list<const Field*>{&rho, &T, &s.eps_f_prev, &s.rho_f_prev, Y[0], Y[1],
                                             &m_diffusivity, &m_next[0], &m_next[1]})
        PYROBED_VERIFY(grid::same_storage(*f, eps),
                       "gas species: cell fields on different storage");
    if (source)
        for (const Field& f : *source)
            PYROBED_VERIFY(grid::same_storage(f, eps),
                           "gas species: source fields on different storage");
    const double *E = eps.data(), *R = rho.data(), *TT = T.data(), *DD = m_diffusivity.data();
    const double *Ep = s.eps_f_prev.data(), *Rp = s.rho_f_prev.data();
    const std::array<const double*, 2> YY{Y[0]->data(), Y[1]->data()};
    const std::array<double*, 2> NX{m_next[0].data(), m_next[1].data()};
    const std::array<const double*, 2> SS{source ? (*source)[0].data() : nullptr,
                                          source ? (*source)[1].data() : nullptr};
    std::array<std::ptrdiff_t, 3> cs{}, fs{};
    for (int d = 0; d < 3; ++d) {
        cs[axis_index(d)] = static_cast<std::ptrdiff_t>(eps.stride(d));
        fs[axis_index(d)] = static_cast<std::ptrdiff_t>(s.u[axis_index(d)].stride(d));
        for (const Field* f : {&m_enthalpy.face_heat_capacity[axis_index(d)],
                               &m_enthalpy.diffusion_heat_flow[axis_index(d)]})
            PYROBED_VERIFY(grid::same_storage(*f, s.u[axis_index(d)]),
                           "gas species: face fields on different storage");
    }
    // the energy corrector's enthalpy flows: c_p of the convected composition and the species
    // diffusion's enthalpy per kelvin, Σ_k c_p,k J_k with J_N2 = −J_tar − J_gas
    const auto& tab = m_params.table;
    const std::array<double, 2> dcp{tab[1].heat_capacity - tab[0].heat_capacity,
                                    tab[2].heat_capacity - tab[0].heat_capacity};
    const double cp_n2 = tab[0].heat_capacity;
    double* CPN = m_enthalpy.heat_capacity.data();
    double* CPS = m_enthalpy.source_heat_capacity.data();
    const CellBox& box = eps.owned();
    for (int k3 = box.lo[2]; k3 < box.hi[2]; ++k3)
        for (int j = box.lo[1]; j < box.hi[1]; ++j) {
            const auto c0 = static_cast<std::ptrdiff_t>(Yt.index(box.lo[0], j, k3));
            std::array<const double*, 3> U0{};
            std::array<double*, 3> FC{}, FD{};
            for (int d = 0; d < 3; ++d) {
                const std::size_t f0 = s.u[axis_index(d)].index(box.lo[0], j, k3);
                U0[axis_index(d)] = s.u[axis_index(d)].data() + f0;
                FC[axis_index(d)] = m_enthalpy.face_heat_capacity[axis_index(d)].data() + f0;
                FD[axis_index(d)] = m_enthalpy.diffusion_heat_flow[axis_index(d)].data() + f0;
            }
            for (int i = box.lo[0]; i < box.hi[0]; ++i) {
                const std::ptrdiff_t di = i - box.lo[0], cc = c0 + di;
                const Index3 c{i, j, k3};
                std::array<double, 2> conv_out{}, diff_in{};
                for (int d = 0; d < 3; ++d) {
                    const std::ptrdiff_t sd = cs[axis_index(d)];
                    for (int side : {-1, +1}) {
                        // the face: its hi cell f and lo cell lc (flat), its u entry
                        const std::ptrdiff_t f = side < 0 ? cc : cc + sd, lc = f - sd;
                        const std::ptrdiff_t fi = di + (side < 0 ? 0 : fs[axis_index(d)]);
                        const double uf = U0[axis_index(d)][fi];
                        // F = ρ_face ε_face u A: the continuity equation's mass flux, kg/s
                        const double rf = 0.5 * (R[lc] + R[f]), ef = 0.5 * (E[lc] + E[f]);
                        const double flux = rf * ef * uf * area[axis_index(d)];
                        const int fd = c[axis_index(d)] + (side < 0 ? 0 : 1);
                        const bool boundary =
                            !periodic[axis_index(d)] && (fd == 0 || fd == n[axis_index(d)]);
                        const double d_face = boundary
                                                  ? m_params.diffusivity_at(0.5 * (TT[lc] + TT[f]))
                                                  : 0.5 * (DD[lc] + DD[f]); // m²/s
                        const double dfa =
                            rf * ef * d_face * area[axis_index(d)] / h[axis_index(d)]; // kg/s/ΔY
                        FaceCondition fc;
                        bool entering = false;
                        if (boundary) {
                            const int bside = fd == 0 ? -1 : +1;
                            entering = bside < 0 ? flux > 0.0 : flux < 0.0;
                            fc = face_condition(d, bside, c);
                        }
                        double face_cp = cp_n2, diff_heat = 0.0;
                        for (std::size_t q = 0; q < 2; ++q) {
                            const double* y = YY[q];
                            double face_y;
                            if (boundary)
                                face_y = entering && fc.dirichlet ? fc.y[q] : y[cc];
                            else
                                face_y =
                                    face_value(m_scheme, flux, y[lc - sd], y[lc], y[f], y[f + sd]);
                            const double conv = flux * face_y;        // kg/s along +d
                            const double diff = dfa * (y[lc] - y[f]); // kg/s along +d
                            face_cp += face_y * dcp[q];
                            diff_heat += diff * dcp[q];
                            if (side < 0) {
                                conv_out[q] -= conv;
                                diff_in[q] += diff;
                            } else {
                                conv_out[q] += conv;
                                diff_in[q] -= diff;
                            }
                            if (boundary) { // into the gas
                                const double into = fd == 0 ? 1.0 : -1.0;
                                sum[6 + q] += into * conv;
                                sum[8 + q] += into * diff;
                            }
                        }
                        FC[axis_index(d)][fi] = face_cp; // both cells of a face: the same bits
                        FD[axis_index(d)][fi] = diff_heat;
                    }
                }
                const double m_n = Ep[cc] * Rp[cc] * vol; // kg
                const double m_new = E[cc] * R[cc] * vol; // kg
                for (std::size_t q = 0; q < 2; ++q) {
                    const double src = SS[q] ? SS[q][cc] : 0.0;
                    const double before = m_n * YY[q][cc];
                    const double after = before - dt * conv_out[q] + dt * (diff_in[q] + src * vol);
                    NX[q][cc] = after / m_new;
                    sum[q] += after;
                    sum[2 + q] += after - before;
                    sum[4 + q] += src * vol;
                }
                CPN[cc] = mixture_heat_capacity(tab, NX[0][cc], NX[1][cc]);
                CPS[cc] = (SS[0] ? SS[0][cc] * tab[1].heat_capacity : 0.0) +
                          (SS[1] ? SS[1][cc] * tab[2].heat_capacity : 0.0);
            }
        }
    for (std::size_t q = 0; q < 2; ++q) std::swap(mass_fraction(s, q), m_next[q]);
    complete_ghosts(s);
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM,
                  m_layout.comm());
    SpeciesBudget b = m_budget;
    b.dt = dt;
    for (std::size_t q = 0; q < 2; ++q) {
        b.mass_after[q] = sum[q];
        b.change[q] += sum[2 + q];
        b.particle_source[q] = sum[4 + q];
        b.boundary_convection[q] = sum[6 + q];
        b.boundary_diffusion[q] = sum[8 + q];
    }
    return b;
}

double SpeciesTransport::enthalpy(const GasState& s) const {
    const Field& yt = mass_fraction(s, 0);
    const Field& yg = mass_fraction(s, 1);
    double e = 0.0;
    Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        e += s.eps_f(i, j, k) * s.rho_f(i, j, k) *
             mixture_heat_capacity(m_params.table, yt(i, j, k), yg(i, j, k)) *
             (s.temperature(i, j, k) - m_t_ref);
    });
    MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, m_layout.comm());
    return e * m_layout.geometry().cell_volume();
}

double SpeciesTransport::species_mass(const GasState& s, std::size_t k) const {
    const Field& y = mass_fraction(s, k);
    double m = 0.0;
    Field::for_each(s.eps_f.owned(), [&](int i, int j, int kk) {
        m += s.eps_f(i, j, kk) * s.rho_f(i, j, kk) * y(i, j, kk);
    });
    MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_DOUBLE, MPI_SUM, m_layout.comm());
    return m * m_layout.geometry().cell_volume();
}

} // namespace pyrobed::fluid
