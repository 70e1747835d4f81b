#include "simulation/simulation.hpp"
#include "simulation/particle_check.hpp"
#include "simulation/scene.hpp"

#include "base/agreed_failure.hpp"
#include "base/error.hpp"
#include "base/log.hpp"
#include "coupling/dpvm.hpp"
#include "fluid/gas_guard.hpp"
#include "grid/layout.hpp"
#include "particles/insertion.hpp"
#include "particles/integrator.hpp"
#include "particles/spatial_sort.hpp"
#include "thermal/heat_laws.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace pyrobed::simulation {

namespace {
std::string fmt_g(double v, int prec = 4) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", prec, v);
    return b;
}
std::string fmt_vec(const Vec3& x) {
    return "(" + fmt_g(x.x, 6) + ", " + fmt_g(x.y, 6) + ", " + fmt_g(x.z, 6) + ") m";
}
} // namespace

Simulation::Simulation(const Case& c, MPI_Comm sim_comm)
    : m_case(c)
    , m_comm(sim_comm)
    , m_fields(declare_scene_fields(m_p, c)) {
    MPI_Comm_rank(m_comm, &m_rank);
    MPI_Comm_size(m_comm, &m_size);
    m_material_names = simulation::material_names(c);
    m_model = contact_model(c); // with the collision-time limit (stability.min_tc_steps)
    m_walls = contact::box_walls(c.domain.lo_m, c.domain.hi_m, c.domain.periodic);
    // outlet faces open to particles (removal.outlets) have no particle wall
    std::erase_if(m_walls, [&](const contact::Wall& w) {
        return c.removal
            .open_face[static_cast<std::size_t>(w.axis)][static_cast<std::size_t>(w.side)];
    });
    m_feed_states.resize(c.feeders.size());
    for (const auto& f : m_p.fields())
        if (f.info.recorded && std::holds_alternative<std::vector<double>*>(f.data)) {
            m_exit_fields.push_back(f.info.name);
            m_exit_field_ids.push_back(m_p.id_of<double>(f.info.name));
        }
    m_dt = c.time.dt_s;
    m_skin = c.neighbor.skin_m;
    if (c.heat.enabled) {
        const auto n = static_cast<std::size_t>(m_model.n_materials);
        std::vector<double> kn(n * n), kn_wall(n);
        for (std::size_t a = 0; a < n; ++a) {
            kn_wall[a] = m_model.wall[a].kn;
            for (std::size_t b = 0; b < n; ++b) kn[a * n + b] = m_model.pair[a * n + b].kn;
        }
        m_conduction = thermal::make_conduction_model(c.heat, kn, kn_wall, gas_conductivity(c));
        if (c.stability.min_tc_steps > 0) // the softened springs of light pairs
            for (std::size_t a = 0; a < n; ++a) {
                m_conduction.wall_mass_limit.push_back(m_model.wall[a].m_limit);
                m_conduction.wall_stiffness_per_mass.push_back(m_model.wall[a].k_per_mass);
                for (std::size_t b = 0; b < n; ++b) {
                    m_conduction.mass_limit.push_back(m_model.pair[a * n + b].m_limit);
                    m_conduction.stiffness_per_mass.push_back(m_model.pair[a * n + b].k_per_mass);
                }
            }
        for (const auto& w : m_walls)
            m_heat_walls.push_back({w.axis, w.position, w.side == 0 ? +1 : -1});
        for (const auto& tm : c.heat.materials)
            m_inv_heat_capacity.push_back(1.0 / tm.heat_capacity);
    }
    if (c.chemistry.enabled) set_up_reactions();
    m_budget_on = c.chemistry.enabled || !c.feeders.empty() || c.removal.any();
    build_tasks();
}

void Simulation::build_tasks() {
    const auto timer = [&](const char* name) { return m_timers.id(name); };
    // the timing table's rows in a fixed order, whatever the order of the tasks
    for (const char* name : {"integrate", "neighbor", "comm", "pair", "wall", "guards", "output"})
        timer(name);
    if (m_case.gas.enabled)
        for (const char* name : {"coupling", "fluid", "pressure"}) timer(name);
    t_integrate = timer("integrate");
    t_guards = timer("guards");
    t_output = timer("output");
    const auto add = [&](std::string name, Cadence cadence, std::int64_t every,
                         std::string cadence_name, std::string needs, int timer_id,
                         std::function<void()> run) {
        m_tasks.push_back({std::move(name), cadence, every, std::move(cadence_name),
                           std::move(needs), timer_id, std::move(run)});
    };
    constexpr auto each = Cadence::every_step;
    const std::string every_step = "every step";
    // one DEM step: velocity-Verlet kick and drift, the rebuild vote, lists, forces
    add("kick, drift", each, 1, every_step, "particles", t_integrate, [this] { kick_drift(); });
    add("vote, ghosts", each, 1, every_step, "particles", timer("comm"), [this] { vote(); });
    add("rebuild lists", Cadence::at_list_build, 1, "at list builds", "particles",
        timer("neighbor"), [this] { rebuild(); });
    add("contact forces", each, 1, every_step, "particles", timer("pair"),
        [this] { pair_forces(); });
    if (!m_walls.empty())
        add("wall forces", each, 1, every_step, "walls", timer("wall"), [this] { wall_forces(); });
    if (m_case.gas.enabled)
        add("drag", each, 1, every_step, "gas", timer("coupling"), [this] { drag_forces(); });
    add("clock", each, 1, every_step, "particles", -1, [this] {
        // the closing half kick waits: the next kick_drift applies it in its own pass, unless
        // someone looks at the velocities first (complete_kick()); nothing below reads them
        m_kick_pending = true;
        ++m_step;
        m_time += m_dt;
    });
    // after the DEM step, at their own cadences (the step count is the new one)
    const auto& heat = m_case.heat;
    // pyrolysis: before the deposit that hands its releases to the gas (reaction_every())
    if (m_case.chemistry.enabled)
        add("reactions", Cadence::every_n_steps, reaction_every(),
            m_case.gas.enabled ? "every fluid step (" + std::to_string(reaction_every()) + " steps)"
                               : "every " + std::to_string(reaction_every()) + " steps",
            "chemistry", timer("reactions"), [this] { reaction_step(); });
    const bool conduction =
        heat.enabled && (heat.contact != thermal::ContactConduction::none || heat.pfp);
    if (conduction) {
        const std::int64_t n = heat.every_steps;
        add("conduction", Cadence::every_n_steps, n,
            n == 1 ? every_step : "every " + std::to_string(n) + " steps", "heat", timer("heat"),
            [this] { heat_step(); });
    }
    if (m_case.gas.enabled) {
        const std::int64_t n = m_case.gas.substeps;
        const std::string fluid = "every fluid step (" + std::to_string(n) + " steps)";
        const int t_coupling = timer("coupling"), t_fluid = timer("fluid");
        const auto gas = Cadence::every_n_steps;
        add("deposit", gas, n, fluid, "gas", t_coupling, [this] { m_gas->receive_particles(m_p); });
        if (heat.enabled && heat.convection) // the exchange ran in the deposit, cell by cell
            add("convection", gas, n, fluid, "heat", timer("heat"), [this] { convection_step(); });
        add("gas predictor", gas, n, fluid, "gas", t_fluid, [this] {
            m_gas->predict();
            check_gas_state(/*after_corrector=*/false); // docs/stability.md
        });
        add("pressure solve", gas, n, fluid, "gas", timer("pressure"), [this] {
            try {
                m_gas_report.pressure = m_gas->project();
            } catch (const NumericalError& e) {
                // agreed by the solver (every rank is here with the same message): add the step
                // and the remedies that are case keys (docs/stability.md)
                throw NumericalError(pressure_failure(e.what()));
            }
        });
        add("gas corrector", gas, n, fluid, "gas", t_fluid, [this] {
            const auto pressure = m_gas_report.pressure;
            m_gas_report = m_gas->correct();
            m_gas_report.pressure = pressure;
            check_gas_state(/*after_corrector=*/true); // docs/stability.md
            if (m_budget_on) account_gas_step();
        });
        add("sample gas", gas, n, fluid, "gas", t_coupling, [this] { m_gas->sample(m_p); });
    }
    const std::int64_t check = m_case.stability.check_every;
    add("guards", Cadence::every_n_steps, check, "every " + std::to_string(check) + " steps",
        "particles", t_guards, [this] { check_health(); });
}

std::string Simulation::task_table() const {
    return describe_tasks(m_tasks, m_timers.names());
}

// ---------------------------------------------------------------- reactions

void Simulation::set_up_reactions() {
    const auto& ch = m_case.chemistry;
    m_reaction.material = ch.material;
    m_reaction.kinetics = ch.kinetics;
    m_reaction.heat_capacity =
        m_case.heat.materials.at(static_cast<std::size_t>(ch.material)).heat_capacity;
    m_reaction.char_heat_capacity = ch.char_heat_capacity;
    m_reaction.reference_temperature = budget_reference_temperature();
    m_reaction.shrinkage = ch.shrinkage;
}

std::int64_t Simulation::reaction_every() const {
    // with a gas: every fluid step, the cadence at which the releases go to the gas and the
    // convective heat reaches T_p; without: every conduction step (heat.every_steps), the
    // cadence at which T_p changes. The exact step is exact at constant T_p at any Δt, so the
    // only error is T_p held over the step (docs/chemistry.md, "In the engine").
    return m_case.gas.enabled ? m_case.gas.substeps : m_case.heat.every_steps;
}

double Simulation::reaction_dt() const {
    return static_cast<double>(reaction_every()) * m_dt;
}

