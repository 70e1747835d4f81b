#include "service/run_service.hpp"

#include "base/error.hpp"
#include "base/log.hpp"
#include "base/signals.hpp"
#include "checkpoint/h5_file.hpp"
#include "checkpoint/mpi_agree.hpp"
#include "checkpoint/rotation.hpp"
#include "insitu/analysis_link.hpp"
#include "insitu/analysis_server.hpp"
#include "monitor/live_status.hpp"
#include "service/budget_csv.hpp"
#include "service/checkpoints.hpp"
#include "service/gas_state_section.hpp"
#include "service/gas_vtk.hpp"
#include "service/record_fields.hpp"
#include "service/simulation_state.hpp"
#include "service/vtk_output.hpp"
#include "simulation/simulation.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

namespace pyrobed::service {

namespace fs = std::filesystem;
using insitu::KindId;
using insitu::RecordBatch;

namespace {

// Request bits voted over the simulation ranks with the step (Simulation::request).
constexpr int request_checkpoint = 1; // wall-clock checkpoint trigger (rank 0's clock)
constexpr int request_stop = 2;       // signal or --max-hours: checkpoint and stop
constexpr int request_status = 4;     // live status row due (rank 0's clock)
constexpr int request_signal = 8;     // with request_stop: the stop came from a signal

// State codes of the status record's "state" column.
constexpr std::int64_t state_running = 0, state_finished = 1, state_stopped = 2, state_failed = 3;

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

/// exit_position_residence's feed-position bins (docs/insitu.md): the axis (the case key, or
/// for "auto" the first of x, z, y that no feeder's face is normal to) and the range of the
/// feeders' ports along it (the domain's when a feeder's face is normal to it or the range is
/// empty).
void feed_position_bins(const simulation::Case& c, insitu::AnalysisConfig& a) {
    const std::string& key = c.analysis.feed_position_axis;
    auto normal_to = [&](int axis) {
        return std::any_of(c.feeders.begin(), c.feeders.end(),
                           [&](const particles::FeederParams& f) { return f.axis == axis; });
    };
    int axis = key == "y" ? 1 : (key == "z" ? 2 : 0);
    if (key == "auto")
        for (const int candidate : {0, 2, 1})
            if (!normal_to(candidate)) {
                axis = candidate;
                break;
            }
    a.feed_axis = axis;
    a.feed_min = c.domain.lo_m[axis];
    a.feed_max = c.domain.hi_m[axis];
    if (c.feeders.empty() || normal_to(axis)) return;
    double lo = c.domain.hi_m[axis], hi = c.domain.lo_m[axis];
    for (const auto& f : c.feeders) {
        // the port's coordinates: the two axes other than the face's, in axis order
        const int k = axis < f.axis ? axis : axis - 1;
        lo = std::min(lo, f.lo_m[static_cast<std::size_t>(k)]);
        hi = std::max(hi, f.hi_m[static_cast<std::size_t>(k)]);
    }
    if (hi > lo) a.feed_min = lo, a.feed_max = hi;
}

insitu::AnalysisConfig analysis_config(const simulation::Case& c, const std::string& run_dir,
                                       int n_materials) {
    insitu::AnalysisConfig a;
    const auto& an = c.analysis;
    a.sample_every = an.sample_every;
    a.window_steps = an.window_steps;
    a.material_count = n_materials;
    a.height_bins = an.height_bins;
    a.z_min = c.domain.lo_m.z;
    a.z_max = c.domain.hi_m.z;
    a.cross_section_area =
        (c.domain.hi_m.x - c.domain.lo_m.x) * (c.domain.hi_m.y - c.domain.lo_m.y);
    a.speed_bins = an.speed_bins;
    a.speed_max = an.speed_max_m_s;
    a.vtk_every = c.output.vtk_every;
    a.max_in_flight = an.max_in_flight;
    a.output_dir = run_dir + "/analysis";
    if (c.gas.enabled) {
        a.gas.enabled = true;
        a.gas.cells = c.gas.cells;
        a.gas.lo = {c.domain.lo_m.x, c.domain.lo_m.y, c.domain.lo_m.z};
        a.gas.hi = {c.domain.hi_m.x, c.domain.hi_m.y, c.domain.hi_m.z};
        a.bed_surface_solid_fraction = an.bed_surface_solid_fraction;
    }
    a.age_bins = an.age_bins;
    a.age_max_s = an.age_max_s;
    a.rtd_bins = an.rtd_bins;
    a.rtd_max_s = an.rtd_max_s;
    // the residence tasks (insitu/residence_tasks.hpp)
    a.dense_bed_height_m = an.dense_bed_height_m;
    a.dt_s = c.time.dt_s;
    a.position_bins = an.position_bins;
    a.position_rt_bins = an.position_rt_bins;
    a.x_min = c.domain.lo_m.x;
    a.x_max = c.domain.hi_m.x;
    feed_position_bins(c, a);
    a.tasks = insitu::resolve_tasks(an.tasks, an.tasks_where, insitu::default_tasks(a), a);
    return a;
}

/// Analysis root: turns status rows and task summaries into live/status.json.
class StatusFile {
public:
    StatusFile(const simulation::Case& c, const Comms& comms, std::string run_dir)
        : m_path(std::move(run_dir) + "/live/status.json") {
        m_status.case_name = fs::path(c.file).stem().string();
        m_status.end_time = static_cast<double>(c.time.steps) * c.time.dt_s;
        m_status.simulation_ranks =
            comms.sim_size > 0 ? comms.sim_size : comms.world_size - comms.analysis_ranks;
        m_status.analysis_ranks = comms.analysis_ranks;
        m_materials = simulation::material_names(c);
    }

