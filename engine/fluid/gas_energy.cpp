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

GasEnergy::CellFlows GasEnergy::cell_flows(const GasState& s, const Field& rho, const Field& eps,
                                           const Field& T, const Index3& c,
                                           const MixtureFields& mixture,
                                           const SpeciesEnthalpy* species) const {
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const auto& periodic = m_layout.periodic();
    const double vol = geom.cell_volume();
    const double t_ref = m_t_ref;
    auto theta = [&](const Index3& q) { return T(q) - t_ref; };
    // per-cell mixture (species): k of a face the mean of its two cells; c_p of a face in the
    // corrector the convected composition's (the species transport's face values), in the
    // predictor the mean of the two cells; without species the constants (the mean of equal
    // values is exact)
    const Field* CP = mixture.heat_capacity;
    const Field* KF = mixture.conductivity;
    const std::array<Field, 3>* FCP = species ? species->face_heat_capacity : nullptr;
    const std::array<Field, 3>* FDH = species ? species->diffusion_heat_flow : nullptr;
    CellFlows r;
    for (int d = 0; d < 3; ++d) {
        const double hd = geom.spacing(d), area = vol / hd;
        for (int side : {-1, +1}) {
            const Index3 f = side < 0 ? c : shifted(c, d, 1); // the face (index of its hi cell)
            const Index3 lc = shifted(f, d, -1);              // cells left and right of the face
            // F = (ρ ε)_face u A: the mass flux of the continuity equation, kg/s
            const double ef = 0.5 * (eps(lc) + eps(f));
            const double flux = 0.5 * (rho(lc) + rho(f)) * ef * s.u[axis_index(d)](f) * area;
            const int fd = f[axis_index(d)];
            const bool boundary = !periodic[axis_index(d)] && (fd == 0 || fd == n[axis_index(d)]);
            double face_theta;
            if (boundary) {
                const int bside = fd == 0 ? -1 : +1;
                const bool entering = bside < 0 ? flux > 0.0 : flux < 0.0;
                const FaceCondition fc = face_condition(d, bside, c);
                face_theta = entering && fc.prescribed_inflow ? fc.temperature - t_ref : theta(c);
            } else {
                face_theta = face_value(m_scheme, flux, theta(shifted(lc, d, -1)), theta(lc),
                                        theta(f), theta(shifted(f, d, 1)));
            }
            const double cpf = FCP ? (*FCP)[axis_index(d)](f)
                                   : (CP ? 0.5 * ((*CP)(lc) + (*CP)(f)) : m_mixture.heat_capacity);
            const double kf = KF ? 0.5 * ((*KF)(lc) + (*KF)(f)) : m_mixture.conductivity;
            const double conv = cpf * flux * face_theta;                      // W along +d
            const double cond = kf * ef * (theta(lc) - theta(f)) / hd * area; // W, +d
            const double diff =
                FDH ? (*FDH)[axis_index(d)](f) * 0.5 * (theta(lc) + theta(f)) : 0.0; // W along +d
            const double sgn = side < 0 ? -1.0 : 1.0;                                // outward
            r.mass_out += sgn * flux;
            r.conv_out += sgn * conv;
            r.cond_in -= sgn * cond;
            r.diff_in -= sgn * diff;
            if (boundary) { // into the gas
                const double into = fd == 0 ? 1.0 : -1.0;
                r.boundary_conv += into * conv;
                r.boundary_cond += into * cond;
                r.boundary_diff += into * diff;
            }
        }
    }
    return r;
}

void GasEnergy::predict(GasState& s, const Field* heat_source, const Field* mass_source, double dt,
                        const MixtureFields& mixture) {
    PYROBED_VERIFY(s.thermal(), "gas energy: the state has no temperature field");
    const double vol = m_layout.geometry().cell_volume();
    const Field& T = s.temperature;
    const Field* CP = mixture.heat_capacity;
    const Field* QR = mixture.reaction_heat;
    Field::for_each(T.owned(), [&](int i, int j, int k3) {
        const Index3 c{i, j, k3};
        const CellFlows fl = cell_flows(s, s.rho_f_prev, s.eps_f_prev, T, c, mixture, nullptr);
        const double q = (heat_source ? (*heat_source)(c) : 0.0) + (QR ? (*QR)(c) : 0.0);
        (void)mass_source; // the released mass enters at the new temperature: no term in T*
        const double cpc = CP ? (*CP)(c) : m_mixture.heat_capacity;
        const double m_n = s.eps_f_prev(c) * s.rho_f_prev(c) * vol; // kg
        const double m_hat = m_n - dt * fl.mass_out;                // kg
        const double h_n = m_n * cpc * (T(c) - m_t_ref);            // J
        m_start_enthalpy(c) = h_n;
        m_start(c) =
            m_t_ref + (h_n - dt * fl.conv_out + dt * (fl.cond_in + q * vol)) / (cpc * m_hat);
    });
    std::swap(s.temperature, m_start); // m_start: T^n with its ghosts
    complete_ghosts(s.temperature);
}

GasHeatBudget GasEnergy::correct(GasState& s, const Field* heat_source, const Field* mass_source,
                                 double dt, const SpeciesEnthalpy& species) {
    PYROBED_VERIFY(s.thermal(), "gas energy: the state has no temperature field");
    const double vol = m_layout.geometry().cell_volume();
    const bool with_species = species.heat_capacity != nullptr;
    const Field* QR = species.start.reaction_heat;
    const Field* QC = species.composition_heat;
    const Field* CPN = species.heat_capacity;
    const Field* CPS = species.source_heat_capacity;
    const double cp = m_mixture.heat_capacity;
    // sums of this rank: Q, boundary convection, boundary conduction, boundary diffusion,
    // R-enthalpy, H before, H after, ΔH, reaction heat, composition heat
    std::array<double, 10> sum{};
    Field::for_each(s.temperature.owned(), [&](int i, int j, int k3) {
        const Index3 c{i, j, k3};
        const CellFlows fl = cell_flows(s, s.rho_f, s.eps_f, m_start, c, species.start,
                                        with_species ? &species : nullptr);
        const double qp = heat_source ? (*heat_source)(c) : 0.0;
        const double qr = QR ? (*QR)(c) : 0.0;
        const double qc = QC ? (*QC)(c) : 0.0;
        // C_S: the released gas's heat capacity rate, W/m³/K
        const double cs = CPS ? (*CPS)(c) : (mass_source ? (*mass_source)(c) : 0.0) * cp;
        const double cpn = CPN ? (*CPN)(c) : cp;
        const double m_new = s.eps_f(c) * s.rho_f(c) * vol; // kg, the state's
        // m^n c_p(Y') θ^n, J: with the cracked composition's c_p, i.e. with its sensible change
        const double h_start = m_start_enthalpy(c);
        const double rhs =
            h_start - dt * fl.conv_out + dt * (fl.cond_in + fl.diff_in + (qp + qr) * vol);
        const double th_new = rhs / (m_new * cpn - dt * cs * vol);
        const double h_new = m_new * cpn * th_new;
        // the state's enthalpy at the start, before the cracking changed c_p: h_start less the
        // composition's sensible change (equal to m^n c_p(Y^n) θ^n to round-off)
        const double h_n = h_start - dt * qc * vol;
        s.temperature(c) = m_t_ref + th_new;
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