void Simulation::reaction_step() {
    m_ghost_fields_changed = true; // T_p (and radius, mass) of the owned particles change
    // a bad particle state (a non-finite T_p after an unstable heat step) is rank-local: it is
    // recorded, this rank's reactions stop, and the next guard agrees it (check_health)
    if (m_reaction_failure.failed()) [[unlikely]]
        return;
    chemistry::ReactionTotals t;
    try {
        t = chemistry::react(m_p, *m_fields.chemistry, m_p[m_fields.thermal->temperature],
                             m_reaction, reaction_dt());
    } catch (const NumericalError& e) {
        m_reaction_failure.record(std::string("reaction step at step ") + std::to_string(m_step) +
                                  " (t = " + fmt_g(m_time, 6) + " s): " + e.what());
        // nothing of this rank goes to the gas until the guard stops the run
        for (auto* f : {&m_fields.chemistry->tar_released, &m_fields.chemistry->gas_released})
            std::fill(m_p[*f].begin(), m_p[*f].end(), 0.0);
        return;
    }
    m_reaction_sums.tar += t.tar;
    m_reaction_sums.gas += t.gas;
    m_reaction_sums.char_gain += t.char_gain;
    m_reaction_sums.solid_loss += t.solid_loss;
    m_reaction_sums.heat_j += t.heat_j;
    m_reaction_sums.particles = t.particles;
    m_budget_rank.released_tar += t.tar;
    m_budget_rank.released_gas += t.gas;
    m_budget_rank.solid_loss += t.solid_loss;
    m_budget_rank.char_formed += t.char_gain;
    m_budget_rank.reaction_heat += t.heat_j;
    // the budget's mass-loss enthalpy: T_p += Q/C' makes C' θ' = C θ + Q − (C − C') θ, so
    // Σ C θ falls by Σ (C − C') θ − Q over the step (θ = T_p − T_ref before it; react())
    m_budget_rank.mass_loss_enthalpy += t.mass_loss_enthalpy;
}

void Simulation::init_new_particle(std::size_t i) {
    if (m_fields.chemistry)
        chemistry::init_new_particle(m_p, *m_fields.chemistry, i,
                                     m_p.material[i] == m_case.chemistry.material);
    if (m_fields.feed_x) init_feeding_fields(i); // feeding.cpp
}

// ---------------------------------------------------------------- set-up

void Simulation::insert_particles() {
    const std::vector<particles::NewParticle> all = generate_case_particles(m_case);
    m_rmax = 0;
    for (const auto& q : all) m_rmax = std::max(m_rmax, q.radius);
    // the list and ghost range hold the fed particles from the start: no decomposition rebuild
    // when the first one arrives (docs/feeding.md)
    for (const auto& f : m_case.feeders) m_rmax = std::max(m_rmax, f.radius());
    m_next_id = 1;
    for (const auto& q : all) m_next_id = std::max(m_next_id, q.id + 1);
    // outside the domain, coincident or overlapping above stability.overlap_error: an input
    // error, the same test as `pyrobed check` (particle_check.hpp)
    require_valid_initial_particles(m_case, all);
    const auto& dom = m_case.domain;
    set_range();
    if (m_case.gas.enabled) {
        // cut planes on cell faces: the gas cells of a block belong to its rank
        const grid::GridGeometry geom{dom.lo_m, dom.hi_m, m_case.gas.cells};
        // no particles, neither inserted nor fed (an empty particle file): no cell to compare
        if (m_rmax > 0) {
            const auto cell = coupling::check_cell_size(geom, 2 * m_rmax);
            if (cell.status == coupling::CellSizeStatus::error)
                throw InputError(gas_cells_context(m_case) + ": " + cell.message);
            if (!cell.message.empty()) log::warn(gas_cells_context(m_case) + ": " + cell.message);
        }
        m_dec = grid::make_decomposition(geom, dom.periodic, m_range, m_comm);
    } else {
        m_dec = decomposition::Decomposition(dom.lo_m, dom.hi_m, dom.periodic, m_range, m_comm);
    }
    if (m_size > 1) {
        // every rank holds the full list: a local histogram is the global one
        decomposition::CostHistogram h;
        h.bins = m_dec.bins();
        std::vector<Vec3> xs(all.size());
        for (std::size_t i = 0; i < all.size(); ++i) xs[i] = all[i].x;
        h = m_dec.histogram(xs, xs.size(), /*reduce=*/false);
        const auto& fixed = m_case.parallel.ranks_per_axis;
        int prod = 1;
        for (int d = 0; d < 3; ++d) {
            if (fixed[static_cast<std::size_t>(d)] > m_dec.max_blocks(d))
                throw InputError(
                    "parallel.ranks_per_axis asks for " +
                    std::to_string(fixed[static_cast<std::size_t>(d)]) + " blocks along axis " +
                    "xyz"[d] + " but only " + std::to_string(m_dec.max_blocks(d)) +
                    " fit (each block must be at least 2 r_max + skin = " + fmt_g(m_range) +
                    " m wide)");
            prod *= std::max(1, fixed[static_cast<std::size_t>(d)]);
        }
        if (fixed[0] > 0 && fixed[1] > 0 && fixed[2] > 0 && prod != m_size)
            throw InputError("parallel.ranks_per_axis = [" + std::to_string(fixed[0]) + ", " +
                             std::to_string(fixed[1]) + ", " + std::to_string(fixed[2]) +
                             "] needs " + std::to_string(prod) + " simulation ranks, the job has " +
                             std::to_string(m_size));
        const int most = m_dec.max_blocks(0) * m_dec.max_blocks(1) * m_dec.max_blocks(2);
        if (most < m_size)
            throw InputError("the domain is too small for " + std::to_string(m_size) +
                             " simulation ranks: at most " + std::to_string(most) +
                             " blocks of width >= 2 r_max + skin = " + fmt_g(m_range) + " m fit");
        m_dec.set_cuts(m_dec.plan(h, fixed));
    }
    for (const auto& q : all)
        if (m_dec.owner(m_dec.wrap(q.x)) == m_rank) {
            m_p.add(q.id, q.material, q.radius, q.mass, m_dec.wrap(q.x), q.v);
            if (m_fields.thermal)
                m_p[m_fields.thermal->temperature].back() =
                    m_case.heat.insert_temperature_k[static_cast<std::size_t>(q.region)];
            init_new_particle(m_p.n_owned() - 1);
        }
}

void Simulation::set_range() {
    // the list and ghost range: r_i + r_j + skin, plus the gas lens with PFP conduction
    m_extra_range = m_conduction.extra_range(m_rmax);
    m_range = 2 * m_rmax + m_skin + m_extra_range;
}

void Simulation::setup() {
    m_feed_time = m_time;
    insert_particles();
    check_time_step();
    m_need_rebuild = true;
    task(m_timers.id("neighbor"), [&] { rebuild(); });
    if (m_case.gas.enabled) {
        const auto& dom = m_case.domain;
        m_gas = std::make_unique<GasPhase>(
            m_case.gas, grid::GridGeometry{dom.lo_m, dom.hi_m, m_case.gas.cells}, m_dec, m_fields,
            m_case.heat.convection, &m_case.chemistry);
        m_gas->start(m_p);
    }
    compute_forces();
    check_health();
    if (m_budget_on) set_budget_origin();
}

// ---------------------------------------------------------------- the step

void Simulation::step() {
    if (m_budget_origin_pending) [[unlikely]]
        set_budget_origin(); // a resume without budget counters: the gas state is read by now
    for (const StepTask& t : m_tasks) {
        const bool due = t.cadence == Cadence::every_step ||
                         (t.cadence == Cadence::at_list_build && m_need_rebuild) ||
                         (t.cadence == Cadence::every_n_steps && m_step % t.every == 0);
        if (!due) continue;
        if (t.timer < 0) {
            t.run();
            continue;
        }
        ScopedTimer timer(m_timers, t.timer);
        t.run();
    }
}

void Simulation::kick_drift() {
    const Vec3 g = m_case.domain.gravity_m_s2;
    const double lim = 0.5 * m_skin;
    using particles::kick_drift;
    if (m_kick_pending)
        m_need_rebuild = m_uniform ? kick_drift<true, true>(m_p, m_dt, g, lim)
                                   : kick_drift<false, true>(m_p, m_dt, g, lim);
    else
        m_need_rebuild =
            m_uniform ? kick_drift<true>(m_p, m_dt, g, lim) : kick_drift<false>(m_p, m_dt, g, lim);
    m_kick_pending = false;
    if (m_fields.dense_bed_exit_time) mark_dense_bed_exits(m_time + m_dt); // feeding.cpp
}

void Simulation::vote() {
    // one vote per step: bit 0 = some list needs a rebuild, higher bits = requests
    // the positions are those of the new time; a feeder with particles due or a particle past an
    // open outlet or in a removal box asks for a list build (docs/feeding.md)
    m_feed_time = m_time + m_dt;
    if (!m_need_rebuild && !m_case.feeders.empty()) m_need_rebuild = feed_wants_build();
    if (!m_need_rebuild && m_case.removal.any()) m_need_rebuild = any_exited();
    // the per-step overlap alarm (docs/stability.md): the force loops of the step just done
    // measured an overlap above stability.overlap_error on this rank. It rides on this vote (no
    // collective of its own) and runs the guards at once, on every rank, before the next
    // forces: an unstable contact grows its overlap by a factor per step, so waiting for the
    // guards' cadence (stability.check_every) would let it reach absurd or non-finite values.
    constexpr int overlap_alarm = 1 << 30;
    const bool alarm = m_stats.max_overlap_ratio > m_case.stability.overlap_error;
    int flags = (m_need_rebuild ? 1 : 0) | (m_request_local << 1) | (alarm ? overlap_alarm : 0);
    if (m_size > 1) MPI_Allreduce(MPI_IN_PLACE, &flags, 1, MPI_INT, MPI_BOR, m_comm);
    if ((flags & overlap_alarm) != 0) [[unlikely]]
        check_health(); // throws NumericalError on every rank (the overlap guard)
    m_need_rebuild = (flags & 1) != 0;
    m_request_global = (flags & ~overlap_alarm) >> 1;
    m_request_local = 0;
    if (!m_need_rebuild) m_ghosts.update(m_p, std::exchange(m_ghost_fields_changed, false));
}