    void update(const RecordBatch& row, const std::vector<insitu::TaskSummary>& tasks) {
        if (row.empty()) return;
        auto& s = m_status;
        auto f64 = [&](const char* name) { return row.column<double>(name)[0]; };
        auto i64 = [&](const char* name) { return row.column<std::int64_t>(name)[0]; };
        s.step = i64("step");
        s.time = f64("time");
        s.wall_seconds = f64("wall_s");
        s.particle_steps_per_s = f64("particle_steps_per_s");
        s.particles.total = i64("particles");
        s.imbalance = f64("imbalance");
        s.max_overlap_ratio = f64("max_overlap_ratio");
        s.analysis_waits = i64("analysis_waits");
        s.analysis_wait_seconds = f64("analysis_wait_s");
        const std::int64_t ck = i64("checkpoint_step");
        if (ck >= 0)
            s.latest_checkpoint = {
                fs::path("checkpoints/" + checkpoint::checkpoint_path(".", ck).filename().string())
                    .string(),
                ck};
        const double rate = f64("steps_per_s");
        const double dt = f64("dt");
        s.eta_seconds.reset();
        if (rate > 0 && dt > 0) s.eta_seconds = std::max(0.0, (s.end_time - s.time) / dt / rate);
        const std::int64_t st = i64("state");
        s.state = st == state_finished  ? "finished"
                  : st == state_stopped ? "stopped for checkpoint"
                  : st == state_failed  ? "failed: see log.txt"
                                        : "running";
        update_budget(row);
        s.tasks.clear();
        s.particle_temperature.clear();
        for (const auto& t : tasks)
            for (const insitu::MaterialRange& r : t.temperature) {
                const auto m = static_cast<std::size_t>(r.material);
                s.particle_temperature.push_back(
                    {m < m_materials.size() ? m_materials[m] : std::string("other"), r.samples,
                     r.mean, r.min, r.max});
            }
        update_residence(tasks);
        for (const auto& t : tasks) {
            monitor::TaskSummary m{t.name, t.scalars, std::nullopt};
            if (!t.plot_x.empty())
                m.profile = monitor::Profile{t.plot_x_label, t.plot_y_label, t.plot_x, t.plot_y};
            s.tasks.push_back(std::move(m));
        }
        try {
            monitor::write_status_atomic(m_path, s);
        } catch (const std::exception& e) {
            log::warn_local(std::string("live status not written: ") + e.what());
        }
    }

private:
    std::string material(std::size_t m) const {
        return m < m_materials.size() ? m_materials[m] : std::string("other");
    }

    /// The status row's budget columns (the latest budget.csv line), the particles per material
    /// and the exit count; a row without them (budget_step < 0, no column) leaves them empty.
    void update_budget(const RecordBatch& row) {
        auto& s = m_status;
        const auto& kind = row.kind();
        auto f64 = [&](const char* name) { return row.column<double>(name)[0]; };
        s.particles.by_material.clear();
        if (kind.find("particles_by_material") >= 0) {
            const auto n = row.column<std::int64_t>("particles_by_material");
            for (std::size_t m = 0; m < n.size(); ++m) s.particles.by_material[material(m)] = n[m];
        }
        const std::int64_t exits = row.column<std::int64_t>("exited_particles")[0];
        s.exited_particles.reset();
        if (exits >= 0) s.exited_particles = exits;
        s.yields.reset();
        const std::int64_t step = row.column<std::int64_t>("budget_step")[0];
        if (step < 0) return;
        monitor::Yields y;
        y.step = step;
        y.time = f64("budget_time");
        y.yield_char = f64("yield_char");
        y.yield_tar = f64("yield_tar");
        y.yield_gas = f64("yield_gas");
        y.unconverted = f64("unconverted");
        y.initial_solid_kg = f64("initial_solid");
        y.fed_kg = f64("fed");
        y.exited_kg = f64("exited");
        y.converted_kg = (y.initial_solid_kg + y.fed_kg) * (1.0 - y.unconverted);
        y.tar_out_kg = f64("tar_out");
        y.gas_out_kg = f64("gas_out");
        y.tar_out_kg_s = f64("tar_out_rate");
        y.gas_out_kg_s = f64("gas_out_rate");
        s.yields = y;
    }

