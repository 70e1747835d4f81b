#include "simulation/gas_phase.hpp"

#include "base/agreed_failure.hpp"
#include "base/error.hpp"
#include "grid/halo.hpp"
#include "grid/redistribute.hpp"

#include <algorithm>
#include <vector>

namespace pyrobed::simulation {

namespace {
std::array<grid::Field, 3> face_fields(const grid::Layout& l) {
    return {grid::Field(l, grid::Stagger::face_x), grid::Field(l, grid::Stagger::face_y),
            grid::Field(l, grid::Stagger::face_z)};
}
} // namespace

namespace {
/// Do the two layouts give every rank the same cells? (Then the coupling works on the gas
/// state itself and nothing moves.) Collective.
bool same_blocks(const grid::Layout& a, const grid::Layout& b) {
    int same = a.owned_cells().lo == b.owned_cells().lo && a.owned_cells().hi == b.owned_cells().hi;
    MPI_Allreduce(MPI_IN_PLACE, &same, 1, MPI_INT, MPI_LAND, a.comm());
    return same != 0;
}
} // namespace

GasPhase::GasPhase(const GasCase& c, const grid::GridGeometry& geometry,
                   const decomposition::Decomposition& dec, const SceneFields& fields,
                   bool convection, const ChemistryCase* chemistry)
    : m_layout(grid::balanced_layout(geometry, dec.periodic(), dec.comm(), 2))
    , m_coupling_layout(geometry, dec, 2)
    , m_shared(same_blocks(m_layout, m_coupling_layout))
    , m_solver(m_layout, c.params, c.bc)
    , m_state(m_solver.make_state(1.0, 0.0))
    , m_fields(*fields.coupling)
    , m_heat_fields(convection ? fields.thermal : std::nullopt)
    , m_heat_properties{c.params.viscosity, c.params.heat_capacity, c.params.conductivity}
    , m_coupling(m_coupling_layout, coupling::drag_law_from_name(c.drag), c.substeps,
                 c.params.viscosity, *fields.coupling)
    , m_eps_s(m_coupling_layout, grid::Stagger::cell)
    , m_k(face_fields(m_coupling_layout))
    , m_s(face_fields(m_coupling_layout))
    , m_substeps(c.substeps)
    , m_case(c)
    , m_inject_gas_fraction(fault_injection_step("gas_fraction", dec.comm())) {
    if (!m_shared) {
        m_k_gas = face_fields(m_layout);
        m_s_gas = face_fields(m_layout);
        m_eps_f_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        m_rho_f_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        m_p_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        m_u_c = face_fields(m_coupling_layout);
    }
    if (m_heat_fields && c.params.thermal()) {
        m_q_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        if (!m_shared) {
            m_q_gas = grid::Field(m_layout, grid::Stagger::cell);
            m_t_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        }
    }
    if (chemistry && chemistry->enabled && fields.chemistry) {
        m_chem_fields = fields.chemistry;
        m_tar_cp = chemistry->tar_heat_capacity;
        m_gas_cp = chemistry->gas_heat_capacity;
        m_r_c = grid::Field(m_coupling_layout, grid::Stagger::cell);
        m_species_c.emplace_back(m_coupling_layout, grid::Stagger::cell);
        m_species_c.emplace_back(m_coupling_layout, grid::Stagger::cell);
        if (!m_shared) {
            m_r_gas = grid::Field(m_layout, grid::Stagger::cell);
            m_species_gas.emplace_back(m_layout, grid::Stagger::cell);
            m_species_gas.emplace_back(m_layout, grid::Stagger::cell);
        }
    }
    if (m_solver.species()) {
        m_mixture_on = true;
        for (auto& f : m_mix_gas) f = grid::Field(m_layout, grid::Stagger::cell);
        if (!m_shared)
            for (auto& f : m_mix_c) f = grid::Field(m_coupling_layout, grid::Stagger::cell);
    }
    apply_ramps();
}

// ---------------------------------------------------------------- the mixture in the coupling

void GasPhase::update_mixture_properties() {
    if (!m_mixture_on) return;
    // the rule of SpeciesTransport::update_mixture (mass-fraction weighted μ, k, c_p), from
    // the state's Y (ghosts complete after the transport and after complete_ghosts()): a
    // function of the state alone, so a resumed run reads the same values
    const auto& t = m_solver.species()->params().table;
    const grid::Field& yt = fluid::SpeciesTransport::mass_fraction(m_state, 0);
    const grid::Field& yg = fluid::SpeciesTransport::mass_fraction(m_state, 1);
    auto &mu = m_mix_gas[0], &k = m_mix_gas[1], &cp = m_mix_gas[2], &pr3 = m_mix_gas[3];
    grid::Field::for_each(yt.allocated(), [&](int i, int j, int l) {
        const double a = yt(i, j, l), b = yg(i, j, l), c = 1.0 - a - b;
        mu(i, j, l) = c * t[0].viscosity + a * t[1].viscosity + b * t[2].viscosity;
        k(i, j, l) = c * t[0].conductivity + a * t[1].conductivity + b * t[2].conductivity;
        cp(i, j, l) = c * t[0].heat_capacity + a * t[1].heat_capacity + b * t[2].heat_capacity;
        pr3(i, j, l) =
            coupling::GasHeatProperties{mu(i, j, l), cp(i, j, l), k(i, j, l)}.prandtl_cbrt();
    });
    if (m_shared) return;
    grid::redistribute({&m_mix_gas[0], &m_mix_gas[1], &m_mix_gas[2], &m_mix_gas[3]},
                       {&m_mix_c[0], &m_mix_c[1], &m_mix_c[2], &m_mix_c[3]});
    for (auto& f : m_mix_c) grid::exchange(f); // the stencils read one ghost layer
}

std::optional<coupling::MixtureProperties> GasPhase::mixture() const {
    if (!m_mixture_on) return std::nullopt;
    const auto& mix = m_shared ? m_mix_gas : m_mix_c;
    return coupling::MixtureProperties{&mix[0], &mix[1], &mix[2], &mix[3]};
}

std::optional<coupling::MassReleases> GasPhase::releases(const particles::ParticleStore& p) {
    if (!m_chem_fields) return std::nullopt;
    coupling::MassReleases r;
    const auto& tar = p[m_chem_fields->tar_released];
    const auto& gas = p[m_chem_fields->gas_released];
    r.tar = std::span<const double>(tar.data(), p.n_owned());
    r.gas = std::span<const double>(gas.data(), p.n_owned());
    r.dt = m_solver.params().dt;
    r.mass = &m_r_c;
    r.tar_source = &m_species_c[0];
    r.gas_source = &m_species_c[1];
    r.tar_heat_capacity = m_tar_cp;
    r.gas_heat_capacity = m_gas_cp;
    return r;
}

fluid::CouplingInputs GasPhase::coupling_inputs() const {
    fluid::CouplingInputs in;
    in.drag_coefficient = m_shared ? &m_k : &m_k_gas;
    in.drag_source = m_shared ? &m_s : &m_s_gas;
    if (m_q_c.size() > 0) in.heat_source = m_shared ? &m_q_c : &m_q_gas;
    if (m_chem_fields) {
        in.mass_source = m_shared ? &m_r_c : &m_r_gas;
        in.species_source = m_shared ? &m_species_c : &m_species_gas;
    }
    return in;
}

void GasPhase::exchange_heat(particles::ParticleStore& p) {
    m_conductance.assign(p.n_owned(), 0.0);
    const auto mix = mixture();
    if (!m_case.params.thermal()) {
        // the isothermal gas is a bath at its temperature: it gives heat and receives none
        m_coupling.exchange_heat(p, *m_heat_fields, m_heat_properties, nullptr,
                                 m_case.params.temperature, nullptr, m_conductance, nullptr,
                                 mix ? &*mix : nullptr);
        return;
    }
    // the gas has not changed since the last sample(), which copied T_f to the particles' blocks
    const grid::Field* T = m_shared ? &m_state.temperature : &m_t_c;
    const auto rel = releases(p);
    m_coupling.exchange_heat(p, *m_heat_fields, m_heat_properties, T, 0.0, &m_q_c, m_conductance,
                             rel ? &*rel : nullptr, mix ? &*mix : nullptr);
}

void GasPhase::apply_ramps() {
    // the velocity at the end of the coming step, time + Δt_f
    const double t = m_state.time + m_solver.params().dt;
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
            const auto& bc =
                m_case.bc.face[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)];
            if (bc.type != fluid::GasBcType::velocity_inlet) continue;
            const double ramp =
                m_case.inlet_ramp_s[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)];
            const double f = ramp > 0 ? std::min(1.0, t / ramp) : 1.0;
            m_solver.set_inlet_velocity(a, side == 0 ? -1 : +1, f * bc.velocity);
        }
    // mass-inlet patches: the same linear ramp of ṁ; recomputed from the case every step, so a
    // restart needs no extra state
    for (std::size_t q = 0; q < m_case.bc.mass_inlets.size(); ++q) {
        const double ramp = m_case.mass_inlet_ramp_s[q];
        const double f = ramp > 0 ? std::min(1.0, t / ramp) : 1.0;
        m_solver.set_mass_inlet_flow(q, f * m_case.bc.mass_inlets[q].mass_flow);
    }
}

