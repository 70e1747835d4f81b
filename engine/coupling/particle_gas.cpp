#include "coupling/particle_gas.hpp"

#include "base/error.hpp"
#include "coupling/cell_window.hpp"
#include "coupling/deposition.hpp"
#include "grid/halo.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

namespace pyrobed::coupling {

namespace {

/// The window of a grid field's stored entries (cells, or faces along the field's axis).
CellWindow window_of(const grid::Field& f) {
    CellWindow w;
    w.box = f.allocated();
    w.stride = {1, static_cast<std::ptrdiff_t>(f.stride(1)),
                static_cast<std::ptrdiff_t>(f.stride(2))};
    const auto& g = f.layout().geometry();
    for (int d = 0; d < 3; ++d)
        w.period[static_cast<std::size_t>(d)] = f.layout().periodic()[static_cast<std::size_t>(d)]
                                                    ? g.n[static_cast<std::size_t>(d)]
                                                    : 0;
    return w;
}

/// "drag on particle <id> at (x, y, z) m", for the errors of the drag.
std::string describe_particle(const particles::ParticleStore& p, std::size_t i) {
    std::ostringstream what;
    what << "drag on particle " << p.id[i] << " at (" << p.x[i].x << ", " << p.x[i].y << ", "
         << p.x[i].z << ") m";
    return what.str();
}

/// check_drag_input()'s message for particle i, recorded in f (the first problem wins).
[[gnu::cold, gnu::noinline]] void record_drag_problem(LocalFailure& f, const DragInput& in,
                                                      const particles::ParticleStore& p,
                                                      std::size_t i) {
    try {
        check_drag_input(in, describe_particle(p, i));
        f.record(describe_particle(p, i) + ": gas values are not physical"); // not reached
    } catch (const NumericalError& e) {
        f.record(e.what());
    }
}

/// interpolate_scalar() over a stencil's cells: base + Σ_k w_k (φ_k − base), base the last
/// cell's value (exact for constant fields; the sums of sample_gas()).
double interpolate_cells(const double* f, const std::array<std::ptrdiff_t, 8>& k,
                         const std::array<double, 8>& W) {
    const double base = f[k[7]];
    double acc = 0.0;
    for (std::size_t j = 0; j < 7; ++j) acc += W[j] * (f[k[j]] - base);
    return base + acc;
}

/// The mixture's μ, c_p, k at a stencil (w: the window of the mixture's fields, which share
/// one layout).
GasHeatProperties interpolate_mixture(const MixtureProperties& m, const CellWindow& w,
                                      const DpvmSplits& split) {
    const auto k = w.cells(split);
    const auto W = expand_weights(split);
    return {interpolate_cells(m.viscosity->data(), k, W),
            interpolate_cells(m.heat_capacity->data(), k, W),
            interpolate_cells(m.conductivity->data(), k, W)};
}

/// The mixture's fields are cell fields of one layout (the window of μ serves them all).
CellWindow mixture_window(const MixtureProperties& m) {
    const auto same_box = [&](const grid::Field* f) {
        return f && f->allocated().lo == m.viscosity->allocated().lo &&
               f->allocated().hi == m.viscosity->allocated().hi;
    };
    PYROBED_VERIFY(m.viscosity && same_box(m.conductivity) && same_box(m.heat_capacity) &&
                       same_box(m.prandtl_cbrt),
                   "coupling: the mixture's μ, k, c_p, Pr^⅓ are not cell fields of one layout");
    return window_of(*m.viscosity);
}

/// μ, k and Pr^⅓ of the gas at a particle: the constants, or the mixture's interpolated over
/// the stencil's cells k with weights W.
struct ConvectionGas {
    double viscosity, conductivity, prandtl_cbrt;
};
ConvectionGas convection_gas(const MixtureProperties& m, const std::array<std::ptrdiff_t, 8>& k,
                             const std::array<double, 8>& W) {
    return {interpolate_cells(m.viscosity->data(), k, W),
            interpolate_cells(m.conductivity->data(), k, W),
            interpolate_cells(m.prandtl_cbrt->data(), k, W)};
}

} // namespace

GasHeatProperties ParticleGasCoupling::mixture_at(std::size_t i,
                                                  const MixtureProperties& mixture) const {
    return interpolate_mixture(mixture, mixture_window(mixture), m_splits.at(i));
}

ParticleGasCoupling::ParticleGasCoupling(const grid::Layout& layout, DragLaw law, int substeps,
                                         double viscosity, const ParticleFields& fields)
    : m_layout(layout)
    , m_fields(fields)
    , m_mapper(layout.geometry(), layout.periodic())
    , m_law(law)
    , m_substeps(substeps)
    , m_mu(viscosity)
    , m_k_cell(layout, grid::Stagger::cell)
    , m_s_cell{grid::Field(layout, grid::Stagger::cell), grid::Field(layout, grid::Stagger::cell),
               grid::Field(layout, grid::Stagger::cell)} {
    PYROBED_VERIFY(substeps >= 1, "coupling: " << substeps << " sub-steps per fluid step");
    check_drag_input({0.5, 1.0, viscosity, 1.0, 0.0}, "coupling: gas viscosity"); // μ_f > 0
}

void ParticleGasCoupling::map(const particles::ParticleStore& p) {
    const std::size_t n = p.n_owned();
    PYROBED_VERIFY(p[m_fields.gas_velocity].size() >= n,
                   "coupling: the particle store has no gas fields");
    if (m_failure.failed()) [[unlikely]] {
        m_splits.clear(); // nothing of this rank's particles until the failure is agreed
        return;
    }
    m_splits.resize(n);
    m_mapper.splits(std::span<const Vec3>(p.x.data(), n),
                    std::span<const double>(p.radius.data(), n), m_splits);
}

void ParticleGasCoupling::deposit_solid_fraction(const particles::ParticleStore& p,
                                                 grid::Field& eps_s) const {
    // deposition.hpp's deposit_solid_fraction() over the compact stencils (the same products
    // and sums in the same order, plus zero-weight entries, which add nothing)
    eps_s.fill(0.0);
    const CellWindow w = window_of(eps_s);
    double* e = eps_s.data();
    const double inv_cell = 1.0 / m_layout.geometry().cell_volume();
    for (std::size_t i = 0; i < m_splits.size(); ++i) {
        const auto k = w.cells(m_splits[i]);
        const auto W = expand_weights(m_splits[i]);
        const double q = sphere_volume(p.radius[i]) * inv_cell;
        for (std::size_t j = 0; j < 8; ++j) e[k[j]] += W[j] * q;
    }
    grid::reverse_sum(eps_s);
    grid::exchange(eps_s);
}

void ParticleGasCoupling::exchange_heat(
    particles::ParticleStore& p, const thermal::ParticleFields& heat_fields,
    const GasHeatProperties& gas, const grid::Field* gas_temperature, double uniform_temperature,
    grid::Field* heat_density, std::vector<double>& conductance_sum, const MassReleases* releases,
    const MixtureProperties* mixture) const {
    const auto pf = m_fields.view(p);
    const auto hf = heat_fields.view(p);
    const ConvectionGas constants{gas.viscosity, gas.conductivity, gas.prandtl_cbrt()};
    const CellWindow mw = mixture ? mixture_window(*mixture) : CellWindow{};
    // h A of particle i in gas g (Pr^⅓ given: no cube root per particle)
    const auto conductance = [&](std::size_t i, const ConvectionGas& g) {
        return gas_particle_conductance(pf.gas_volume_fraction[i], pf.gas_density[i],
                                        pf.gas_velocity[i] - p.v[i], 2 * p.radius[i], g.viscosity,
                                        g.conductivity, g.prandtl_cbrt);
    };
    if (!gas_temperature) { // a bath: the particles' heat only
        for (std::size_t i = 0; i < m_splits.size(); ++i) {
            const double hA =
                conductance(i, mixture ? convection_gas(*mixture, mw.cells(m_splits[i]),
                                                        expand_weights(m_splits[i]))
                                       : constants);
            hf.heat_convection[i] = hA * (uniform_temperature - hf.temperature[i]);
            conductance_sum[i] += hA;
        }
        return;
    }
    PYROBED_VERIFY(heat_density, "exchange_heat: a gas temperature field without a heat field");
    heat_density->fill(0.0);
    const CellWindow w = window_of(*gas_temperature);
    const CellWindow wq = window_of(*heat_density);
    // fields of one layout and ghost width share their windows: one look-up of the cells
    const auto same_window = [&](const CellWindow& a) {
        return a.box.lo == w.box.lo && a.box.hi == w.box.hi && a.stride == w.stride;
    };
    const bool same = same_window(wq);
    const bool same_mix = mixture && same_window(mw);
    const double* T = gas_temperature->data();
    double* Q = heat_density->data();
    const double inv_cell = 1.0 / m_layout.geometry().cell_volume();
    for (std::size_t i = 0; i < m_splits.size(); ++i) {
        const auto k = w.cells(m_splits[i]);
        const auto kq = same ? k : wq.cells(m_splits[i]);
        const auto W = expand_weights(m_splits[i]);
        const double hA = conductance(
            i, !mixture ? constants
                        : convection_gas(*mixture, same_mix ? k : mw.cells(m_splits[i]), W));
        const double tp = hf.temperature[i];
        double q = 0.0;
        for (std::size_t j = 0; j < 8; ++j) {
            const double part = hA * W[j] * (T[k[j]] - tp);
            q += part;
            Q[kq[j]] -= part * inv_cell;
        }
        if (releases) {
            // the released gas enters the cell's energy equation at T_f (gas_energy.hpp); its
            // enthalpy above that, m c_p (T_p − T_f), is a heat source of the gas
            const double mcp = (releases->tar[i] * releases->tar_heat_capacity +
                                releases->gas[i] * releases->gas_heat_capacity) /
                               releases->dt * inv_cell;
            if (mcp != 0.0)
                for (std::size_t j = 0; j < 8; ++j) Q[kq[j]] += W[j] * mcp * (tp - T[k[j]]);
        }
        hf.heat_convection[i] = q;
        conductance_sum[i] += hA;
    }
    grid::reverse_sum(*heat_density);
    grid::exchange(*heat_density);
}

void ParticleGasCoupling::sample_gas(particles::ParticleStore& p, const grid::Field& eps_f,
                                     const grid::Field& rho_f, const grid::Field& pressure,
                                     const std::array<grid::Field, 3>& u,
                                     const MixtureProperties* mixture) {
    const auto pf = m_fields.view(p);
    // 1. The table: for every cell a stencil can touch (the owned cells and one ghost layer:
    //    an owned particle's centre is at most half the skin outside its block, so its
    //    stencil never reaches the second layer), the eight values the particles read,
    //    interleaved so that one stencil cell is one cache line: ε_f, ρ_f, u_f at the cell
    //    centre (the mean of its two d-faces) and ∇p (the mean of the gradients on its two
    //    d-faces, (p(c) − p(c − e_d)) / h_d). A face on a non-periodic domain boundary takes
    //    the gradient of the cell's other face: the wall and inlet ghosts hold the mirrored p
    //    of the pressure correction (zero normal gradient), not the physical pressure, which
    //    would halve −V ∇p in the boundary cells (the bottom layer of a bed at an inlet would
    //    never fluidize).
    const auto& geom = m_layout.geometry();
    const auto& n = geom.n;
    const auto& periodic = m_layout.periodic();
    grid::CellBox box = m_layout.owned_cells();
    for (std::size_t d = 0; d < 3; ++d) box.lo[d] -= 1, box.hi[d] += 1;
    // ... cut to the cells the stencils touch along the wall axes (a rank's block may reach
    // far above its bed; periodic axes keep the whole range for the images)
    Index3 lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
              std::numeric_limits<int>::max()};
    Index3 hi{std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
              std::numeric_limits<int>::min()};
    for (const DpvmSplits& sp : m_splits)
        for (std::size_t d = 0; d < 3; ++d) {
            lo[d] = std::min({lo[d], sp.cell[0][d], sp.cell[1][d]});
            hi[d] = std::max({hi[d], sp.cell[0][d], sp.cell[1][d]});
        }
    for (std::size_t d = 0; d < 3; ++d) {
        if (periodic[d]) continue;
        box.lo[d] = std::max(box.lo[d], lo[d]);
        box.hi[d] = std::max(box.lo[d], std::min(box.hi[d], hi[d] + 1)); // empty: no particles
    }
    const CellWindow tw = CellWindow::contiguous(box, window_of(eps_f).period);
    m_table.resize(table_width * tw.size());
    double* T = m_table.data();
    const Vec3 h = geom.spacing();
    const std::array<double, 3> inv_h{1.0 / h[0], 1.0 / h[1], 1.0 / h[2]};
    std::array<std::ptrdiff_t, 3> sp{}, su{}; // p's strides; u_d's stride along d
    for (int d = 0; d < 3; ++d) {
        sp[static_cast<std::size_t>(d)] = static_cast<std::ptrdiff_t>(pressure.stride(d));
        su[static_cast<std::size_t>(d)] =
            static_cast<std::ptrdiff_t>(u[static_cast<std::size_t>(d)].stride(d));
    }
    std::size_t row = 0;
    grid::Field::for_each(box, [&](int i, int j, int k) {
        const Index3 c{i, j, k};
        double* t = T + table_width * row++;
        t[0] = eps_f(i, j, k);
        t[1] = rho_f(i, j, k);
        const double* P = pressure.data() + pressure.index(i, j, k);
        for (int d = 0; d < 3; ++d) {
            const auto ud = static_cast<std::size_t>(d);
            const double* U = u[ud].data() + u[ud].index(i, j, k);
            t[2 + d] = 0.5 * (U[0] + U[su[ud]]);
            double g_lo = (P[0] - P[-sp[ud]]) * inv_h[ud];
            double g_hi = (P[sp[ud]] - P[0]) * inv_h[ud];
            const bool bounded = !periodic[ud] && n[ud] > 1;
            if (bounded && c[ud] == 0) g_lo = g_hi;
            if (bounded && c[ud] == n[ud] - 1) g_hi = g_lo;
            t[5 + d] = 0.5 * (g_lo + g_hi);
        }
    });
    // 2. Every particle: the sums of interpolate_scalar(), base + Σ_k w_k (φ_k − base), exact
    //    for constant fields, over the table rows of its stencil cells (the compact stencil's
    //    zero-weight entries add nothing).
    for (std::size_t i = 0; i < m_splits.size(); ++i) {
        const auto k = tw.cells(m_splits[i]);
        const auto W = expand_weights(m_splits[i]);
        const double* rows[8];
        for (std::size_t j = 0; j < 8; ++j) rows[j] = T + table_width * k[j];
        double v[table_width];
        for (int q = 0; q < table_width; ++q) {
            const double base = rows[7][q];
            double acc = 0.0;
            for (std::size_t j = 0; j < 7; ++j) acc += W[j] * (rows[j][q] - base);
            v[q] = base + acc;
        }
        pf.gas_volume_fraction[i] = v[0];
        pf.gas_density[i] = v[1];
        pf.gas_velocity[i] = {v[2], v[3], v[4]};
        pf.gas_pressure_gradient[i] = {v[5], v[6], v[7]};
    }
    // 3. The drag law's coefficients for this frozen gas (FrozenDrag), the gas values checked
    //    once here for the sub-steps to come (a problem naming the particle goes to failure();
    //    the particle gets no drag until the caller's agreement point ends the run); μ the
    //    gas's constant, or the mixture's at the particle (the same stencil and sums as ε_f)
    const CellWindow mw = mixture ? mixture_window(*mixture) : CellWindow{};
    std::visit(
        [&](const auto& law) {
            constexpr double inf = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < m_splits.size(); ++i) {
                const double r = p.radius[i];
                const double mu =
                    mixture ? interpolate_cells(mixture->viscosity->data(), mw.cells(m_splits[i]),
                                                expand_weights(m_splits[i]))
                            : m_mu;
                const DragInput in{pf.gas_volume_fraction[i], pf.gas_density[i], mu, 2 * r, 0.0};
                if (!(in.eps_f > 0.0 && in.eps_f <= 1.0 && in.rho_f > 0.0 && in.rho_f < inf &&
                      in.d_p > 0.0 && in.d_p < inf)) [[unlikely]] {
                    record_drag_problem(m_failure, in, p, i);
                    pf.gas_drag_law[i] = {0.0, 0.0, 0.0}; // K = 0: finite until agreed
                    continue;
                }
                const FrozenDrag f = law.freeze(in, sphere_volume(r));
                pf.gas_drag_law[i] = {f.a, f.b, f.c};
            }
        },
        m_law);
}