void Simulation::complete_kick() const {
    if (!m_kick_pending) return;
    // logically const: observers see the velocities at the end of the step either way
    auto& p = const_cast<particles::ParticleStore&>(m_p);
    const Vec3 g = m_case.domain.gravity_m_s2;
    ScopedTimer t(const_cast<TaskTimers&>(m_timers), t_integrate);
    m_uniform ? particles::half_kick<true>(p, m_dt, g) : particles::half_kick<false>(p, m_dt, g);
    m_kick_pending = false;
}

void Simulation::compute_forces() {
    task(m_timers.id("pair"), [&] { pair_forces(); });
    if (!m_walls.empty()) task(m_timers.id("wall"), [&] { wall_forces(); });
    if (m_gas) task(m_timers.id("coupling"), [&] { drag_forces(); });
}

void Simulation::pair_forces() {
    // owned accumulators were cleared by kick_drift (fresh after set-up); ghosts are scratch
    const auto ghosts = static_cast<std::ptrdiff_t>(m_p.n_owned());
    std::fill(m_p.force.begin() + ghosts, m_p.force.end(), Vec3{});
    std::fill(m_p.torque.begin() + ghosts, m_p.torque.end(), Vec3{});
    m_stats = {};
    contact::add_pair_forces(m_p, m_list, m_model, m_shear, m_dt, m_stats, m_uniform,
                             m_bed_particles);
}

void Simulation::wall_forces() {
    contact::add_wall_forces(m_p, m_walls, m_model, m_wall_contacts, m_dt, m_stats);
}

void Simulation::drag_forces() {
    m_gas->add_forces(m_p);
}

void Simulation::heat_step() {
    m_ghost_fields_changed = true; // T_p (and radius, mass) of the owned particles change
    const auto& h = m_case.heat;
    const double dt_heat = static_cast<double>(h.every_steps) * m_dt;
    const auto& tf = *m_fields.thermal;
    m_conductance_sum.assign(m_p.n_owned(), 0.0);
    const thermal::CompositionCapacity composition = composition_capacity();
    thermal::conduct(m_p, m_list, tf, m_conduction, m_heat_walls, m_conductance_sum);
    m_conduction_step = thermal::advance_temperature(
        m_p, m_p[tf.temperature], {&m_p[tf.heat_contact], &m_p[tf.heat_pfp]}, m_inv_heat_capacity,
        m_conductance_sum, dt_heat, m_fields.chemistry ? &composition : nullptr);
    if (m_budget_on) { // the owned particles' net heat (pairs across ranks: both halves)
        const auto &qc = m_p[tf.heat_contact], &qp = m_p[tf.heat_pfp];
        double sum = 0.0;
        for (std::size_t i = 0; i < m_p.n_owned(); ++i) sum += qc[i] + qp[i];
        m_budget_rank.conduction_heat += dt_heat * sum;
    }
}

void Simulation::convection_step() {
    m_ghost_fields_changed = true; // T_p (and radius, mass) of the owned particles change
    // the heat of the deposit's exchange (GasPhase::receive_particles), over the fluid step
    const auto& tf = *m_fields.thermal;
    const thermal::CompositionCapacity composition = composition_capacity();
    m_convection_step = thermal::advance_temperature(
        m_p, m_p[tf.temperature], {&m_p[tf.heat_convection]}, m_inv_heat_capacity,
        m_gas->convection_conductance(), m_gas->solver().params().dt,
        m_fields.chemistry ? &composition : nullptr);
    if (m_budget_on) { // the explicit step: Σ C ΔT = Δt_f Σ q_conv (round-off)
        const auto& q = m_p[tf.heat_convection];
        double sum = 0.0;
        for (std::size_t i = 0; i < m_p.n_owned(); ++i) sum += q[i];
        m_budget_rank.convection_heat += m_gas->solver().params().dt * sum;
    }
}

void Simulation::rebuild() {
    // 0. the feeders' particles of this build, tested against the current owned and ghost
    // particles (docs/feeding.md); inserted after the migration by their new owners
    std::vector<particles::FeedChoice> fed;
    if (!m_case.feeders.empty()) fed = choose_feed();
    // 1. history of the old lists, keyed by id pair, with the destinations of its owners
    std::vector<contact::HistoryRecord> records;
    std::vector<std::array<std::int32_t, 2>> owners;
    // load-balance cost of each owned particle: 1 (integration, lists) + 1.25 per contact it
    // takes part in (a contact costs ~2.5 particle integrations in the pair loop, measured on
    // the dense reference bed; each contact is shared by its two particles)
    std::vector<double> cost(m_p.n_owned(), 1.0);
    if (m_list.first.size() == m_p.n_local() + 1) {
        contact::collect_history(m_p, m_list, m_shear, m_walls, m_wall_contacts, records, owners);
        const std::size_t n_owned = m_p.n_owned();
        for (std::size_t ii = 0; ii < m_p.n_local(); ++ii)
            for (std::int32_t k = m_list.first[ii]; k < m_list.first[ii + 1]; ++k) {
                if (!m_shear.touching[static_cast<std::size_t>(k)]) continue;
                const auto j = static_cast<std::size_t>(m_list.nbr[static_cast<std::size_t>(k)]);
                if (ii < n_owned) cost[ii] += 1.25;
                if (j < n_owned) cost[j] += 1.25;
            }
    }
    m_p.clear_ghosts();
    if (m_case.removal.any()) {
        account_exits(); // the budget's exited masses, before the particles go
        remove_exited(owners, cost);
    }

    // 2. periodic wrap; rebalance when the imbalance exceeds the threshold. With the gas on the
    // bins are groups of whole gas cells (grid::make_decomposition), so the new cuts lie on cell
    // faces and every block stays >= 2 r_max + skin and >= 3 cells wide; the gas phase is then
    // rebuilt on the new cuts and its fields move to their new owners.
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) m_p.x[i] = m_dec.wrap(m_p.x[i]);
    if (m_size > 1 && m_rebuilds % m_case.parallel.rebalance_check_every == 0) {
        double c_local = std::accumulate(cost.begin(), cost.end(), 0.0), c_max = 0, c_sum = 0;
        MPI_Allreduce(&c_local, &c_max, 1, MPI_DOUBLE, MPI_MAX, m_comm);
        MPI_Allreduce(&c_local, &c_sum, 1, MPI_DOUBLE, MPI_SUM, m_comm);
        const double imb = c_sum > 0 ? c_max / (c_sum / m_size) : 1.0;
        m_dec.set_imbalance(imb);
        if (imb > m_case.parallel.rebalance_threshold) {
            const auto h = m_dec.histogram(m_p.x, m_p.n_owned(), /*reduce=*/true, &cost);
            auto cuts = m_dec.plan(h, m_case.parallel.ranks_per_axis);
            if (cuts.imbalance < imb && cuts.cut_bins != m_dec.balanced_cuts().cut_bins) {
                m_dec.set_cuts(cuts);
                ++m_rebalances;
                std::string gas;
                if (m_gas) {
                    const double t0 = MPI_Wtime();
                    auto moved = std::make_unique<GasPhase>(m_case.gas, m_gas->layout().geometry(),
                                                            m_dec, m_fields, m_case.heat.convection,
                                                            &m_case.chemistry);
                    moved->take_state(*m_gas);
                    m_gas = std::move(moved);
                    gas = " (gas grid moved, " + fmt_g(MPI_Wtime() - t0, 3) + " s)";
                }
                log::info("rebalanced at step " + std::to_string(m_step) + ": cost imbalance " +
                          fmt_g(imb, 3) + " -> " + fmt_g(cuts.imbalance, 3) + gas);
            }
        }
    }

    // 3. migrate particles and their contact history
    std::vector<int> dest(m_p.n_owned());
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) dest[i] = m_dec.owner(m_p.x[i]);
    if (m_size > 1) {
        std::vector<contact::HistoryRecord> items;
        std::vector<int> item_dest;
        items.reserve(records.size());
        item_dest.reserve(records.size());
        for (std::size_t k = 0; k < records.size(); ++k) {
            const auto [i, j] = owners[k];
            const int di = i >= 0 ? dest[static_cast<std::size_t>(i)] : -1;
            const int dj = j >= 0 ? dest[static_cast<std::size_t>(j)] : -1;
            if (di >= 0) items.push_back(records[k]), item_dest.push_back(di);
            if (dj >= 0 && dj != di) items.push_back(records[k]), item_dest.push_back(dj);
        }
        records = decomposition::exchange(m_comm, items, item_dest);
        decomposition::migrate(m_p, dest, m_comm);
    }
    contact::HistoryTable table;
    table.assign(records);
    if (!m_case.feeders.empty()) {
        insert_fed(fed);
        account_fed(fed);
    }

    // 4. periodic spatial sort of the owned particles
    const auto sort_every = m_case.neighbor.sort_every;
    if (sort_every > 0 && m_rebuilds % sort_every == 0) {
        const auto order =
            particles::spatial_order(m_p, m_dec.block_lo(), m_dec.block_hi(), m_range);
        m_p.permute_owned(order);
    }

    build_lists(table);
    ++m_rebuilds;
    recheck_collision_times(); // masses change (conversion) and particles come (feeders)
}