    /// The RTD mean per material of the residence_time_distribution summary.
    void update_residence(const std::vector<insitu::TaskSummary>& tasks) {
        auto& s = m_status;
        s.residence.clear();
        for (const auto& t : tasks)
            for (const insitu::MaterialMean& r : t.residence)
                s.residence.push_back({material(static_cast<std::size_t>(r.material)), r.mean});
    }

    std::string m_path;
    monitor::LiveStatus m_status;
    std::vector<std::string> m_materials;
};

insitu::AnalysisHooks make_hooks(const simulation::Case& c, const Comms& comms,
                                 const std::string& run_dir, std::shared_ptr<StatusFile> status) {
    insitu::AnalysisHooks h;
    const std::string vtk_dir = run_dir + "/vtk";
    h.snapshot = [vtk_dir](std::int64_t step, double time, int piece, int n_pieces,
                           const RecordBatch& b) {
        ParticleColumns cols;
        using namespace insitu::snapshot_field;
        auto copy = [](auto src, auto& dst) { dst.assign(src.begin(), src.end()); };
        copy(b.column<std::uint64_t>(id), cols.id);
        copy(b.column<std::int32_t>(material), cols.material);
        copy(b.column<double>(diameter), cols.diameter);
        copy(b.column<double>(x), cols.position);
        copy(b.column<double>(v), cols.velocity);
        copy(b.column<double>(omega), cols.angular_velocity);
        // every other exported particle field (the kind's extra columns), under its name
        const auto& fields = b.kind().fields;
        for (auto f = static_cast<std::size_t>(first_extra); f < fields.size(); ++f) {
            ExtraPointColumn e{fields[f].name, fields[f].components, {}};
            std::visit([&](const auto& vals) { e.values = vals; }, b.columns()[f]);
            cols.extra.push_back(std::move(e));
        }
        // VTK is for looking, not for the run: a failed write (disk full) is a warning
        try {
            write_particle_piece(vtk_dir, step, piece, n_pieces, cols);
            if (piece == 0) add_to_series(vtk_dir, step, time);
        } catch (const std::exception& e) {
            log::warn_local("VTK output of step " + std::to_string(step) + " failed: " + e.what());
        }
    };
    if (status)
        h.status = [status](const RecordBatch& row, const std::vector<insitu::TaskSummary>& t) {
            status->update(row, t);
        };
    (void)c;
    (void)comms;
    return h;
}

// ------------------------------------------------------------------ simulation ranks

class SimulationRun {
public:
    SimulationRun(const simulation::Case& c, const Comms& comms, const RunOptions& o)
        : m_case(c)
        , m_comms(comms)
        , m_opt(o)
        , m_sim(c, comms.sim)
        , m_ckpt_dir(o.run_dir + "/checkpoints") {
        const bool root = comms.sim_rank == 0;
        std::shared_ptr<StatusFile> status;
        if (comms.analysis_ranks == 0 && root)
            status = std::make_shared<StatusFile>(c, comms, o.run_dir);
        m_link = insitu::make_analysis_link(
            comms,
            analysis_config(c, o.run_dir, static_cast<int>(simulation::material_names(c).size())),
            make_hooks(c, comms, o.run_dir, status));
        m_registry.add(simulation_section(m_sim, comms.sim));
        if (c.gas.enabled) m_registry.add(gas_section(m_sim));
        m_registry.add({"analysis",
                        [this](checkpoint::Writer& w) {
                            const auto blob = m_link->collect_state(m_sim.step_count());
                            const auto* p = reinterpret_cast<const std::uint8_t*>(blob.data());
                            w.write_global<std::uint8_t>(
                                "analysis/state", std::span<const std::uint8_t>(p, blob.size()));
                        },
                        [this](checkpoint::Reader& r, const LoadContext& ctx) {
                            const auto rows = r.global_rows("analysis/state");
                            const auto v = r.read_rows<std::uint8_t>("analysis/state", 0,
                                                                     ctx.sim_rank == 0 ? rows : 0);
                            m_restored_blob.resize(v.size());
                            std::memcpy(m_restored_blob.data(), v.data(), v.size());
                        }});
        auto& t = m_sim.timers();
        t_analysis = t.id("analysis");
        t_checkpoint = t.id("checkpoint");
    }