namespace {

/// The slip of a particle is not finite (its velocity is NaN or Inf): check_drag_input()
/// names the problem and the particle, recorded in f (out of line: the loop keeps its values
/// in registers).
[[gnu::cold, gnu::noinline]] void record_slip_problem(LocalFailure& f,
                                                      const particles::ParticleStore& p,
                                                      const ParticleFields& fields, std::size_t i,
                                                      double mu, double slip) {
    const auto pf = fields.view(p);
    record_drag_problem(
        f, {pf.gas_volume_fraction[i], pf.gas_density[i], mu, 2 * p.radius[i], slip}, p, i);
}

} // namespace

void ParticleGasCoupling::add_forces(particles::ParticleStore& p) const {
    const auto pf = m_fields.view(p);
    // K from the law's frozen coefficients (sample_gas(), FrozenDrag): one square root and no
    // division per particle and sub-step
    constexpr double inf = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        const Vec3 slip = pf.gas_velocity[i] - p.v[i];
        const double s = norm(slip);
        if (!(s < inf)) [[unlikely]] {
            record_slip_problem(m_failure, p, m_fields, i, m_mu, s);
            pf.drag[i] = Vec3{};
            continue; // no coupling force on it: agreed at the next fluid step or guard
        }
        const Vec3 f = pf.gas_drag_law[i];
        const double k = frozen_k({f.x, f.y, f.z}, s);
        const double vol = sphere_volume(p.radius[i]);
        const Vec3 drag = k * slip; // f_d = K (u_f − v), recorded as drag_force
        p.force[i] += drag - vol * pf.gas_pressure_gradient[i];
        pf.drag[i] = drag;
        pf.drag_coefficient_sum[i] += k;
        pf.drag_momentum_sum[i] += k * p.v[i];
    }
}