void Simulation::build_lists(const contact::HistoryTable& table) {
    m_ghosts.build(m_p, m_dec, m_range);
    m_ghosts_valid = true;
    const Vec3 margin{m_range, m_range, m_range};
    // pairs within r_i + r_j + skin (+ the PFP lens when the scene conducts through the gas)
    m_list.build(m_p, m_skin + m_extra_range, m_dec.block_lo() - margin, m_dec.block_hi() + margin,
                 m_range);
    contact::restore_pair_history(m_p, m_list, table, m_shear);
    contact::build_wall_contacts(m_p, m_walls, m_skin, table, m_wall_contacts);
    std::copy(m_p.x.begin(), m_p.x.begin() + static_cast<std::ptrdiff_t>(m_p.n_owned()),
              m_p.x_at_build.begin());
    find_exit_candidates();
    m_need_rebuild = false;
    // the same kernel variant on every rank, so both ranks of a cross-rank pair agree bitwise
    // (never in a reactive scene: masses and radii change between list builds)
    int uniform = !m_fields.chemistry && particles::uniform_particles(m_p) ? 1 : 0;
    if (m_size > 1) MPI_Allreduce(MPI_IN_PLACE, &uniform, 1, MPI_INT, MPI_LAND, m_comm);
    m_uniform = uniform != 0;
    m_bed_particles = m_uniform ? contact::IdenticalParticles{} : find_bed_particles();
}

contact::IdenticalParticles Simulation::find_bed_particles() const {
    // the material with the most particles among those whose particles all share one radius and
    // mass, over all ranks (owned particles: every ghost is some rank's owned particle); the
    // reactive material changes radius and mass between list builds and never qualifies
    const int nm = m_model.n_materials;
    std::vector<double> count(static_cast<std::size_t>(nm), 0.0);
    std::vector<double> lo(static_cast<std::size_t>(2 * nm), HUGE_VAL);
    std::vector<double> hi(static_cast<std::size_t>(2 * nm), -HUGE_VAL);
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) {
        const auto a = static_cast<std::size_t>(m_p.material[i]);
        count[a] += 1;
        lo[2 * a] = std::min(lo[2 * a], m_p.radius[i]);
        hi[2 * a] = std::max(hi[2 * a], m_p.radius[i]);
        lo[2 * a + 1] = std::min(lo[2 * a + 1], m_p.mass[i]);
        hi[2 * a + 1] = std::max(hi[2 * a + 1], m_p.mass[i]);
    }
    if (m_size > 1) {
        MPI_Allreduce(MPI_IN_PLACE, count.data(), nm, MPI_DOUBLE, MPI_SUM, m_comm);
        MPI_Allreduce(MPI_IN_PLACE, lo.data(), 2 * nm, MPI_DOUBLE, MPI_MIN, m_comm);
        MPI_Allreduce(MPI_IN_PLACE, hi.data(), 2 * nm, MPI_DOUBLE, MPI_MAX, m_comm);
    }
    contact::IdenticalParticles bed;
    double best = 0;
    for (int a = 0; a < nm; ++a) {
        const auto u = static_cast<std::size_t>(a);
        const bool reactive = m_fields.chemistry && a == m_reaction.material;
        const bool identical = lo[2 * u] == hi[2 * u] && lo[2 * u + 1] == hi[2 * u + 1];
        // the fast path has no collision-time limit: only a law that needs none
        if (reactive || !identical || count[u] <= best || 0.5 * lo[2 * u + 1] < m_model.m_limit_max)
            continue;
        best = count[u];
        bed = {a, lo[2 * u], lo[2 * u + 1]};
    }
    return bed;
}

// ---------------------------------------------------------------- checkpoints

ResumeState Simulation::resume_state() const {
    complete_kick();
    ResumeState r;
    r.step = m_step;
    r.rebuilds = m_rebuilds;
    r.time = m_time;
    r.overlap_warned = m_overlap_warned;
    std::vector<std::array<std::int32_t, 2>> owners;
    contact::collect_history(m_p, m_list, m_shear, m_walls, m_wall_contacts, r.history, owners);
    r.cuts = m_dec.balanced_cuts();
    r.imbalance = m_dec.imbalance();
    r.bins = m_dec.bins();
    r.next_id = m_next_id;
    r.feeders = m_feed_states;
    r.exited = exited_particles(); // collective: resume_state() runs on every simulation rank
    if (m_budget_on) {
        r.budget = budget_values();
        r.budget_rank = budget_rank_values();
    }
    return r;
}

void Simulation::resume(const ResumeState& r) {

    m_step = r.step;
    m_time = r.time;
    m_rebuilds = r.rebuilds;
    m_overlap_warned = r.overlap_warned;
    m_p.set_owned(m_p.n_local());
    m_rmax = 0;
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) m_rmax = std::max(m_rmax, m_p.radius[i]);
    MPI_Allreduce(MPI_IN_PLACE, &m_rmax, 1, MPI_DOUBLE, MPI_MAX, m_comm);
    for (const auto& f : m_case.feeders) m_rmax = std::max(m_rmax, f.radius());
    resume_feeding(r);
    resume_budget(r);
    set_range();
    const auto& dom = m_case.domain;
    const grid::GridGeometry geom{dom.lo_m, dom.hi_m, m_case.gas.cells};
    m_dec = m_case.gas.enabled
                ? grid::make_decomposition(geom, dom.periodic, m_range, m_comm)
                : decomposition::Decomposition(dom.lo_m, dom.hi_m, dom.periodic, m_range, m_comm);
    check_time_step();
    contact::HistoryTable table;
    table.assign(r.history);
    // cut bins mean planes only on the bin grid they were planned on; checkpoints without a
    // recorded grid come from builds whose gas runs used 3-cell bins: balance those afresh too
    const bool same_bins = r.bins && *r.bins == m_dec.bins();
    if (r.cuts && !same_bins) {
        const auto grid = [](const std::array<int, 3>& b) {
            return std::to_string(b[0]) + " x " + std::to_string(b[1]) + " x " +
                   std::to_string(b[2]);
        };
        log::info(std::string("resume: the checkpoint's cut planes lie on ") +
                  (r.bins ? "a " + grid(*r.bins) + " bin grid" : "an unrecorded bin grid") +
                  ", this build's on " + grid(m_dec.bins()) +
                  ": balancing afresh (the run continues to round-off, not bitwise)");
    }
    if (r.cuts && same_bins) {
        // exact continuation: rebuild the lists from the positions of the last build (every
        // particle is still on the rank that built them), then restore the current positions
        if (m_size > 1) m_dec.set_cuts(*r.cuts);
        m_dec.set_imbalance(r.imbalance);
        const std::size_t n = m_p.n_owned();
        std::vector<Vec3> x_now(m_p.x.begin(), m_p.x.begin() + static_cast<std::ptrdiff_t>(n));
        std::copy(m_p.x_at_build.begin(), m_p.x_at_build.begin() + static_cast<std::ptrdiff_t>(n),
                  m_p.x.begin());
        task(m_timers.id("neighbor"), [&] { build_lists(table); });
        std::copy(x_now.begin(), x_now.end(), m_p.x.begin());
        m_ghosts.update(m_p, true);
    } else {
        // another rank count: balance the particle count, move particles to their owners and
        // build fresh lists (the skin check restarts from the current positions)
        for (std::size_t i = 0; i < m_p.n_owned(); ++i) m_p.x[i] = m_dec.wrap(m_p.x[i]);
        if (m_size > 1) {
            const auto h = m_dec.histogram(m_p.x, m_p.n_owned(), /*reduce=*/true);
            m_dec.set_cuts(m_dec.plan(h, m_case.parallel.ranks_per_axis));
            std::vector<int> dest(m_p.n_owned());
            for (std::size_t i = 0; i < m_p.n_owned(); ++i) dest[i] = m_dec.owner(m_p.x[i]);
            if (r.cuts) {
                // read in the checkpoint's own layout (another bin grid): each rank holds the
                // history of its own particles' pairs only, so it goes with them to the new
                // owners of either particle (on another rank count every rank read it all)
                std::unordered_map<std::uint64_t, int> dest_of;
                for (std::size_t i = 0; i < m_p.n_owned(); ++i) dest_of[m_p.id[i]] = dest[i];
                std::vector<contact::HistoryRecord> items;
                std::vector<int> item_dest;
                for (const auto& rec : r.history) {
                    const auto a = dest_of.find(rec.a), b = dest_of.find(rec.b);
                    const int da = a == dest_of.end() ? -1 : a->second;
                    const int db = b == dest_of.end() ? -1 : b->second;
                    if (da >= 0) items.push_back(rec), item_dest.push_back(da);
                    if (db >= 0 && db != da) items.push_back(rec), item_dest.push_back(db);
                }
                table.assign(decomposition::exchange(m_comm, items, item_dest));
            }
            decomposition::migrate(m_p, dest, m_comm);
        }
        task(m_timers.id("neighbor"), [&] { build_lists(table); });
    }
    // the gas state itself comes from the checkpoint's gas section (GasPhase::restart)
    if (m_case.gas.enabled)
        m_gas = std::make_unique<GasPhase>(m_case.gas, geom, m_dec, m_fields,
                                           m_case.heat.convection, &m_case.chemistry);
    check_health();
}

// ---------------------------------------------------------------- guards