    RunEnd run() {
        install_stop_signal_handlers();
        m_start = MPI_Wtime();
        m_last_ckpt_wall = m_start;
        try {
            start();
            m_first_step = m_status_step = m_sim.step_count();
            const std::int64_t remaining = m_case.time.steps - m_sim.step_count();
            bool stopped = false;
            if (remaining > 0)
                m_sim.run(remaining, [&] {
                    stopped = !after_step();
                    return !stopped;
                });
            m_loop_seconds = m_sim.loop_seconds();
            if (!stopped && m_last_ckpt_step != m_sim.step_count()) final_checkpoint();
            send_status(stopped ? state_stopped : state_finished);
            m_link->finish();
            report(stopped);
            return stopped ? RunEnd::stopped_for_checkpoint : RunEnd::finished;
        } catch (const NumericalError&) {
            // raised on every simulation rank at the same point with the same message: the
            // engine records rank-local problems and agrees on them (base/agreed_failure.hpp:
            // the guards, the coupling's checks at the end of each fluid step, the pressure
            // solver's global tests), so the collective emergency checkpoint can be written
            emergency_checkpoint();
            fail_cleanly();
            throw;
        } catch (const InputError&) {
            fail_cleanly(); // input errors are found identically on every rank
            throw;
        } catch (const checkpoint::CheckpointError&) {
            fail_cleanly(); // agreed over the simulation ranks by the checkpoint layer
            throw;
        }
        // anything else may be local to one rank: no collective clean-up (main aborts the job)
    }

private:
    void start() {
        if (m_opt.resume) {
            const auto found = checkpoint::find_newest_valid(m_ckpt_dir, m_comms.sim);
            for (const auto& s : found.skipped)
                log::warn("resume: skipped " + s.path.string() + ": " + s.reason);
            if (!found.found)
                throw InputError(m_ckpt_dir + ": no checkpoint that verifies" +
                                 (found.skipped.empty() ? " (none written yet)" : ""));
            log::info("resume: from " + found.found->path.string() + " (step " +
                      std::to_string(found.found->step) + ")");
            read_checkpoint(found.found->path, m_registry, m_comms.sim);
            if (m_opt.restart_analysis) {
                // keep the old results: never overwrite an earlier analysis.until_<step>
                const std::string old = m_opt.run_dir + "/analysis";
                // (rank 0 names and moves it; the log is rank 0's)
                const std::string base = old + ".until_" + std::to_string(m_sim.step_count());
                std::string kept = base;
                if (m_comms.sim_rank == 0) {
                    for (int n = 2; fs::exists(kept); ++n) kept = base + "." + std::to_string(n);
                    if (fs::exists(old)) fs::rename(old, kept);
                }
                MPI_Barrier(m_comms.sim);
                const std::string at = std::to_string(m_sim.step_count());
                log::info("resume: the analysis starts afresh at step " + at +
                          " (--restart-analysis); results before it are in " + kept);
                m_restored_blob.clear();
            }
            m_link->restore_state(m_restored_blob);
            m_last_ckpt_step = m_sim.step_count();
            if (m_comms.sim_rank == 0) {
                truncate_series(m_opt.run_dir + "/vtk", m_sim.time());
                truncate_gas_series(m_opt.run_dir + "/vtk", m_sim.time());
            }
        } else {
            m_sim.setup();
            emit_records(); // step 0
        }
        start_budget();
        const auto& dims = m_sim.decomposition().dims();
        log::info("particles " + std::to_string(m_sim.global_particles()) + ", blocks " +
                  std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                  std::to_string(dims[2]));
        for (const auto& ct : m_sim.collision_times())
            log::info("collision time " + ct.pair + ": t_c = " + fmt("%.4g", ct.tc_s) +
                      " s, t_c/dt = " + fmt("%.3g", ct.ratio));
        m_sim.request(request_status);
    }

    /// After every step: records, checkpoint triggers, next requests. false = stop.
    bool after_step() {
        const int req = m_sim.requests();
        if (req & request_status) send_status(state_running);
        emit_records();
        const auto& ck = m_case.checkpoint;
        const std::int64_t step = m_sim.step_count();
        if (m_sim.has_budget() &&
            (step % m_case.output.thermo_every == 0 || step == m_case.time.steps))
            write_budget(); // with the thermo line
        const bool stop = (req & request_stop) != 0;
        if ((req & request_signal) && m_stop_signal == 0) m_stop_signal = pending_stop_signal();
        const bool due = (ck.every_steps > 0 && step % ck.every_steps == 0) ||
                         (req & request_checkpoint) || stop;
        if (due) {
            if (stop) {
                // the signal may have reached another rank first: name it when this one has it
                const int sig = m_stop_signal;
                const std::string why = (req & request_signal)
                                            ? (sig ? std::string(signal_name(sig)) : "a signal")
                                            : "--max-hours";
                log::info("stop requested (" + why + ") at step " + std::to_string(step) +
                          ": writing a checkpoint");
            }
            checkpoint_now(stop ? "stop" : "periodic", /*fatal=*/stop);
        }
        if (stop) return false;

        // requests for the next step (decided locally, voted with the step)
        const double now = MPI_Wtime();
        if (int sig = pending_stop_signal()) {
            m_stop_signal = sig;
            m_sim.request(request_stop | request_signal);
        }
        if (m_comms.sim_rank == 0) {
            if (ck.every_hours > 0 && now - m_last_ckpt_wall >= 3600 * ck.every_hours)
                m_sim.request(request_checkpoint);
            if (m_opt.max_hours > 0 && now - m_start >= 0.99 * 3600 * m_opt.max_hours)
                m_sim.request(request_stop);
            if (now - m_last_status >= m_case.output.status_every_s) m_sim.request(request_status);
        }
        return true;
    }