void GasPhase::update_volume_fraction(const particles::ParticleStore& p) {
    m_coupling.map(p);
    m_coupling.deposit_solid_fraction(p, m_eps_s);
    set_gas_fraction();
}

void GasPhase::set_gas_fraction() {
    grid::Field& eps_f = m_shared ? m_state.eps_f : m_eps_f_c;
    LocalFailure& failure = m_coupling.failure();
    grid::Field::for_each(m_coupling_layout.owned_cells(), [&](int i, int j, int k) {
        double eps = 1.0 - m_eps_s(i, j, k);
        if (!(eps > 0.0)) [[unlikely]] {
            // rank-local: recorded, agreed at the end of the fluid step (sample())
            failure.record("gas volume fraction " + std::to_string(eps) + " in cell (" +
                           std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                           "): the particles in it fill more than the cell. Likely "
                           "cause: cells too small for the particles or an extreme "
                           "overlap; remedy: coarser gas.cells");
            eps = 1.0; // as if empty: the gas step stays finite until the agreement point
        }
        eps_f(i, j, k) = eps;
    });
}

void GasPhase::inject_overfilled_cell() {
    // test-only (PYROBED_FAULT_INJECT=gas_fraction:rank=<r>:step=<n>): the DEM step of this
    // fluid step is (completed fluid steps + 1) × sub-steps
    if ((m_state.step + 1) * m_substeps < m_inject_gas_fraction) return;
    m_inject_gas_fraction = -1;
    const grid::CellBox& own = m_coupling_layout.owned_cells();
    m_eps_s(own.lo[0], own.lo[1], own.lo[2]) = 1.25; // particles overfill the first owned cell
}