void Simulation::check_health() {
    complete_kick();
    ScopedTimer timer(m_timers, t_guards);
    // a rank-local problem of the coupling since the last fluid step comes first (the guards'
    // findings are usually its consequences); one agreement for both
    std::string problem = m_gas ? m_gas->pending_failure().message() : std::string();
    if (problem.empty()) problem = m_reaction_failure.message();
    const auto& dom = m_case.domain;
    const std::string at =
        " at step " + std::to_string(m_step) + " (t = " + fmt_g(m_time, 6) + " s)";
    if (m_fields.thermal) {
        // first, as the likely cause of wild temperatures: explicit heat steps with
        // dt ΣG/(m c) > 1 overshoot (a particle passes its neighbours'
        // or the gas's temperature), > 2 diverges
        const bool conv = m_convection_step.heat_number > m_conduction_step.heat_number;
        const auto& worst = conv ? m_convection_step : m_conduction_step;
        struct {
            double v;
            int rank;
        } hl{worst.heat_number, m_rank}, hg{};
        MPI_Allreduce(&hl, &hg, 1, MPI_DOUBLE_INT, MPI_MAXLOC, m_comm);
        if (hg.v > 1.0) {
            std::string msg;
            if (hg.rank == m_rank)
                msg = std::string(
                          conv ? "the convection step (the fluid step, gas.dt_s = " +
                                     fmt_g(m_case.gas.params.dt) + " s)"
                               : "the conduction step of " +
                                     fmt_g(static_cast<double>(m_case.heat.every_steps) * m_dt) +
                                     " s (heat.every_steps = " +
                                     std::to_string(m_case.heat.every_steps) + ")") +
                      " is " + fmt_g(hg.v, 3) + " times the thermal time m c_p / ΣG of particle " +
                      std::to_string(worst.heat_number_id) + at +
                      ": the explicit temperature step overshoots (unstable above 2). Remedy: " +
                      (conv ? "reduce gas.dt_s" : "reduce heat.every_steps");
            raise_agreed(m_comm, msg, "heat step above the explicit limit"); // every rank
        }
    }

    for (std::size_t i = 0; i < m_p.n_owned() && problem.empty(); ++i) {
        const Vec3 &x = m_p.x[i], &v = m_p.v[i], &w = m_p.omega[i], &f = m_p.force[i];
        const double s = x.x + x.y + x.z + v.x + v.y + v.z + w.x + w.y + w.z + f.x + f.y + f.z;
        if (!std::isfinite(s)) {
            problem = "particle " + std::to_string(m_p.id[i]) +
                      " has a non-finite position, "
                      "velocity, angular velocity or force" +
                      at + ", last position " + fmt_vec(x) +
                      ". Likely cause: an unstable time step or an extreme overlap; remedy: reduce "
                      "time.dt_s (check t_c/dt with 'pyrobed check')" +
                      tc_cause();
            break;
        }
        for (int d = 0; d < 3; ++d) {
            if (dom.periodic[static_cast<std::size_t>(d)]) continue;
            // past an open outlet face is an exit (removed at the list build of that step)
            const auto& open = m_case.removal.open_face[static_cast<std::size_t>(d)];
            if ((x[d] < dom.lo_m[d] && !open[0]) || (x[d] > dom.hi_m[d] && !open[1])) {
                problem = "particle " + std::to_string(m_p.id[i]) + " escaped through the " +
                          std::string(1, "xyz"[d]) + (x[d] < dom.lo_m[d] ? " low" : " high") +
                          " wall" + at + ", position " + fmt_vec(x) + ", velocity " +
                          fmt_g(norm(v)) +
                          " m/s. Likely cause: the wall stiffness is too low "
                          "for this speed or the time step too large; remedy: raise the wall "
                          "law's stiffness_n_m or reduce time.dt_s" +
                          tc_cause();
                break;
            }
        }
    }
    if (m_fields.thermal && problem.empty()) {
        const auto& T = m_p[m_fields.thermal->temperature];
        for (std::size_t i = 0; i < m_p.n_owned(); ++i)
            if (!(T[i] > 0.0 && T[i] < 1e5)) {
                problem = "particle " + std::to_string(m_p.id[i]) + " has the temperature " +
                          fmt_g(T[i]) + " K" + at + ", position " + fmt_vec(m_p.x[i]) +
                          ". Likely cause: an unstable heat step; remedy: reduce "
                          "heat.every_steps (or time.dt_s)";
                break;
            }
    }
    agree_failure(m_comm, problem); // NumericalError on every rank when any rank has one

    // largest overlap: global max with the particle that has it
    struct {
        double v;
        int rank;
    } loc{m_stats.max_overlap_ratio, m_rank}, glob{};
    MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE_INT, MPI_MAXLOC, m_comm);
    const auto& st = m_case.stability;
    if (glob.v > st.overlap_error) {
        std::string msg;
        if (glob.rank == m_rank) msg = overlap_message(glob.v, at);
        raise_agreed(m_comm, msg, "overlap above stability.overlap_error"); // every rank
    }
    if (glob.v > st.overlap_warn && glob.v > 1.5 * m_overlap_warned) {
        m_overlap_warned = glob.v;
        log::warn("largest overlap is " + fmt_g(100 * glob.v, 3) +
                  " % of the smaller diameter at step " + std::to_string(m_step) +
                  " (stability.overlap_warn = " + fmt_g(100 * st.overlap_warn, 3) + " %)");
    }
}

std::string Simulation::pressure_failure(const std::string& what) const {
    std::string msg = "fluid step " + std::to_string(m_step / m_case.gas.substeps) + " at step " +
                      std::to_string(m_step) + " (t = " + fmt_g(m_time, 6) + " s): " + what;
    const auto& g = m_case.gas;
    if (what.find("did not converge") != std::string::npos)
        msg += ". Remedy: keep gas.pressure_tolerance (now " + fmt_g(g.params.pressure.tolerance) +
               ") at or above 1e-12, far from round-off, or reduce gas.dt_s (now " +
               fmt_g(g.params.dt) + " s) if the residual stalls far above it";
    else
        msg += ". Likely cause: a gas density or volume fraction that is no longer physical; "
               "remedy: reduce gas.dt_s (now " +
               fmt_g(g.params.dt) + " s)";
    return msg;
}

void Simulation::check_gas_state(bool after_corrector) {
    // the gas guards (fluid/gas_guard.hpp): rank-local over the owned cells, agreed here, before
    // the pressure solve (after the predictor) and before the next fluid step (after the
    // corrector). Cost: one pass over the owned cells and one MPI_Allreduce of one int, in the
    // fluid task's timer (no timer of its own: the timers do not nest).
    // above 1 the explicit (upwind or van Leer) convection of the next fluid step is unstable
    constexpr double gas_cfl_error = 1.0;
    const std::string at =
        " at step " + std::to_string(m_step) + " (t = " + fmt_g(m_time, 6) + " s)";
    const double dt = m_case.gas.params.dt;
    // after the corrector also the temperature: the energy corrector writes T^{n+1}
    // (fluid/gas_energy.hpp), the predictor's T* gave ρ^{n+1}
    std::string problem = fluid::check_gas_thermo(m_gas->layout(), m_gas->state(), dt, at);
    if (problem.empty() && after_corrector)
        problem = fluid::check_gas_velocity(m_gas->layout(), m_gas->state(), dt, gas_cfl_error, at);
    agree_failure(m_comm, problem); // NumericalError on every rank when any rank has one
}

std::vector<CollisionTime> Simulation::collision_times() const {
    const int nm = m_model.n_materials;
    std::vector<double> mmin(static_cast<std::size_t>(nm), std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) {
        auto& m = mmin[static_cast<std::size_t>(m_p.material[i])];
        m = std::min(m, m_p.mass[i]);
    }
    MPI_Allreduce(MPI_IN_PLACE, mmin.data(), nm, MPI_DOUBLE, MPI_MIN, m_comm);
    // the particles the feeders will bring (t_c/Δt checked before the first one arrives)
    for (const auto& f : m_case.feeders) {
        auto& m = mmin[static_cast<std::size_t>(f.material_index)];
        m = std::min(m, f.particle_mass());
    }
    return simulation::collision_times(m_model, m_material_names, mmin, !m_walls.empty(), m_dt);
}

namespace {
// velocity Verlet on a linear spring is unstable for ω dt > 2, i.e. t_c/dt < π/2 (undamped)
constexpr double verlet_tc_ratio_limit = std::numbers::pi / 2;

/// Why t_c/dt is too low, for the messages.
std::string below(const CollisionTime& ct, const StabilityParams& st) {
    return ", is below stability.tc_ratio_error = " + fmt_g(st.tc_ratio_error) +
           (ct.ratio < verlet_tc_ratio_limit ? " and below pi/2, where velocity Verlet is unstable"
                                             : "");
}

std::string describe(const CollisionTime& ct, double dt) {
    std::string s = "t_c/dt = " + fmt_g(ct.ratio, 3) + " for " + ct.pair +
                    " contacts (t_c = " + fmt_g(ct.tc_s) + " s, time.dt_s = " + fmt_g(dt) + " s";
    if (ct.limited())
        s += "; softened by stability.min_tc_steps from t_c = " + fmt_g(ct.tc_law_s) + " s";
    return s + ")";
}

std::string masses(const CollisionTime& ct) {
    if (ct.mass_b > 0)
        return "smallest masses " + fmt_g(ct.mass_a) + " kg and " + fmt_g(ct.mass_b) + " kg";
    return "smallest mass " + fmt_g(ct.mass_a) + " kg (against a wall)";
}

/// The remedies of a low t_c/dt, the per-pair softening first: it costs nothing and keeps e_n.
std::string tc_remedy(const CollisionTime& ct, const StabilityParams& st) {
    const std::string dt = "reduce time.dt_s to at most t_c/20 = " + fmt_g(ct.tc_law_s / 20) + " s";
    if (st.min_tc_steps <= 0)
        return "set stability.min_tc_steps = 10 (softens only the contacts shorter than 10 "
               "steps, restitution kept; docs/light-particles.md), or " +
               dt;
    return "raise stability.min_tc_steps (now " + fmt_g(st.min_tc_steps) +
           ") to at least stability.tc_ratio_error = " + fmt_g(st.tc_ratio_error) + ", or " + dt;
}
} // namespace