    /// budget.csv (docs/chemistry.md, "Budget"): a fresh run starts it with the header and the
    /// set-up's line; a resume keeps the lines up to the checkpoint's step and appends. The file
    /// is for looking: a failed write is a warning (rank 0's), never the run's end.
    void start_budget() {
        if (!m_sim.has_budget()) return;
        const auto b = m_sim.reactive_budget(); // collective (sets a resumed budget's origin)
        if (m_comms.sim_rank != 0) return;
        keep_budget(b);
        try {
            prepare_budget_csv(budget_path(), m_opt.resume, m_sim.step_count());
            if (!m_opt.resume) append_budget_csv(budget_path(), b);
        } catch (const std::exception& e) {
            log::warn_local(std::string("budget.csv not written: ") + e.what());
        }
    }

    void write_budget() {
        ScopedTimer timer(m_sim.timers(), t_analysis);
        const auto b = m_sim.reactive_budget(); // collective
        if (m_comms.sim_rank != 0) return;
        append_budget_csv(budget_path(), b);
        keep_budget(b);
    }

    std::string budget_path() const { return m_opt.run_dir + "/budget.csv"; }

    void emit_records() {
        ScopedTimer timer(m_sim.timers(), t_analysis);
        const std::int64_t step = m_sim.step_count();
        const auto vtk_every = m_case.output.vtk_every;
        // this rank's removed particles, before the sample of this step (docs/feeding.md)
        if (auto exits = m_sim.take_exit_events(); !exits.empty())
            m_link->send(
                exit_batch(exits, m_sim.exit_event_fields(), step, m_sim.time(), m_comms.sim_rank));
        if (m_sim.gas() && vtk_every > 0 && step % vtk_every == 0)
            write_gas_vtk(m_opt.run_dir + "/vtk", step, m_sim.time(), *m_sim.gas(), m_comms.sim);
        for (KindId kind : {KindId::particle_sample, KindId::particle_snapshot}) {
            if (!m_link->due(kind, step)) continue;
            const auto& p = m_sim.particles(); // only when due: completes the step's last kick
            const std::size_t n = p.n_owned();
            RecordBatch b(kind, step, m_sim.time(), m_comms.sim_rank, n);
            auto id = b.column<std::uint64_t>("id");
            auto mat = b.column<std::int32_t>("material");
            auto dia = b.column<double>("diameter");
            auto x = b.column<double>("x");
            auto v = b.column<double>("v");
            for (std::size_t i = 0; i < n; ++i) {
                id[i] = p.id[i];
                mat[i] = p.material[i];
                dia[i] = 2 * p.radius[i];
                for (int d = 0; d < 3; ++d) {
                    x[3 * i + static_cast<std::size_t>(d)] = p.x[i][d];
                    v[3 * i + static_cast<std::size_t>(d)] = p.v[i][d];
                }
            }
            if (kind == KindId::particle_snapshot) {
                auto w = b.column<double>("omega");
                for (std::size_t i = 0; i < n; ++i)
                    for (int d = 0; d < 3; ++d)
                        w[3 * i + static_cast<std::size_t>(d)] = p.omega[i][d];
            }
            fill_extra_columns(p, b); // the scene's recorded / exported module fields
            m_link->send(b);
            if (kind == KindId::particle_sample && m_link->due(KindId::gas_sample, step))
                m_link->send(gas_sample(step));
        }
    }

    /// This rank's owned gas cells: global index, ε_f and p (a field slab).
    RecordBatch gas_sample(std::int64_t step) const {
        const auto& gas = *m_sim.gas();
        const auto& own = gas.layout().owned_cells();
        const auto n = gas.layout().geometry().n;
        RecordBatch b(KindId::gas_sample, step, m_sim.time(), m_comms.sim_rank,
                      static_cast<std::size_t>(own.cells()));
        auto cell = b.column<std::int64_t>(insitu::gas_sample_field::cell);
        auto eps = b.column<double>(insitu::gas_sample_field::eps_f);
        auto p = b.column<double>(insitu::gas_sample_field::p);
        auto t = b.column<double>(insitu::gas_sample_field::T_f);
        auto y_tar = b.column<double>(insitu::gas_sample_field::Y_tar);
        auto y_gas = b.column<double>(insitu::gas_sample_field::Y_gas);
        auto crack = b.column<double>(insitu::gas_sample_field::tar_cracking);
        const bool thermal = gas.state().thermal();
        const double uniform = gas.solver().params().temperature;
        const fluid::SpeciesTransport* species = gas.solver().species();
        std::size_t r = 0;
        grid::Field::for_each(own, [&](int i, int j, int k) {
            cell[r] =
                i + static_cast<std::int64_t>(n[0]) * (j + static_cast<std::int64_t>(n[1]) * k);
            eps[r] = gas.state().eps_f(i, j, k);
            p[r] = gas.state().p(i, j, k);
            t[r] = thermal ? gas.state().temperature(i, j, k) : uniform;
            y_tar[r] = species ? species->mass_fraction(gas.state(), 0)(i, j, k) : 0.0;
            y_gas[r] = species ? species->mass_fraction(gas.state(), 1)(i, j, k) : 0.0;
            crack[r] = species ? species->cracking_rate()(i, j, k) : 0.0;
            ++r;
        });
        return b;
    }