void GasPhase::agree_failures() const {
    agree_failure(m_coupling_layout.comm(), m_coupling.failure());
}

void GasPhase::to_gas_blocks() {
    if (m_shared) return;
    if (m_chem_fields)
        grid::redistribute({&m_r_c, &m_species_c[0], &m_species_c[1]},
                           {&m_r_gas, &m_species_gas[0], &m_species_gas[1]});
    if (m_q_c.size() > 0)
        grid::redistribute(
            {&m_eps_f_c, &m_k[0], &m_k[1], &m_k[2], &m_s[0], &m_s[1], &m_s[2], &m_q_c},
            {&m_state.eps_f, &m_k_gas[0], &m_k_gas[1], &m_k_gas[2], &m_s_gas[0], &m_s_gas[1],
             &m_s_gas[2], &m_q_gas});
    else
        grid::redistribute({&m_eps_f_c, &m_k[0], &m_k[1], &m_k[2], &m_s[0], &m_s[1], &m_s[2]},
                           {&m_state.eps_f, &m_k_gas[0], &m_k_gas[1], &m_k_gas[2], &m_s_gas[0],
                            &m_s_gas[1], &m_s_gas[2]});
}

void GasPhase::start(particles::ParticleStore& p) {
    update_volume_fraction(p);
    to_gas_blocks();
    // both levels of ε_f start equal: no spurious ∂ε_f/∂t in the first step
    m_state.eps_f_prev = m_state.eps_f;
    m_solver.complete_ghosts(m_state);
    const auto check = m_solver.check_time_step(m_state);
    if (!check.ok()) throw InputError("gas.dt_s: " + fluid::describe_time_step(check));
    sample(p);
}

void GasPhase::restart() {
    apply_ramps();
    m_solver.complete_ghosts(m_state);
    copy_temperature();          // what sample() leaves for the next deposit's heat exchange
    update_mixture_properties(); // likewise (the drag's μ is in the particles' frozen law)
}

void GasPhase::copy_temperature() {
    if (m_t_c.size() == 0) return; // shared blocks, or no heat exchange with a thermal gas
    grid::redistribute({&m_state.temperature}, {&m_t_c});
    grid::exchange(m_t_c); // the stencils read one ghost layer, never beyond a wall
}