void Simulation::remember_shortest(const std::vector<CollisionTime>& times) {
    m_shortest_tc = {};
    for (const auto& ct : times)
        if (m_shortest_tc.ratio == 0 || ct.ratio < m_shortest_tc.ratio) m_shortest_tc = ct;
}

std::string Simulation::tc_cause() const {
    const auto& st = m_case.stability;
    const auto& ct = m_shortest_tc;
    // under-resolved: below tc_ratio_error (reached only with allow_low_tc_ratio) or below π,
    // twice velocity Verlet's limit, where the restitution is off by tens of % (a guard lowered
    // that far; docs/stability.md). Between them and tc_ratio_warn the step is stable and the
    // contacts are not the likely cause of a blow-up.
    if (!(ct.ratio > 0 && (ct.ratio < st.tc_ratio_error || ct.ratio < 2 * verlet_tc_ratio_limit)))
        return "";
    return ". The contacts are under-resolved: " + describe(ct, m_dt) +
           (ct.ratio < verlet_tc_ratio_limit ? ", below pi/2, where velocity Verlet is unstable"
                                             : "") +
           (st.allow_low_tc_ratio ? " (stability.allow_low_tc_ratio = true)" : "") +
           "; remedy: " + tc_remedy(ct, st);
}

std::string Simulation::overlap_message(double ratio, const std::string& at) const {
    // the pair, its law's stiffness and the values that would pass: an impact's overlap
    // δ = v sqrt(m_eff / k_n) falls as k_n^-1/2, a static load's F/k_n as k_n^-1, so
    // k_n (ratio / overlap_warn)² brings either below stability.overlap_warn, and t_c (∝ k_n^-1/2)
    // falls by ratio / overlap_warn with it
    const auto& st = m_case.stability;
    const int a = m_stats.max_overlap_material, b = m_stats.max_overlap_partner_material;
    const auto name = [&](int m) {
        return m < 0 ? std::string("wall") : m_material_names.at(static_cast<std::size_t>(m));
    };
    const std::string partner =
        b < 0 ? "the wall"
              : "particle " + std::to_string(m_stats.max_overlap_partner_id) + " (" + name(b) + ")";
    std::string msg = "overlap of particle " + std::to_string(m_stats.max_overlap_id) + " (" +
                      name(a) + ") with " + partner + " at " + fmt_vec(m_stats.max_overlap_x) +
                      " is " + fmt_g(100 * ratio, 3) + " % of the smaller diameter" + at +
                      ", above stability.overlap_error = " + fmt_g(100 * st.overlap_error, 3) +
                      " %.";
    const std::string cause = tc_cause();
    if (!cause.empty()) return msg + cause.substr(1);
    std::string remedy = "raise stiffness_n_m";
    if (a >= 0) {
        const auto& law = b < 0 ? m_model.wall.at(static_cast<std::size_t>(a)) : m_model.law(a, b);
        const double f = (ratio / st.overlap_warn) * (ratio / st.overlap_warn);
        remedy = "raise stiffness_n_m of the " + name(a) + "-" + name(b) + " pair from " +
                 fmt_g(law.kn) + " N/m to about " + fmt_g(f * law.kn, 3) + " N/m";
        remedy += " (t_c of the pair falls by " + fmt_g(std::sqrt(f), 3) +
                  ": keep t_c/dt >= stability.tc_ratio_warn, 'pyrobed check' prints it)";
    }
    return msg +
           " Likely cause: stiffness too low for the impact speeds or the bed weight; "
           "remedy: " +
           remedy;
}

void Simulation::check_time_step() {
    // every unresolved pair in one message (a light material usually brings several)
    const auto& st = m_case.stability;
    const auto times = collision_times();
    remember_shortest(times);
    m_tc_warned.assign(times.size(), std::numeric_limits<double>::infinity());
    std::string unresolved, remedy;
    for (std::size_t k = 0; k < times.size(); ++k) {
        const auto& ct = times[k];
        const std::string what = describe(ct, m_dt);
        if (ct.ratio < st.tc_ratio_error && !st.allow_low_tc_ratio) {
            unresolved +=
                (unresolved.empty() ? "" : "; ") + what + ", " + masses(ct) + below(ct, st);
            if (remedy.empty()) remedy = tc_remedy(ct, st);
            continue;
        }
        if (ct.ratio < st.tc_ratio_warn) {
            m_tc_warned[k] = ct.ratio;
            log::warn(what + " is below stability.tc_ratio_warn = " + fmt_g(st.tc_ratio_warn) +
                      "; restitution and contact times lose accuracy");
        }
    }
    if (!unresolved.empty())
        throw InputError(m_case.file + ": " + unresolved + "; " + lightest_particles() +
                         ": the integration is unstable or inaccurate. Remedy: " + remedy +
                         ", or set stability.allow_low_tc_ratio = true to run anyway (only for "
                         "scenes without such contacts)");
}

void Simulation::recheck_collision_times() {
    const auto& st = m_case.stability;
    const auto times = collision_times(); // global minima: every rank reaches the same verdict
    remember_shortest(times);
    if (m_tc_warned.size() != times.size())
        m_tc_warned.assign(times.size(), std::numeric_limits<double>::infinity());
    const std::string at =
        " at step " + std::to_string(m_step) + " (t = " + fmt_g(m_time, 6) + " s)";
    std::string unresolved, remedy;
    for (std::size_t k = 0; k < times.size(); ++k) {
        const auto& ct = times[k];
        if (ct.ratio < st.tc_ratio_error && !st.allow_low_tc_ratio) {
            unresolved += (unresolved.empty() ? "" : "; ") + describe(ct, m_dt) + ", " +
                          masses(ct) + below(ct, st);
            if (remedy.empty()) remedy = tc_remedy(ct, st);
            continue;
        }
        if (ct.ratio < st.tc_ratio_warn && ct.ratio < m_tc_warned[k] / 1.5) {
            m_tc_warned[k] = ct.ratio;
            log::warn(describe(ct, m_dt) + at + ", " + masses(ct) +
                      ", is below stability.tc_ratio_warn = " + fmt_g(st.tc_ratio_warn) +
                      "; restitution and contact times lose accuracy");
        }
    }
    if (!unresolved.empty())
        throw NumericalError(
            "unresolved contacts" + at + ": " + unresolved + "; " + lightest_particles() +
            ". A particle became lighter (conversion, shrinkage) or a lighter one was fed in, "
            "and these contacts would not be resolved by the step (restitution wrong, energy "
            "gained); stopped before the forces of this step. Remedy: " +
            remedy);
}

std::string Simulation::lightest_particles() const {
    // collective, on the failure path only (every rank reaches the same verdict from the
    // reduced minima): per material the lightest owned particle, MINLOC over the ranks, then
    // its id and position from the rank that owns it
    const int nm = m_model.n_materials;
    struct MassRank {
        double mass;
        int rank;
    };
    std::vector<MassRank> loc(static_cast<std::size_t>(nm),
                              {std::numeric_limits<double>::infinity(), m_rank});
    std::vector<std::size_t> which(static_cast<std::size_t>(nm), 0);
    for (std::size_t i = 0; i < m_p.n_owned(); ++i) {
        const auto m = static_cast<std::size_t>(m_p.material[i]);
        if (m_p.mass[i] < loc[m].mass) loc[m].mass = m_p.mass[i], which[m] = i;
    }
    std::vector<MassRank> glob(loc.size());
    MPI_Allreduce(loc.data(), glob.data(), nm, MPI_DOUBLE_INT, MPI_MINLOC, m_comm);
    std::string s = "lightest particle of each material:";
    bool any = false;
    for (std::size_t m = 0; m < glob.size(); ++m) {
        if (!std::isfinite(glob[m].mass)) continue; // none present (or only still to be fed)
        double buf[4] = {0, 0, 0, 0};               // id (exact below 2^53), position
        if (glob[m].rank == m_rank) {
            const std::size_t i = which[m];
            buf[0] = static_cast<double>(m_p.id[i]);
            for (int d = 0; d < 3; ++d) buf[1 + d] = m_p.x[i][d];
        }
        MPI_Bcast(buf, 4, MPI_DOUBLE, glob[m].rank, m_comm);
        s += std::string(any ? "," : "") + " " +
             std::to_string(static_cast<std::uint64_t>(buf[0])) + " (" + m_material_names[m] +
             ", " + fmt_g(glob[m].mass) + " kg, at " + fmt_vec(Vec3{buf[1], buf[2], buf[3]}) + ")";
        any = true;
    }
    return any ? s : "no particles yet";
}

// ---------------------------------------------------------------- diagnostics and run

std::int64_t Simulation::global_particles() const {
    std::int64_t n = static_cast<std::int64_t>(m_p.n_owned()), total = 0;
    MPI_Allreduce(&n, &total, 1, MPI_INT64_T, MPI_SUM, m_comm);
    return total;
}