    /// Collective over the simulation ranks (thermo); simulation rank 0 sends the row.
    void send_status(std::int64_t state) {
        ScopedTimer timer(m_sim.timers(), t_analysis);
        const auto th = m_sim.thermo(); // completes the step's kick: particles() costs nothing
        const auto st = m_link->stats();
        // [analysis waits, owned particles per material], one reduction
        std::vector<std::int64_t> sums(1 + m_sim.material_names().size(), 0);
        sums[0] = st.waits;
        const auto& p = std::as_const(m_sim).particles(); // const: no ghost update requested
        for (std::size_t i = 0; i < p.n_owned(); ++i)
            if (const auto m = static_cast<std::size_t>(p.material[i]); m + 1 < sums.size())
                ++sums[m + 1];
        double wait_s = st.wait_seconds;
        MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()), MPI_INT64_T,
                      MPI_SUM, m_comms.sim);
        const std::int64_t waits = sums[0];
        MPI_Allreduce(MPI_IN_PLACE, &wait_s, 1, MPI_DOUBLE, MPI_MAX, m_comms.sim);
        const bool exits = !m_case.feeders.empty() || m_case.removal.any();
        const std::int64_t exited = exits ? m_sim.exited_particles() : -1; // collective
        const double now = MPI_Wtime();
        const double dsteps = static_cast<double>(th.step - m_status_step);
        const double rate = now > m_last_status && dsteps > 0 ? dsteps / (now - m_last_status) : 0;
        if (dsteps > 0) m_rate = rate;
        m_last_status = now;
        m_status_step = th.step;
        if (m_comms.sim_rank != 0) return;
        RecordBatch b(KindId::status, th.step, th.time, 0, 1);
        b.column<std::int64_t>("step")[0] = th.step;
        b.column<double>("time")[0] = th.time;
        b.column<double>("wall_s")[0] = now - m_start;
        b.column<double>("particle_steps_per_s")[0] = m_rate * static_cast<double>(th.particles);
        b.column<std::int64_t>("particles")[0] = th.particles;
        b.column<double>("imbalance")[0] = th.imbalance;
        b.column<double>("max_overlap_ratio")[0] = th.max_overlap_ratio;
        b.column<std::int64_t>("analysis_waits")[0] = waits;
        b.column<double>("analysis_wait_s")[0] = wait_s;
        b.column<std::int64_t>("checkpoint_step")[0] = m_last_ckpt_step;
        b.column<double>("steps_per_s")[0] = m_rate;
        b.column<double>("dt")[0] = m_case.time.dt_s;
        b.column<std::int64_t>("state")[0] = state;
        if (b.kind().find("particles_by_material") >= 0) {
            auto by = b.column<std::int64_t>("particles_by_material");
            for (std::size_t m = 0; m < by.size() && m + 1 < sums.size(); ++m) by[m] = sums[m + 1];
        }
        b.column<std::int64_t>("exited_particles")[0] = exited;
        fill_budget_columns(b);
        m_link->send(b);
    }

    /// The status row's budget columns from the budget of the latest thermo line (no reduction
    /// of its own); budget_step -1 without a budget.
    void fill_budget_columns(RecordBatch& b) const {
        b.column<std::int64_t>("budget_step")[0] = m_budget ? m_budget->step : -1;
        if (!m_budget) return;
        const auto& y = *m_budget;
        auto set = [&](const char* name, double v) { b.column<double>(name)[0] = v; };
        set("budget_time", y.time);
        set("yield_char", y.yield_char());
        set("yield_tar", y.yield_tar());
        set("yield_gas", y.yield_gas());
        set("unconverted", y.unconverted());
        set("initial_solid", y.initial_solid);
        set("fed", y.fed);
        set("exited", y.exited);
        set("tar_out", y.tar_out);
        set("gas_out", y.gas_out);
        // the outlet fluxes over the last thermo interval
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double dt = m_budget_before ? y.time - m_budget_before->time : 0.0;
        set("tar_out_rate", dt > 0.0 ? (y.tar_out - m_budget_before->tar_out) / dt : nan);
        set("gas_out_rate", dt > 0.0 ? (y.gas_out - m_budget_before->gas_out) / dt : nan);
    }

    /// The live status's budget: the latest line and the one before (outlet fluxes).
    void keep_budget(const simulation::ReactiveBudget& b) {
        m_budget_before = m_budget;
        m_budget = b;
    }

    void checkpoint_now(const char* why, bool fatal = false) {
        ScopedTimer timer(m_sim.timers(), t_checkpoint);
        try {
            reserve_checkpoint_space();
            const auto w =
                write_checkpoint(m_ckpt_dir, m_sim.step_count(), m_sim.time(), m_registry,
                                 m_case.resolved_toml, m_case.checkpoint.keep, m_comms.sim);
            m_last_ckpt_step = m_sim.step_count();
            m_ckpt_seconds += w.seconds;
            m_ckpt_bytes = w.bytes;
            ++m_ckpt_count;
            log::info(std::string("checkpoint (") + why + "): " + w.path.string() + ", " +
                      fmt("%.3g", static_cast<double>(w.bytes) / 1e6) + " MB in " +
                      fmt("%.3g", w.seconds) + " s");
        } catch (const checkpoint::CheckpointError& e) {
            log::error(std::string("checkpoint failed: ") + e.what() +
                       "; the older checkpoints are kept");
            if (fatal) throw;
        }
        m_last_ckpt_wall = MPI_Wtime();
    }