void ParticleGasCoupling::deposit_exchange(particles::ParticleStore& p,
                                           std::array<grid::Field, 3>& K_face,
                                           std::array<grid::Field, 3>& S_face, grid::Field* eps_s,
                                           const MassReleases* releases) {
    const auto pf = m_fields.view(p);
    const std::size_t n = m_splits.size();
    const double w = 1.0 / (m_substeps * m_layout.geometry().cell_volume());
    grid::Field& k_cell = m_k_cell;
    std::array<grid::Field, 3>& s_cell = m_s_cell;
    k_cell.fill(0.0);
    for (auto& f : s_cell) f.fill(0.0);
    // deposit_scalar() of Σ K and deposit_vector() of Σ K v fused into one pass over the
    // stencils (the same products and sums in the same order); the same pass sums the mean
    // drag, Σ K (u_f − v) = u_f Σ K − Σ K v (u_f is frozen over the sub-steps), and restarts
    // the particles' sums
    const CellWindow wc = window_of(k_cell);
    double* kc = k_cell.data();
    double* sc[3] = {s_cell[0].data(), s_cell[1].data(), s_cell[2].data()};
    m_mean_drag = {};
    // with eps_s: deposit_solid_fraction() in the same pass (its stencils are these)
    double* es = nullptr;
    const double inv_cell = 1.0 / m_layout.geometry().cell_volume();
    if (eps_s) {
        PYROBED_VERIFY(eps_s->allocated().lo == k_cell.allocated().lo &&
                           eps_s->allocated().hi == k_cell.allocated().hi,
                       "deposit_exchange: eps_s is not a cell field of the coupling's layout");
        eps_s->fill(0.0);
        es = eps_s->data();
    }
    // with releases: R_f, R_tar, R_gas (their windows are k_cell's: same layout and ghosts)
    double *rm = nullptr, *rt = nullptr, *rg = nullptr;
    double release_scale = 0.0;
    if (releases) {
        for (grid::Field* f : {releases->mass, releases->tar_source, releases->gas_source}) {
            PYROBED_VERIFY(f && f->allocated().lo == k_cell.allocated().lo &&
                               f->allocated().hi == k_cell.allocated().hi,
                           "deposit_exchange: a release source is not a cell field of the "
                           "coupling's layout");
            f->fill(0.0);
        }
        PYROBED_VERIFY(releases->dt > 0.0 && releases->tar.size() >= n && releases->gas.size() >= n,
                       "deposit_exchange: releases of "
                           << releases->tar.size() << " particles over " << releases->dt << " s");
        rm = releases->mass->data();
        rt = releases->tar_source->data();
        rg = releases->gas_source->data();
        release_scale = inv_cell / releases->dt;
    }
    for (std::size_t i = 0; i < n; ++i) {
        const auto k = wc.cells(m_splits[i]);
        const auto W = expand_weights(m_splits[i]);
        if (rm && (releases->tar[i] != 0.0 || releases->gas[i] != 0.0)) {
            // R_k = m_k W / (Δt V_cell); R_f = R_tar + R_gas; I_pf = R_f v_p into S
            const double r_tar = releases->tar[i] * release_scale;
            const double r_gas = releases->gas[i] * release_scale;
            const Vec3 rv = (r_tar + r_gas) * p.v[i];
            for (std::size_t j = 0; j < 8; ++j) {
                const std::ptrdiff_t c = k[j];
                const double a = W[j] * r_tar, b = W[j] * r_gas;
                rt[c] += a;
                rg[c] += b;
                rm[c] += a + b;
                sc[0][c] += W[j] * rv.x;
                sc[1][c] += W[j] * rv.y;
                sc[2][c] += W[j] * rv.z;
            }
        }
        if (es) {
            const double q = sphere_volume(p.radius[i]) * inv_cell;
            for (std::size_t j = 0; j < 8; ++j) es[k[j]] += W[j] * q;
        }
        const double K = pf.drag_coefficient_sum[i];
        const Vec3 Kv = pf.drag_momentum_sum[i];
        const double kv = w * K;
        const Vec3 mv = w * Kv;
        for (std::size_t j = 0; j < 8; ++j) {
            const std::ptrdiff_t c = k[j];
            kc[c] += W[j] * kv;
            sc[0][c] += W[j] * mv.x;
            sc[1][c] += W[j] * mv.y;
            sc[2][c] += W[j] * mv.z;
        }
        m_mean_drag += (1.0 / m_substeps) * (K * pf.gas_velocity[i] - Kv);
        pf.drag_coefficient_sum[i] = 0.0;
        pf.drag_momentum_sum[i] = Vec3{};
    }
    if (eps_s) grid::reverse_sum(*eps_s), grid::exchange(*eps_s);
    grid::reverse_sum(k_cell);
    grid::exchange(k_cell);
    for (auto& f : s_cell) grid::reverse_sum(f), grid::exchange(f);
    if (releases)
        for (grid::Field* f : {releases->mass, releases->tar_source, releases->gas_source})
            grid::reverse_sum(*f), grid::exchange(*f);

    // each cell gives half of its value to each of its two faces along d (a boundary face gets
    // half of its one cell), so Σ faces = Σ cells. Only faces next to a cell with K > 0 or a
    // release (own or ghost: S = Σ K v + Σ R v is 0 where both are) can be non-zero: the others
    // keep the fill's 0, and the loop covers the box of those cells (a rank's block may reach far
    // above its bed)
    const auto& g = m_layout.geometry();
    grid::CellBox scan = m_layout.owned_cells();
    for (std::size_t d = 0; d < 3; ++d) scan.lo[d] -= 1, scan.hi[d] += 1;
    grid::CellBox busy{scan.hi, scan.lo}; // empty: lo > hi
    grid::Field::for_each(scan, [&](int i, int j, int k) {
        if (k_cell(i, j, k) == 0.0 && (!releases || (*releases->mass)(i, j, k) == 0.0)) return;
        const Index3 c{i, j, k};
        for (std::size_t d = 0; d < 3; ++d) {
            busy.lo[d] = std::min(busy.lo[d], c[d]);
            busy.hi[d] = std::max(busy.hi[d], c[d] + 1);
        }
    });
    for (int d = 0; d < 3; ++d) {
        const auto ud = static_cast<std::size_t>(d);
        const bool periodic = m_layout.periodic()[ud];
        auto& kf = K_face[ud];
        auto& sf = S_face[ud];
        kf.fill(0.0);
        sf.fill(0.0);
        // flat offsets: k_cell and s_cell share their storage; the cell below a face is one
        // stride down; a cell beyond a wall contributes 0
        const double* kd = k_cell.data();
        const double* sd = s_cell[ud].data();
        const auto down = static_cast<std::ptrdiff_t>(k_cell.stride(d));
        const int nd = g.n[ud];
        grid::CellBox faces = kf.owned(); // ∩ the faces of the busy cells (+1 along d)
        for (std::size_t e = 0; e < 3; ++e) {
            faces.lo[e] = std::max(faces.lo[e], busy.lo[e]);
            faces.hi[e] = std::min(faces.hi[e], busy.hi[e] + (e == ud ? 1 : 0));
        }
        grid::Field::for_each(faces, [&](int i, int j, int k) {
            const int at = Index3{i, j, k}[ud]; // the face's index along d = the cell above
            const bool has_up = periodic || at < nd, has_down = periodic || at > 0;
            const auto c = static_cast<std::ptrdiff_t>(k_cell.index(i, j, k));
            const double k_up = has_up ? kd[c] : 0.0, k_down = has_down ? kd[c - down] : 0.0;
            const double s_up = has_up ? sd[c] : 0.0, s_down = has_down ? sd[c - down] : 0.0;
            kf(i, j, k) = 0.5 * (k_up + k_down);
            sf(i, j, k) = 0.5 * (s_up + s_down);
        });
        grid::exchange(kf);
        grid::exchange(sf);
    }
}

} // namespace pyrobed::coupling