Thermo Simulation::thermo() {
    complete_kick();
    Thermo t;
    t.step = m_step;
    t.time = m_time;
    double local[4] = {0, m_stats.contacts, m_stats.wall_contacts, 0};
    for (std::size_t i = 0; i < m_p.n_owned(); ++i)
        local[0] += 0.5 * m_p.mass[i] * dot(m_p.v[i], m_p.v[i]) +
                    0.5 / m_p.inv_inertia[i] * dot(m_p.omega[i], m_p.omega[i]);
    local[3] = static_cast<double>(m_p.n_owned());
    double global[4];
    MPI_Allreduce(local, global, 4, MPI_DOUBLE, MPI_SUM, m_comm);
    double ovl = m_stats.max_overlap_ratio, nmax = local[3];
    MPI_Allreduce(MPI_IN_PLACE, &ovl, 1, MPI_DOUBLE, MPI_MAX, m_comm);
    MPI_Allreduce(MPI_IN_PLACE, &nmax, 1, MPI_DOUBLE, MPI_MAX, m_comm);
    t.kinetic_energy = global[0];
    t.contacts = global[1];
    t.wall_contacts = global[2];
    t.particles = static_cast<std::int64_t>(global[3]);
    t.max_overlap_ratio = ovl;
    t.rebuilds = m_rebuilds;
    t.imbalance = global[3] > 0 ? nmax / (global[3] / m_size) : 1.0;
    if (m_gas) {
        t.gas_pressure_drop = m_gas->pressure_drop();
        t.gas_iterations = m_gas_report.pressure.iterations;
    }
    m_last_thermo = t;
    return t;
}

GatheredState Simulation::gather() const {
    complete_kick();
    const int n = static_cast<int>(m_p.n_owned());
    std::vector<int> counts(static_cast<std::size_t>(m_size)), displs(counts.size() + 1, 0);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, m_comm);
    for (std::size_t r = 0; r < counts.size(); ++r) displs[r + 1] = displs[r] + counts[r];
    GatheredState g;
    const auto total = static_cast<std::size_t>(displs.back());
    std::vector<std::uint64_t> ids(m_rank == 0 ? total : 0);
    std::vector<double> buf(m_rank == 0 ? 9 * total : 0);
    MPI_Gatherv(m_p.id.data(), n, MPI_UINT64_T, ids.data(), counts.data(), displs.data(),
                MPI_UINT64_T, 0, m_comm);
    std::vector<double> mine(9 * static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
        for (int d = 0; d < 3; ++d) {
            mine[9 * i + static_cast<std::size_t>(d)] = m_p.x[i][d];
            mine[9 * i + 3 + static_cast<std::size_t>(d)] = m_p.v[i][d];
            mine[9 * i + 6 + static_cast<std::size_t>(d)] = m_p.omega[i][d];
        }
    std::vector<int> c9(counts.size()), d9(counts.size());
    for (std::size_t r = 0; r < counts.size(); ++r) c9[r] = 9 * counts[r], d9[r] = 9 * displs[r];
    MPI_Gatherv(mine.data(), 9 * n, MPI_DOUBLE, buf.data(), c9.data(), d9.data(), MPI_DOUBLE, 0,
                m_comm);
    if (m_rank != 0) return g;
    std::vector<std::size_t> order(total);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    for (std::size_t k : order) {
        g.id.push_back(ids[k]);
        g.x.push_back({buf[9 * k], buf[9 * k + 1], buf[9 * k + 2]});
        g.v.push_back({buf[9 * k + 3], buf[9 * k + 4], buf[9 * k + 5]});
        g.omega.push_back({buf[9 * k + 6], buf[9 * k + 7], buf[9 * k + 8]});
    }
    return g;
}

std::vector<double> Simulation::gather_field(const std::string& name) const {
    complete_kick();
    const auto& values = m_p[m_p.id_of<double>(name)];
    const int n = static_cast<int>(m_p.n_owned());
    std::vector<int> counts(static_cast<std::size_t>(m_size)), displs(counts.size() + 1, 0);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, m_comm);
    for (std::size_t r = 0; r < counts.size(); ++r) displs[r + 1] = displs[r] + counts[r];
    const auto total = static_cast<std::size_t>(displs.back());
    std::vector<std::uint64_t> ids(m_rank == 0 ? total : 0);
    std::vector<double> all(m_rank == 0 ? total : 0);
    MPI_Gatherv(m_p.id.data(), n, MPI_UINT64_T, ids.data(), counts.data(), displs.data(),
                MPI_UINT64_T, 0, m_comm);
    MPI_Gatherv(values.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
                0, m_comm);
    if (m_rank != 0) return {};
    std::vector<std::size_t> order(total);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    std::vector<double> out(total);
    for (std::size_t k = 0; k < total; ++k) out[k] = all[order[k]];
    return out;
}

std::string Simulation::timing_report(double loop_seconds) const {
    return m_timers.report(m_comm, loop_seconds);
}

void Simulation::run(std::int64_t n, const std::function<bool()>& after_step) {
    const auto& out = m_case.output;
    std::int64_t np = global_particles(); // follows feeding and removal at each thermo line
    char line[256];
    auto print_header = [&] {
        log::info(std::string("      step       time(s)   kinetic(J)   contacts  max_ovl(%)  "
                              "rebuilds  imbal   p-steps/s") +
                  (m_gas ? "   bed_dP(Pa)   pcg" : ""));
    };
    auto print = [&](double pps) {
        const Thermo t = thermo();
        std::snprintf(
            line, sizeof line, "%10lld  %12.6g  %11.5g  %9.0f  %10.4f  %8lld  %5.3f  %10.4g",
            static_cast<long long>(t.step), t.time, t.kinetic_energy, t.contacts + t.wall_contacts,
            100 * t.max_overlap_ratio, static_cast<long long>(t.rebuilds), t.imbalance, pps);
        std::string text = line;
        if (m_gas) {
            std::snprintf(line, sizeof line, "  %11.5g  %4d", t.gas_pressure_drop,
                          t.gas_iterations);
            text += line;
        }
        log::info(text);
    };
    log::info(task_table() + "  run loop: thermo line every " + std::to_string(out.thermo_every) +
              " steps (timer output)");
    print_header();
    task(t_output, [&] { print(0.0); });
    double t0 = MPI_Wtime(), t_last = t0;
    std::int64_t last_step = m_step;
    for (std::int64_t k = 0; k < n; ++k) {
        step(); // the guards are a task of the step (every stability.check_every steps)
        if (m_step % out.thermo_every == 0 || k + 1 == n) {
            const double now = MPI_Wtime();
            // the mean particle count of the interval when feeders or removal change it
            std::int64_t np_mean = np;
            if (!m_case.feeders.empty() || m_case.removal.any()) {
                const std::int64_t np_now = global_particles();
                np_mean = (np + np_now) / 2;
                np = np_now;
            }
            const double pps = static_cast<double>(np_mean) *
                               static_cast<double>(m_step - last_step) /
                               std::max(now - t_last, 1e-12);
            task(t_output, [&] { print(pps); });
            t_last = MPI_Wtime();
            last_step = m_step;
        }
        if (after_step && !after_step()) break;
    }
    m_loop_seconds = MPI_Wtime() - t0;
}

// ---------------------------------------------------------------- the budget

// The counters by name, in the checkpoint's order (budget/counters, budget/rank_counters).
const std::vector<std::pair<std::string, double Simulation::BudgetCounters::*>>&
Simulation::budget_table() {
    using C = BudgetCounters;
    static const std::vector<std::pair<std::string, double C::*>> t{
        {"origin_step", &C::origin_step},
        {"origin_time", &C::origin_time},
        {"initial_solid", &C::initial_solid},
        {"initial_tar", &C::initial_tar},
        {"initial_gas", &C::initial_gas},
        {"initial_particle_enthalpy", &C::initial_particle_enthalpy},
        {"initial_gas_enthalpy", &C::initial_gas_enthalpy},
        {"fed", &C::fed},
        {"fed_enthalpy", &C::fed_enthalpy},
        {"exited_cellulose", &C::exited_cellulose},
        {"exited_active", &C::exited_active},
        {"exited_char", &C::exited_char},
        {"exited", &C::exited},
        {"exited_enthalpy", &C::exited_enthalpy},
        {"tar_out", &C::tar_out},
        {"gas_out", &C::gas_out},
        {"tar_cracked", &C::tar_cracked},
        {"tar_received", &C::tar_received},
        {"gas_received", &C::gas_received},
        {"cracking_heat", &C::cracking_heat},
        {"gas_heat_in", &C::gas_heat_in},
    };
    return t;
}

const std::vector<std::pair<std::string, double Simulation::BudgetRankCounters::*>>&
Simulation::budget_rank_table() {
    using R = BudgetRankCounters;
    static const std::vector<std::pair<std::string, double R::*>> t{
        {"released_tar", &R::released_tar},       {"released_gas", &R::released_gas},
        {"solid_loss", &R::solid_loss},           {"char_formed", &R::char_formed},
        {"reaction_heat", &R::reaction_heat},     {"convection_heat", &R::convection_heat},
        {"conduction_heat", &R::conduction_heat}, {"mass_loss_enthalpy", &R::mass_loss_enthalpy},
    };
    return t;
}

const std::vector<std::string>& Simulation::budget_counter_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& e : budget_table()) n.push_back(e.first);
        return n;
    }();
    return names;
}

const std::vector<std::string>& Simulation::budget_rank_counter_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& e : budget_rank_table()) n.push_back(e.first);
        return n;
    }();
    return names;
}

std::vector<double> Simulation::budget_values() const {
    std::vector<double> v;
    for (const auto& e : budget_table()) v.push_back(m_budget.*e.second);
    return v;
}