    /// The checkpoint at the end of a finished run, so that it can be extended. Its failure
    /// (disk full) is fatal, exit code 6 (docs/exit-codes.md): a run that ended without its final
    /// state must not look finished. The error names the newest checkpoint that exists, where
    /// `pyrobed resume` would continue from.
    void final_checkpoint() {
        const auto kept = checkpoint::list_checkpoints(m_ckpt_dir); // newest first
        try {
            checkpoint_now("final", /*fatal=*/true);
        } catch (const checkpoint::CheckpointError& e) {
            const std::string newest = kept.empty()
                                           ? std::string("none exists (the run has no checkpoint)")
                                           : kept.front().path.string() + " (step " +
                                                 std::to_string(kept.front().step) + ")";
            const std::string line = "the final checkpoint (step " +
                                     std::to_string(m_sim.step_count()) +
                                     ") was not written; the newest checkpoint: " + newest;
            log::error(line);
            throw checkpoint::CheckpointError(std::string(e.what()) + "\n" + line);
        }
    }

    /// Collective over the simulation ranks, before every checkpoint: rank 0 allocates the
    /// newest checkpoint's size + 25 % + 1 MiB (the state grows little between checkpoints:
    /// contact histories, a few particles) in the checkpoint directory (posix_fallocate of a
    /// probe file, removed again); nothing without an earlier checkpoint to size it by. A full
    /// disk or a file size limit fails here with a CheckpointError on every rank, before HDF5
    /// opens a file it could not close: HDF5 1.10 crashes at MPI_Finalize closing a checkpoint
    /// whose flush failed (checkpoint::Writer::abandon leaves it open), which would turn any
    /// exit code, even 0 after a failed periodic checkpoint, into a segmentation fault.
    void reserve_checkpoint_space() {
        std::string err;
        if (m_comms.sim_rank == 0) { // decides alone; the others learn the result below
            const auto kept = checkpoint::list_checkpoints(m_ckpt_dir); // newest first
            std::error_code ec;
            const std::uintmax_t previous = kept.empty() ? 0 : fs::file_size(kept.front().path, ec);
            const std::uintmax_t bytes = previous + previous / 4 + (1u << 20);
            const std::string probe = m_ckpt_dir + "/.space_probe";
            int rc = 0;
            if (previous > 0 && !ec) {
                const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
                rc = fd < 0 ? errno : ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
                if (fd >= 0) ::close(fd);
                ::unlink(probe.c_str());
            }
            // only a lack of space fails here; anything else (no fallocate on this file
            // system, permissions) is left to the checkpoint writer to report
            if (rc == ENOSPC || rc == EFBIG || rc == EDQUOT)
                err = "checkpoint '" + probe + "': no room for the next checkpoint: " +
                      fmt("%.3g", static_cast<double>(bytes) / 1e6) +
                      " MB (the previous checkpoint's size + 25 % + 1 MiB) could not be " +
                      "allocated: " + std::strerror(rc) + " (disk full, quota or file size limit)";
        }
        if (auto msg = checkpoint::agree_on_error(m_comms.sim, err))
            throw checkpoint::CheckpointError(*msg);
    }

    void emergency_checkpoint() noexcept {
        try {
            const auto path =
                fs::path(m_ckpt_dir) / ("emergency_" + std::to_string(m_sim.step_count()) + ".h5");
            // no rank may leave before the collective Writer: rank 0 creates the directory
            // without throwing, and the Writer agrees on its failure (CheckpointError on every
            // rank, caught below)
            if (m_comms.sim_rank == 0) {
                std::error_code ec;
                fs::create_directories(m_ckpt_dir, ec);
            }
            StateRegistry reg;
            reg.add(simulation_section(m_sim, m_comms.sim));
            checkpoint::Writer w(path.string(), m_comms.sim, PYROBED_VERSION);
            w.attribute("/", "step", m_sim.step_count());
            w.attribute("/", "time", m_sim.time());
            w.attribute("/", "sim_ranks", comm_size(m_comms.sim));
            w.write_text("case/toml", m_case.resolved_toml);
            reg.save(w);
            w.commit();
            log::error("emergency checkpoint: " + path.string() +
                       " (for inspection and export-vtk; resume uses the regular checkpoints)");
        } catch (const std::exception& e) {
            log::error(std::string("emergency checkpoint failed: ") + e.what());
        }
    }

    void fail_cleanly() noexcept {
        try {
            send_status(state_failed);
            m_link->finish(); // releases the analysis ranks
        } catch (...) {
        }
    }