void GasPhase::take_state(const GasPhase& old) {
    const fluid::GasState& a = old.m_state;
    fluid::GasState& b = m_state;
    b.scalars.clear(); // the species mass fractions: named_fields() lists their values
    for (const auto& sc : a.scalars)
        b.scalars.push_back({sc.name, grid::Field(m_layout, grid::Stagger::cell), {}});
    std::vector<const grid::Field*> from;
    std::vector<grid::Field*> to;
    for (const auto& [name, f] : fluid::named_fields(a)) from.push_back(f);
    for (const auto& [name, f] : fluid::named_fields(b)) to.push_back(f);
    grid::redistribute(from, to);
    m_coupling.failure() = old.m_coupling.failure(); // a pending problem stays pending
    b.time = a.time;
    b.step = a.step;
    restart();
}

double GasPhase::pressure_drop(int d) const {
    const auto ud = static_cast<std::size_t>(d);
    const int last = m_layout.geometry().n[ud] - 1;
    double sums[4] = {0, 0, 0, 0}; // bottom sum, bottom count, top sum, top count
    grid::Field::for_each(m_layout.owned_cells(), [&](int i, int j, int k) {
        const grid::Index3 c{i, j, k};
        if (c[ud] == 0) sums[0] += m_state.p(c), sums[1] += 1;
        if (c[ud] == last) sums[2] += m_state.p(c), sums[3] += 1;
    });
    MPI_Allreduce(MPI_IN_PLACE, sums, 4, MPI_DOUBLE, MPI_SUM, m_layout.comm());
    return sums[0] / sums[1] - sums[2] / sums[3];
}

void GasPhase::receive_particles(particles::ParticleStore& p) {
    // stencils at the new positions; ε_s and the averages of the sub-steps just done in one
    // pass over them; ε_f
    m_coupling.map(p);
    const auto rel = releases(p);
    m_coupling.deposit_exchange(p, m_k, m_s, &m_eps_s, rel ? &*rel : nullptr);
    if (rel) {
        // what the gas receives: Σ over the owned cells of R V Δt_f (after the reverse sum)
        const double v_dt = m_coupling_layout.geometry().cell_volume() * rel->dt;
        m_release_received = {};
        grid::Field::for_each(m_coupling_layout.owned_cells(), [&](int i, int j, int k) {
            m_release_received[0] += m_r_c(i, j, k) * v_dt;
            m_release_received[1] += m_species_c[0](i, j, k) * v_dt;
            m_release_received[2] += m_species_c[1](i, j, k) * v_dt;
        });
    }
    if (m_heat_fields) exchange_heat(p);
    if (m_inject_gas_fraction >= 0) [[unlikely]]
        inject_overfilled_cell();
    set_gas_fraction();
    to_gas_blocks();
    apply_ramps();
}

void GasPhase::predict() {
    m_solver.predict(m_state, coupling_inputs());
}

fluid::PressureSolveResult GasPhase::project() {
    try {
        return m_solver.project(m_state);
    } catch (const NumericalError&) {
        // the pressure solver's failures are agreed (every rank is here); a rank-local problem
        // recorded earlier in this fluid step is the likelier cause and is reported instead
        agree_failures();
        throw;
    }
}

fluid::GasStepReport GasPhase::correct() {
    return m_solver.correct(m_state, coupling_inputs());
}

void GasPhase::sample(particles::ParticleStore& p) {
    const fluid::GasState& s = m_state;
    update_mixture_properties();
    const auto mix = mixture();
    if (m_shared) {
        m_coupling.sample_gas(p, s.eps_f, s.rho_f, s.p, s.u, mix ? &*mix : nullptr);
        agree_failures();
        return;
    }
    std::vector<const grid::Field*> from{&s.eps_f, &s.rho_f, &s.p, &s.u[0], &s.u[1], &s.u[2]};
    std::vector<grid::Field*> to{&m_eps_f_c, &m_rho_f_c, &m_p_c, &m_u_c[0], &m_u_c[1], &m_u_c[2]};
    if (m_t_c.size() > 0) // T_f for the next deposit's heat exchange, in the same message
        from.push_back(&s.temperature), to.push_back(&m_t_c);
    grid::redistribute(from, to);
    // halo exchange only: sample_gas() reads no ghost beyond a wall (stencils stay inside the
    // domain on wall axes; the boundary cells' pressure gradient takes their inner face)
    for (grid::Field* f : to) grid::exchange(*f);
    m_coupling.sample_gas(p, m_eps_f_c, m_rho_f_c, m_p_c, m_u_c, mix ? &*mix : nullptr);
    agree_failures();
}

} // namespace pyrobed::simulation
