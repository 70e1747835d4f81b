#include "fluid/gas_energy.hpp"

#include "fluid/convection.hpp"

#include "base/error.hpp"
#include "grid/halo.hpp"

#include <mpi.h>

#include <array>
#include <utility>

namespace pyrobed::fluid {

namespace {

using grid::axis_index;
using grid::CellBox;
using grid::Field;
using grid::Index3;
using grid::shifted;

} // namespace

GasEnergy::GasEnergy(const grid::Layout& layout, const GasParams& params,
                     const GasBoundaryConditions& bc)
    : m_layout(layout)
    , m_bc(bc)
    , m_scheme(params.convection)
    , m_p_thermo(params.p_thermo)
    , m_t_ref(params.temperature)
    , m_next(layout, grid::Stagger::cell) {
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

GasHeatBudget GasEnergy::advance(GasState& s, const Field* heat_source, const Field* mass_source,
                                 double dt, const MixtureFields& mixture) {
    PYROBED_VERIFY(s.thermal(), "gas energy: the state has no temperature field");
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const auto& periodic = m_layout.periodic();
    const std::array<double, 3> h{geom.spacing(0), geom.spacing(1), geom.spacing(2)};
    const double vol = geom.cell_volume();
    const std::array<double, 3> area{vol / h[0], vol / h[1], vol / h[2]};
    const double cp = m_mixture.heat_capacity, k = m_mixture.conductivity, t_ref = m_t_ref;
    const Field& T = s.temperature;
    const Field& rho = s.rho_f_prev;
    const Field& eps = s.eps_f_prev;
    auto theta = [&](const Index3& c) { return T(c) - t_ref; };
    // per-cell mixture (species): c_p and k of a face the mean of its two cells (on a domain
    // face with a Dirichlet composition the entering gas's, the ghost being 2 Y_b − Y_c and the
    // rules linear in Y); without species the constants (the mean of equal values is exact)
    const Field* CP = mixture.heat_capacity;
    const Field* KF = mixture.conductivity;
    const Field* QR = mixture.reaction_heat;

    // sums of this rank: Q, boundary convection, boundary conduction, R-enthalpy, H before,
    // H after, ΔH, reaction heat
    std::array<double, 8> sum{};
    Field::for_each(T.owned(), [&](int i, int j, int k3) {
        const Index3 c{i, j, k3};
        double mass_out = 0.0, conv_out = 0.0, cond_in = 0.0; // kg/s, W, W
        for (int d = 0; d < 3; ++d)
            for (int side : {-1, +1}) {
                const Index3 f = side < 0 ? c : shifted(c, d, 1); // the face (index of its hi cell)
                const Index3 lc = shifted(f, d, -1); // cells left and right of the face
                // F = (ρ ε)^n_face u^n A: the mass flux of the continuity equation, kg/s
                const double ef = 0.5 * (eps(lc) + eps(f));
                const double flux =
                    0.5 * (rho(lc) + rho(f)) * ef * s.u[axis_index(d)](f) * area[axis_index(d)];
                const int fd = f[axis_index(d)];
                const bool boundary =
                    !periodic[axis_index(d)] && (fd == 0 || fd == n[axis_index(d)]);
                double face_theta;
                if (boundary) {
                    const int bside = fd == 0 ? -1 : +1;
                    const bool entering = bside < 0 ? flux > 0.0 : flux < 0.0;
                    const FaceCondition fc = face_condition(d, bside, c);
                    face_theta =
                        entering && fc.prescribed_inflow ? fc.temperature - t_ref : theta(c);
                } else {
                    face_theta = face_value(m_scheme, flux, theta(shifted(lc, d, -1)), theta(lc),
                                            theta(f), theta(shifted(f, d, 1)));
                }
                const double cpf = CP ? 0.5 * ((*CP)(lc) + (*CP)(f)) : cp;
                const double kf = KF ? 0.5 * ((*KF)(lc) + (*KF)(f)) : k;
                const double conv = cpf * flux * face_theta; // W along +d
                const double cond = kf * ef * (theta(lc) - theta(f)) / h[axis_index(d)] *
                                    area[axis_index(d)]; // W, +d
                if (side < 0) {
                    mass_out -= flux;
                    conv_out -= conv;
                    cond_in += cond;
                } else {
                    mass_out += flux;
                    conv_out += conv;
                    cond_in -= cond;
                }
                if (boundary) { // into the gas
                    const double into = fd == 0 ? 1.0 : -1.0;
                    sum[1] += into * conv;
                    sum[2] += into * cond;
                }
            }
        const double qr = QR ? (*QR)(c) : 0.0; // reaction heat in the gas, W/m³
        const double qp = heat_source ? (*heat_source)(c) : 0.0;
        const double q = qp + qr;
        const double r = mass_source ? (*mass_source)(c) : 0.0;
        const double cpc = CP ? (*CP)(c) : cp;
        const double m_n = eps(c) * rho(c) * vol; // kg
        const double m_hat = m_n - dt * mass_out; // kg
        const double h_n = m_n * cpc * theta(c);  // J
        const double th_new = (h_n - dt * conv_out + dt * (cond_in + q * vol)) / (cpc * m_hat);
        const double m_tilde = m_hat + dt * r * vol;
        const double h_new = m_tilde * cpc * th_new;
        m_next(c) = t_ref + th_new;
        sum[0] += qp * vol;
        sum[7] += qr * vol;
        sum[3] += r * vol * cpc * th_new;
        sum[4] += h_n;
        sum[5] += h_new;
        sum[6] += h_new - h_n;
    });
    std::swap(s.temperature, m_next);
    complete_ghosts(s.temperature);
    MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM,
                  m_layout.comm());
    GasHeatBudget b;
    b.dt = dt;
    b.heat_source = sum[0];
    b.boundary_convection = sum[1];
    b.boundary_conduction = sum[2];
    b.mass_source_enthalpy = sum[3];
    b.enthalpy_before = sum[4];
    b.enthalpy_after = sum[5];
    b.enthalpy_change = sum[6];
    b.reaction_heat = sum[7];
    return b;
}

double GasEnergy::enthalpy(const GasState& s, const Field* heat_capacity) const {
    PYROBED_VERIFY(s.thermal(), "gas enthalpy: the state has no temperature field");
    double e = 0.0;
    if (heat_capacity) {
        Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
            e += s.eps_f(i, j, k) * s.rho_f(i, j, k) * (*heat_capacity)(i, j, k) *
                 (s.temperature(i, j, k) - m_t_ref);
        });
        MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, m_layout.comm());
        return e * m_layout.geometry().cell_volume();
    }
    Field::for_each(s.eps_f.owned(), [&](int i, int j, int k) {
        e += s.eps_f(i, j, k) * s.rho_f(i, j, k) * (s.temperature(i, j, k) - m_t_ref);
    });
    MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, m_layout.comm());
    return e * m_mixture.heat_capacity * m_layout.geometry().cell_volume();
}

} // namespace pyrobed::fluid