    void report(bool stopped) {
        const double loop = m_loop_seconds;
        const auto np = m_sim.global_particles();
        const std::int64_t steps = m_sim.step_count() - m_first_step;
        const double pps =
            loop > 0 ? static_cast<double>(np) * static_cast<double>(steps) / loop : 0;
        char line[320];
        std::snprintf(line, sizeof line,
                      "loop time %.4g s on %d rank(s) for %lld steps with %lld particles: "
                      "%.4g particle-steps/s, %.4g per core",
                      loop, m_comms.sim_size, static_cast<long long>(steps),
                      static_cast<long long>(np), pps, pps / m_comms.sim_size);
        log::info(line);
        const auto st = m_link->stats();
        double send_s = st.send_seconds, wait_s = st.wait_seconds;
        std::int64_t waits = st.waits;
        MPI_Allreduce(MPI_IN_PLACE, &send_s, 1, MPI_DOUBLE, MPI_MAX, m_comms.sim);
        MPI_Allreduce(MPI_IN_PLACE, &wait_s, 1, MPI_DOUBLE, MPI_MAX, m_comms.sim);
        MPI_Allreduce(MPI_IN_PLACE, &waits, 1, MPI_INT64_T, MPI_SUM, m_comms.sim);
        log::info("analysis: " + fmt("%.3g", send_s) + " s sending (max over ranks), " +
                  std::to_string(waits) + " waits (" + fmt("%.3g", wait_s) + " s); checkpoints: " +
                  std::to_string(m_ckpt_count) + " written in " + fmt("%.3g", m_ckpt_seconds) +
                  " s, last " + fmt("%.3g", static_cast<double>(m_ckpt_bytes) / 1e6) + " MB");
        log::info("\n" + m_sim.timing_report(loop));
        if (m_comms.sim_rank == 0) {
            std::ofstream js(m_opt.run_dir + "/summary.json");
            js << "{\"case\": \"" << m_case.file << "\", \"ranks\": " << m_comms.sim_size
               << ", \"analysis_ranks\": " << m_comms.analysis_ranks
               << ", \"step\": " << m_sim.step_count() << ", \"steps_run\": " << steps
               << ", \"particles\": " << np << ", \"loop_seconds\": " << loop
               << ", \"pps\": " << pps << ", \"rebuilds\": " << m_sim.rebuilds()
               << ", \"checkpoints\": " << m_ckpt_count
               << ", \"checkpoint_seconds\": " << m_ckpt_seconds
               << ", \"analysis_send_seconds\": " << send_s << ", \"analysis_waits\": " << waits
               << ", \"state\": \"" << (stopped ? "stopped for checkpoint" : "finished") << "\"}\n";
        }
    }

    const simulation::Case& m_case;
    const Comms& m_comms;
    RunOptions m_opt;
    simulation::Simulation m_sim;
    std::string m_ckpt_dir;
    std::unique_ptr<insitu::AnalysisLink> m_link;
    StateRegistry m_registry;
    std::vector<std::byte> m_restored_blob;
    int t_analysis = 0, t_checkpoint = 0;
    double m_start = 0, m_last_ckpt_wall = 0, m_last_status = 0, m_rate = 0;
    double m_loop_seconds = 0, m_ckpt_seconds = 0;
    std::uintmax_t m_ckpt_bytes = 0;
    int m_ckpt_count = 0, m_stop_signal = 0;
    std::int64_t m_last_ckpt_step = -1, m_status_step = 0, m_first_step = 0;
    // simulation rank 0: the budgets of the latest two thermo lines (the live status's yields)
    std::optional<simulation::ReactiveBudget> m_budget, m_budget_before;
};

} // namespace

std::vector<std::string> analysis_tasks(const simulation::Case& c) {
    configure_particle_records(c);
    const insitu::AnalysisConfig a =
        analysis_config(c, "", static_cast<int>(simulation::material_names(c).size()));
    insitu::validate(a);
    return a.tasks;
}

RunEnd run_case(const simulation::Case& c, const Comms& comms, const RunOptions& o) {
    // every rank: mpirun forwards SIGUSR1 to all of them (analysis ranks ignore the request;
    // the simulation ranks act on it at the next step boundary)
    install_stop_signal_handlers();
    // every rank, before any record exists: the particle kinds' columns from the scene's field
    // registry (the same on both sides of the transport; the layout hash checks it)
    configure_particle_records(c);
    insitu::configure_status_kind(static_cast<int>(simulation::material_names(c).size()));
    if (comms.is_simulation()) {
        SimulationRun run(c, comms, o);
        return run.run();
    }
    // analysis rank
    std::shared_ptr<StatusFile> status;
    int arank = 0;
    MPI_Comm_rank(comms.analysis, &arank);
    if (arank == 0) status = std::make_shared<StatusFile>(c, comms, o.run_dir);
    insitu::AnalysisServer server(
        comms,
        analysis_config(c, o.run_dir, static_cast<int>(simulation::material_names(c).size())),
        make_hooks(c, comms, o.run_dir, status));
    server.run();
    return RunEnd::finished;
}

} // namespace pyrobed::service