std::vector<double> Simulation::budget_rank_values() const {
    std::vector<double> v;
    for (const auto& e : budget_rank_table()) v.push_back(m_budget_rank.*e.second);
    return v;
}

void Simulation::resume_budget(const ResumeState& r) {
    m_budget = {};
    m_budget_rank = {};
    m_budget_origin_pending = false;
    if (!m_budget_on) return;
    if (!r.budget) {
        // a checkpoint from before the budget: its cumulative counters are unknown, so the
        // budget restarts here, its origin the state read (exact from this step on)
        m_budget_origin_pending = true;
        if (m_rank == 0)
            log::info("resume: the checkpoint has no budget counters (written before the "
                      "budget): the budget starts afresh at step " +
                      std::to_string(r.step) + " (its origin in budget.csv)");
        return;
    }
    const auto& table = budget_table();
    if (r.budget->size() != table.size())
        throw InputError("the checkpoint's budget holds " + std::to_string(r.budget->size()) +
                         " counters, this build's " + std::to_string(table.size()) +
                         "; resume with the pyrobed that wrote it");
    for (std::size_t k = 0; k < table.size(); ++k) m_budget.*table[k].second = (*r.budget)[k];
    const auto& rank_table = budget_rank_table();
    if (r.budget_rank.size() == rank_table.size())
        for (std::size_t k = 0; k < rank_table.size(); ++k)
            m_budget_rank.*rank_table[k].second = r.budget_rank[k];
}

double Simulation::budget_heat_capacity(int material) const {
    if (!m_case.heat.enabled) return 0.0;
    return m_case.heat.materials.at(static_cast<std::size_t>(material)).heat_capacity;
}

thermal::CompositionCapacity Simulation::composition_capacity() const {
    if (!m_fields.chemistry) return {};
    const auto& f = *m_fields.chemistry;
    return {m_reaction.material, &m_p[f.cellulose],        &m_p[f.active],
            &m_p[f.char_mass],   m_reaction.heat_capacity, m_reaction.char_heat_capacity};
}

double Simulation::budget_reference_temperature() const {
    return m_case.gas.enabled ? m_case.gas.params.temperature : 0.0;
}

namespace {
/// This rank's tracked solids: [cellulose, active, char, total, enthalpy] of the owned
/// particles for which keep(i) holds. The enthalpy is C (T_p − T_ref) with C = m c_p of the
/// material (cp), or the composition's for the reactive material (`reactive`'s c_p, char_cp).
template <class Keep>
std::array<double, 5> tracked_solids(const particles::ParticleStore& p, const SceneFields& f,
                                     int reactive, const std::vector<double>& cp, double char_cp,
                                     double t_ref, Keep&& keep) {
    std::array<double, 5> s{};
    const std::vector<double>* temperature = f.thermal ? &p[f.thermal->temperature] : nullptr;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        if (!keep(i)) continue;
        const auto material = static_cast<std::size_t>(p.material[i]);
        if (temperature)
            s[4] += (f.chemistry && p.material[i] == reactive
                         ? thermal::composition_heat_capacity(
                               p[f.chemistry->cellulose][i], p[f.chemistry->active][i],
                               p[f.chemistry->char_mass][i], cp[material], char_cp)
                         : p.mass[i] * cp[material]) *
                    ((*temperature)[i] - t_ref);
        if (!f.chemistry) {
            s[3] += p.mass[i];
            continue;
        }
        if (p.material[i] != reactive) continue;
        const double c = p[f.chemistry->cellulose][i], a = p[f.chemistry->active][i],
                     ch = p[f.chemistry->char_mass][i];
        s[0] += c;
        s[1] += a;
        s[2] += ch;
        s[3] += c + a + ch;
    }
    return s;
}

std::vector<double> material_heat_capacities(const Case& c) {
    std::vector<double> cp(c.materials.size(), 0.0);
    if (c.heat.enabled)
        for (std::size_t m = 0; m < cp.size() && m < c.heat.materials.size(); ++m)
            cp[m] = c.heat.materials[m].heat_capacity;
    return cp;
}
} // namespace

void Simulation::account_exits() {
    const auto cp = material_heat_capacities(m_case);
    auto s = tracked_solids(m_p, m_fields, m_case.chemistry.material, cp,
                            m_case.chemistry.char_heat_capacity, budget_reference_temperature(),
                            [&](std::size_t i) { return exited(m_p.x[i]); });
    if (m_size > 1) MPI_Allreduce(MPI_IN_PLACE, s.data(), 5, MPI_DOUBLE, MPI_SUM, m_comm);
    m_budget.exited_cellulose += s[0];
    m_budget.exited_active += s[1];
    m_budget.exited_char += s[2];
    m_budget.exited += s[3];
    m_budget.exited_enthalpy += s[4];
}

void Simulation::account_fed(const std::vector<particles::FeedChoice>& fed) {
    // the choices are the same on every rank, in the same order: a replicated sum
    const double t_ref = budget_reference_temperature();
    for (const auto& c : fed) {
        const auto& f = m_case.feeders[static_cast<std::size_t>(c.feeder)];
        const double m = f.particle_mass();
        if (m_case.heat.enabled)
            m_budget.fed_enthalpy +=
                m * budget_heat_capacity(f.material_index) * (f.temperature_k - t_ref);
        if (!m_case.chemistry.enabled || f.material_index == m_case.chemistry.material)
            m_budget.fed += m;
    }
}

void Simulation::account_gas_step() {
    // the gas step's budgets are global sums (the same on every rank)
    const auto& sp = m_gas_report.species;
    if (sp.dt > 0) {
        m_budget.tar_out += sp.dt * sp.outflow(0);
        m_budget.gas_out += sp.dt * sp.outflow(1);
        m_budget.tar_cracked += sp.dt * sp.cracking;
        m_budget.tar_received += sp.dt * sp.particle_source[0];
        m_budget.gas_received += sp.dt * sp.particle_source[1];
        m_budget.cracking_heat += sp.dt * sp.cracking_heat;
    }
    const auto& h = m_gas_report.heat;
    if (h.dt > 0) m_budget.gas_heat_in += h.dt * h.heat_in();
}

void Simulation::set_budget_origin() {
    m_budget_origin_pending = false;
    const ReactiveBudget now = reactive_budget();
    m_budget.origin_step = static_cast<double>(m_step);
    m_budget.origin_time = m_time;
    m_budget.initial_solid = now.solid;
    m_budget.initial_tar = now.tar_in_gas;
    m_budget.initial_gas = now.gas_in_gas;
    m_budget.initial_particle_enthalpy = now.particle_enthalpy;
    m_budget.initial_gas_enthalpy = now.gas_enthalpy;
}

ReactiveBudget Simulation::reactive_budget() {
    if (m_budget_origin_pending) set_budget_origin();
    complete_kick();
    ReactiveBudget b;
    b.step = m_step;
    b.time = m_time;
    const auto cp = material_heat_capacities(m_case);
    const auto s = tracked_solids(m_p, m_fields, m_case.chemistry.material, cp,
                                  m_case.chemistry.char_heat_capacity,
                                  budget_reference_temperature(), [](std::size_t) { return true; });
    // one reduction: the solids and enthalpy, and the particles' own reaction counters
    const auto& r = m_budget_rank;
    double v[13] = {s[0],
                    s[1],
                    s[2],
                    s[3],
                    s[4],
                    r.released_tar,
                    r.released_gas,
                    r.solid_loss,
                    r.char_formed,
                    r.reaction_heat,
                    r.convection_heat,
                    r.conduction_heat,
                    r.mass_loss_enthalpy};
    MPI_Allreduce(MPI_IN_PLACE, v, 13, MPI_DOUBLE, MPI_SUM, m_comm);
    b.solid_cellulose = v[0];
    b.solid_active = v[1];
    b.solid_char = v[2];
    b.solid = v[3];
    b.particle_enthalpy = v[4];
    b.released_tar = v[5];
    b.released_gas = v[6];
    b.solid_loss = v[7];
    b.char_formed = v[8];
    b.reaction_heat = v[9];
    b.convection_heat = v[10];
    b.conduction_heat = v[11];
    b.mass_loss_enthalpy = v[12];
    if (m_gas) {
        const auto& solver = m_gas->solver();
        if (solver.species()) {
            b.tar_in_gas = solver.species_mass(m_gas->state(), 0);
            b.gas_in_gas = solver.species_mass(m_gas->state(), 1);
        }
        // the transported enthalpy, with the mixture's c_p per cell in a species gas
        if (m_gas->state().thermal()) b.gas_enthalpy = solver.gas_enthalpy(m_gas->state());
    }
    const auto& c = m_budget;
    b.origin_step = static_cast<std::int64_t>(c.origin_step);
    b.origin_time = c.origin_time;
    b.initial_solid = c.initial_solid;
    b.fed = c.fed;
    b.exited_cellulose = c.exited_cellulose;
    b.exited_active = c.exited_active;
    b.exited_char = c.exited_char;
    b.exited = c.exited;
    b.initial_tar_in_gas = c.initial_tar;
    b.initial_gas_in_gas = c.initial_gas;
    b.tar_out = c.tar_out;
    b.gas_out = c.gas_out;
    b.tar_cracked = c.tar_cracked;
    b.tar_received = c.tar_received;
    b.gas_received = c.gas_received;
    b.cracking_heat = c.cracking_heat;
    b.initial_particle_enthalpy = c.initial_particle_enthalpy;
    b.fed_enthalpy = c.fed_enthalpy;
    b.exited_enthalpy = c.exited_enthalpy;
    b.initial_gas_enthalpy = c.initial_gas_enthalpy;
    b.gas_heat_in = c.gas_heat_in;
    return b;
}

} // namespace pyrobed::simulation
