#pragma once
// Simulation: owns the state of one run on the simulation communicator and advances it.
// The step (step()) is the pipeline of ARCHITECTURE.md §3, one timed task per line; a DEM-only
// scene has only DEM tasks. Later issues add gas, heat and chemistry tasks to the same list.
#include "base/agreed_failure.hpp"
#include "base/timer.hpp"
#include "chemistry/reactions.hpp"
#include "contact/contact_forces.hpp"
#include "decomposition/decomposition.hpp"
#include "decomposition/particle_comm.hpp"
#include "particles/feeder.hpp"
#include "particles/neighbor_list.hpp"
#include "particles/particle_store.hpp"
#include "simulation/case.hpp"
#include "simulation/gas_phase.hpp"
#include "simulation/scene.hpp"
#include "simulation/scene_fields.hpp"
#include "simulation/step_tasks.hpp"
#include "thermal/conduction.hpp"
#include "thermal/temperature.hpp"

#include <mpi.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pyrobed::simulation {

/// Global diagnostics (collective to compute).
struct Thermo {
    std::int64_t step = 0;
    double time = 0;
    double kinetic_energy = 0; // J, translational + rotational
    double contacts = 0;       // particle-particle contacts
    double wall_contacts = 0;
    double max_overlap_ratio = 0; // overlap / smaller diameter
    std::int64_t rebuilds = 0;
    std::int64_t particles = 0;
    double imbalance = 1;
    double gas_pressure_drop = 0; // Pa, bottom minus top cell layer (gas scenes)
    int gas_iterations = 0;       // PCG iterations of the last pressure solve
};

/// State of every particle gathered on rank 0 ordered by id (tests, comparisons).
struct GatheredState {
    std::vector<std::uint64_t> id;
    std::vector<Vec3> x, v, omega;
};

/// One particle that left the domain (docs/feeding.md): through an open outlet face or into a
/// removal box, at a list build.
struct ExitEvent {
    std::uint64_t id = 0;
    int material = 0;
    double time = 0;       // s, the state time of the list build that removed it
    double birth_time = 0; // s, when it entered the domain (0: an initial particle)
    double diameter = 0;   // m
    double mass = 0;       // kg
    Vec3 x{}, v{};         // m, m/s (position unwrapped: beyond the outlet face)
    /// Every `recorded` double particle field, in Simulation::exit_event_fields() order (the
    /// temperature with heat transfer, the species masses of the chemistry, ...).
    std::vector<double> recorded;
    double residence_time() const { return time - birth_time; }
};

/// The mass and energy budget of a scene with chemistry, feeders or removal (docs/chemistry.md,
/// "Budget"): global sums, the same on every rank. Masses in kg, energies in J. "Cumulative"
/// counts from the budget's origin (set-up; or the resume of a checkpoint written without the
/// budget, where the balance restarts exactly at the state read). The solids are those of the
/// tracked particles: the reactive material with chemistry (its three species), every particle
/// without (total mass only).
struct ReactiveBudget {
    std::int64_t step = 0, origin_step = 0;
    double time = 0, origin_time = 0; // s
    // solids in the domain now, and at the origin
    double solid_cellulose = 0, solid_active = 0, solid_char = 0, solid = 0, initial_solid = 0;
    double fed = 0; // cumulative mass fed by the feeders (tracked material)
    // cumulative mass removed at outlets and removal boxes, per species and in total
    double exited_cellulose = 0, exited_active = 0, exited_char = 0, exited = 0;
    // tar and gas (species) in the gas now, Σ ε_f ρ_f Y V, and at the origin
    double tar_in_gas = 0, gas_in_gas = 0, initial_tar_in_gas = 0, initial_gas_in_gas = 0;
    // cumulative net outflow through the domain faces (convection + diffusion), and cracking
    double tar_out = 0, gas_out = 0, tar_cracked = 0;
    // cumulative: what the gas species received from the particles (Σ S_k V Δt_f), and what the
    // particles released and lost (their reaction steps; char formed stays in the particles)
    double tar_received = 0, gas_received = 0;
    double released_tar = 0, released_gas = 0, solid_loss = 0, char_formed = 0;
    // energy: cumulative reaction heat of the particles (Σ Q, > 0 heats them) and of the tar
    // cracking (−ΔH4 × cracked, into the gas); the particles' enthalpy Σ m c_p (T_p − T_ref)
    // and the fed and exited particles' enthalpy (cumulative); the gas enthalpy
    // Σ ε ρ c_p (T − T_ref) V now and at the origin, and the cumulative heat into the gas of its
    // energy steps (Δt × GasHeatBudget::heat_in()). T_ref: the gas's temperature_k (0 K
    // without a gas). Zeros where the scene has no such term.
    double reaction_heat = 0, cracking_heat = 0;
    double particle_enthalpy = 0, initial_particle_enthalpy = 0, fed_enthalpy = 0;
    double exited_enthalpy = 0;
    double gas_enthalpy = 0, initial_gas_enthalpy = 0, gas_heat_in = 0;
    // the particles' side, cumulative (J into the particles): the convective heat of the
    // convection steps (Δt_f Σ q_conv), the conduction steps' net heat (Σ over the pairs
    // cancels: the walls' heat), and the enthalpy that leaves with the mass they release
    // (Σ Δm c_p (T_p − T_ref) of the reaction steps, the T_p before the step)
    double convection_heat = 0, conduction_heat = 0, mass_loss_enthalpy = 0;

    /// The mass balance, in − out − in the domain (kg; round-off):
    /// initial + fed − exited − solid − [(tar + gas in the gas − initial) + tar out + gas out].
    double mass_residual() const {
        return initial_solid + fed - exited - solid -
               ((tar_in_gas - initial_tar_in_gas) + (gas_in_gas - initial_gas_in_gas) + tar_out +
                gas_out);
    }
    /// The mass basis of the yields: initial solids + fed (kg).
    double basis() const { return initial_solid + fed; }
    /// Yields on the basis: char (in the particles and exited), tar and gas (in the gas, above
    /// the origin's, and out through the faces; cracking moves tar to gas), and the solid not
    /// yet converted (cellulose + active, in the domain and exited).
    double yield_char() const { return ratio(solid_char + exited_char); }
    double yield_tar() const { return ratio(tar_in_gas - initial_tar_in_gas + tar_out); }
    double yield_gas() const { return ratio(gas_in_gas - initial_gas_in_gas + gas_out); }
    double unconverted() const {
        return ratio(solid_cellulose + solid_active + exited_cellulose + exited_active);
    }
    /// The gas's energy balance (J; not round-off, docs/chemistry.md "Energy"): enthalpy
    /// change − cumulative heat in.
    double gas_energy_residual() const { return gas_enthalpy - initial_gas_enthalpy - gas_heat_in; }
    /// The particles' energy balance (J; round-off): enthalpy change − (fed − exited + reaction
    /// heat − mass-loss enthalpy + convective and conduction heat).
    double particle_energy_residual() const {
        return particle_enthalpy - initial_particle_enthalpy -
               (fed_enthalpy - exited_enthalpy + reaction_heat - mass_loss_enthalpy +
                convection_heat + conduction_heat);
    }
    /// The scale of that balance: Σ of the terms' magnitudes (J).
    double particle_energy_scale() const {
        return std::abs(particle_enthalpy) + std::abs(initial_particle_enthalpy) +
               std::abs(fed_enthalpy) + std::abs(exited_enthalpy) + std::abs(reaction_heat) +
               std::abs(mass_loss_enthalpy) + std::abs(convection_heat) + std::abs(conduction_heat);
    }

private:
    double ratio(double m) const { return basis() > 0 ? m / basis() : 0.0; }
};

/// What a checkpoint holds besides the particle fields (ParticleStore::fields(), checkpointed).
struct ResumeState {
    std::int64_t step = 0, rebuilds = 0;
    double time = 0, overlap_warned = 0;
    /// Contact history: any superset of the records of this rank's pairs.
    std::vector<contact::HistoryRecord> history;
    /// Present when resuming on the simulation-rank count that wrote the checkpoint, each rank
    /// holding the particles it wrote in the order it wrote them: the run then continues bitwise
    /// as if uninterrupted (same cuts, same lists).
    std::optional<decomposition::BalancedCuts> cuts;
    double imbalance = 1;
    /// The bin grid the cuts index (checkpoints from before it was recorded: absent). When it
    /// differs from this build's, the cuts mean other planes: resume() then balances afresh.
    std::optional<std::array<int, 3>> bins;
    /// The next particle id (0: a checkpoint from before feeding: global max id + 1).
    std::uint64_t next_id = 0;
    /// The feeders' state, one per [[feeders]] table (absent in checkpoints from before).
    std::optional<std::vector<particles::FeederState>> feeders;
    /// Particles removed so far, over all ranks (the same on every rank).
    std::int64_t exited = 0;
    /// The budget's replicated counters (Simulation::budget_counters() order); absent in
    /// checkpoints written before the budget: the budget restarts at the resume (exact).
    std::optional<std::vector<double>> budget;
    /// This rank's counters of its own reaction steps (same rank count as the writer), or on
    /// rank 0 the sums over the writer's ranks (another rank count; zeros elsewhere).
    std::vector<double> budget_rank;
};

class Simulation {
public:
    Simulation(const Case& c, MPI_Comm sim_comm);

    /// Insert particles, decompose, build lists, first forces, stability checks.
    void setup();
    /// One step: the due tasks of the scene's task table, in order (task_table()).
    void step();
    /// The scene's task table as the log shows it.
    std::string task_table() const;
    const std::vector<StepTask>& tasks() const { return m_tasks; }
    /// Run up to n steps with thermo lines and guards. after_step (if given) runs after every
    /// step on every rank and returns false to stop early (the same answer on every rank).
    void run(std::int64_t n, const std::function<bool()>& after_step = {});

    /// Request bits (e.g. "checkpoint now" from a signal or a wall clock seen on one rank),
    /// OR-reduced over the simulation ranks during the next step at no extra cost (they ride on
    /// the step's rebuild vote); requests() returns the reduced bits after that step.
    void request(int bits) { m_request_local |= bits; }
    int requests() const { return m_request_global; }

    /// This rank's part of the checkpoint state (besides the particle fields).
    ResumeState resume_state() const;
    /// Instead of setup(): continue from a checkpoint. particles() holds owned particles with
    /// their checkpointed fields (this rank's slice); see ResumeState::cuts for exactness.
    void resume(const ResumeState& r);

    Thermo thermo();              // collective
    GatheredState gather() const; // collective, result on rank 0
    /// A double particle field (by registry name) of every particle on rank 0, ordered by id.
    std::vector<double> gather_field(const std::string& name) const; // collective
    std::vector<CollisionTime> collision_times() const;              // collective
    std::string timing_report(double loop_seconds) const;            // collective

    /// The particles, with their velocities at the end of the last step (complete_kick()).
    const particles::ParticleStore& particles() const {
        complete_kick();
        return m_p;
    }
    particles::ParticleStore& particles() {
        complete_kick();
        m_ghost_fields_changed = true; // the caller may change them: the next step sends them
        return m_p;
    }
    const decomposition::Decomposition& decomposition() const { return m_dec; }
    std::int64_t step_count() const { return m_step; }
    double time() const { return m_time; }
    std::int64_t global_particles() const;
    double loop_seconds() const { return m_loop_seconds; }
    std::int64_t rebuilds() const { return m_rebuilds; }
    /// Cut-plane changes by the load balancer since setup() or resume() (not checkpointed).
    std::int64_t rebalances() const { return m_rebalances; }
    const TaskTimers& timers() const { return m_timers; }
    TaskTimers& timers() { return m_timers; } // services add their tasks to the same table
    const std::vector<std::string>& material_names() const { return m_material_names; }
    const Thermo& last_thermo() const { return m_last_thermo; }
    /// The gas phase, or nullptr in a DEM-only scene.
    const GasPhase* gas() const { return m_gas.get(); }
    GasPhase* gas() { return m_gas.get(); }
    const fluid::GasStepReport& last_gas_step() const { return m_gas_report; }

    // ---- particles that come and go (docs/feeding.md) ----
    /// Per-module initialisation of fed particles: called on every rank after each list build
    /// that inserted particles, with the owned index range [first, last) of the new particles
    /// (core fields, birth_time and the temperature are set; other fields are zero).
    using InsertHook = std::function<void(particles::ParticleStore&, std::size_t, std::size_t)>;
    void on_insert(InsertHook hook) { m_insert_hooks.push_back(std::move(hook)); }
    /// The exit events of this rank since the last call (removed at list builds).
    std::vector<ExitEvent> take_exit_events() { return std::exchange(m_exit_events, {}); }
    /// The names of ExitEvent::recorded.
    const std::vector<std::string>& exit_event_fields() const { return m_exit_fields; }
    const std::vector<particles::FeederState>& feeder_states() const { return m_feed_states; }
    /// Particles fed so far by all feeders (the same on every rank).
    std::int64_t fed_particles() const;
    /// Particles removed so far on all ranks (collective).
    std::int64_t exited_particles() const;
    /// The id the next fed particle takes (the same on every rank).
    std::uint64_t next_id() const { return m_next_id; }

    /// Run the stability guards now (NaN, escape, overlap); throws NumericalError on every rank.
    void check_health();
    /// The collision-time guard (collective; at every list build): t_c/dt of every pair of
    /// materials present, from the smallest mass of each (one MPI_Allreduce), with the
    /// collision-time limit. A contact left unresolved (t_c/dt below stability.tc_ratio_error,
    /// unless allow_low_tc_ratio) throws NumericalError on every rank, naming the pairs, the
    /// masses, the step and the remedy. Masses that shrink or particles
    /// fed in between list builds are checked at the next build, before its forces.
    void recheck_collision_times();

    /// Initialise the module fields of owned particle i just added to particles() (its core
    /// fields and temperature set): the chemistry fields (pure cellulose for the reactive
    /// material, d0, M_w0). Insertion calls it; so must every other source of new particles.
    void init_new_particle(std::size_t i);
    /// Reactive scenes: this rank's sums over the reaction steps since set-up or resume (not
    /// checkpointed) of the tar and gas released, char formed, solid mass lost and reaction
    /// heat (kg, J); `particles`: the reactive particles of the last step.
    const chemistry::ReactionTotals& reaction_sums() const { return m_reaction_sums; }
    /// DEM steps per reaction step (the fluid step with a gas, heat.every_steps without).
    std::int64_t reaction_every() const;
    double reaction_dt() const;

    // ---- the mass and energy budget (docs/chemistry.md, "Budget") ----
    /// Scenes with chemistry, feeders or removal keep a budget.
    bool has_budget() const { return m_budget_on; }
    /// The budget now (collective: a few reductions; the same result on every rank).
    ReactiveBudget reactive_budget();
    /// Names of the replicated and rank-local counters (checkpoint layout).
    static const std::vector<std::string>& budget_counter_names();
    static const std::vector<std::string>& budget_rank_counter_names();

private:
    template <class F> void task(int id, F&& f) {
        ScopedTimer t(m_timers, id);
        f();
    }
    /// The scene's step: one line per task (ARCHITECTURE.md §3).
    void build_tasks();
    // the tasks of one DEM step
    void kick_drift();
    void vote();
    void pair_forces();
    void wall_forces();
    void drag_forces();
    /// One conduction step (heat.every_steps DEM steps): contact, PFP, walls; T_p.
    void heat_step();
    /// T_p from the convection of the fluid step's deposit.
    void convection_step();
    void insert_particles();
    /// m_range and m_extra_range from m_rmax.
    void set_range();
    void rebuild();
    /// Ghosts, neighbour and wall lists and their history for the current owned particles.
    void build_lists(const contact::HistoryTable& table);
    /// The forces of the current positions (set-up, resume): the force tasks of the step.
    void compute_forces();
    /// Apply the last step's closing half kick if it is still pending (step() leaves it to the
    /// next kick_drift, which fuses it into its pass over the particles).
    void complete_kick() const;
    void check_time_step();
    /// The reaction step of the reactive material's owned particles (chemistry::react()).
    void reaction_step();
    void set_up_reactions();
    // feeding and removal (docs/feeding.md), parts of rebuild()
    /// Some feeder has particles due and may try now (the same answer on every rank).
    bool feed_wants_build() const;
    /// Some owned particle left through an open outlet face or entered a removal box.
    /// (Checks only the exit candidates of the last list build: m_exit_candidates.)
    bool any_exited() const;
    /// x beyond an open outlet face or inside a removal box, each grown by `margin` (m).
    bool exited(const Vec3& x, double margin = 0.0) const;
    /// The owned particles within half a skin of an open face or a removal box at this build:
    /// no other can exit before the skin check asks for the next build (kick_drift).
    void find_exit_candidates();
    /// The particles the feeders insert at this build (the same on every rank): candidates
    /// tested by their owners against owned and ghost particles, one agreement.
    std::vector<particles::FeedChoice> choose_feed();
    /// Remove the exited owned particles (ghosts already cleared) with their exit events;
    /// `owners` (history record owners) and `cost` follow the new indices.
    void remove_exited(std::vector<std::array<std::int32_t, 2>>& owners, std::vector<double>& cost);
    /// Add the chosen particles this rank owns (after migration), run the insert hooks.
    void insert_fed(const std::vector<particles::FeedChoice>& chosen);
    /// The feeding state of a checkpoint (next id, feeders, exit count).
    void resume_feeding(const ResumeState& r);
    /// A new particle's residence-position fields (fed or initial): feed_x, feed_y, feed_z =
    /// its centre, dense_bed_exit_time = m_feed_time if its centre is above
    /// analysis.dense_bed_height_m, else -1.
    void init_feeding_fields(std::size_t i);
    /// After the drift to time `t` (s): dense_bed_exit_time = t for every owned particle still
    /// at -1 whose centre is now above analysis.dense_bed_height_m (docs/feeding.md).
    void mark_dense_bed_exits(double t);
    // the budget (budget.cpp-like section of simulation.cpp)
    /// The counters that define the budget's origin (solids, gas species and enthalpies now).
    /// Collective.
    void set_budget_origin();
    /// At a list build before removal: the exiting tracked masses and enthalpy (one reduction).
    void account_exits();
    /// At a list build after insertion: the fed mass and enthalpy (replicated choices).
    void account_fed(const std::vector<particles::FeedChoice>& fed);
    /// After each fluid step: the species and heat budgets of the gas step.
    void account_gas_step();
    /// c_p of material m (0 without heat transfer) and T_ref of the enthalpies.
    double budget_heat_capacity(int material) const;
    /// The pair loop's fast-path particles of a mixed scene, chosen at every list build (the
    /// same on every rank: collective).
    contact::IdenticalParticles find_bed_particles() const;
    double budget_reference_temperature() const;
    /// The heat capacity of the reactive material's particles from their composition, for the
    /// heat steps (its pointers are this store's chemistry fields: build it for each step).
    thermal::CompositionCapacity composition_capacity() const;
    /// The counters as the checkpoint holds them (budget_counter_names() order), and back.
    std::vector<double> budget_values() const;
    std::vector<double> budget_rank_values() const;
    void resume_budget(const ResumeState& r);

    const Case m_case; // a copy: the simulation never depends on the caller keeping it alive
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    std::vector<std::string> m_material_names;

    particles::ParticleStore m_p;
    SceneFields m_fields; // the modules' particle fields (declared in m_p)
    particles::NeighborList m_list;
    decomposition::Decomposition m_dec;
    decomposition::GhostPlan m_ghosts;
    contact::ContactModel m_model;
    std::vector<contact::Wall> m_walls;
    contact::WallContacts m_wall_contacts;
    contact::PairHistory m_shear; // aligned with m_list.nbr
    contact::ContactStats m_stats;
    std::unique_ptr<GasPhase> m_gas; // the gas phase when the scene has one
    // heat transfer (scenes with heat.model = "particles")
    thermal::ConductionModel m_conduction;
    std::vector<thermal::PlaneWall> m_heat_walls;
    std::vector<double> m_inv_heat_capacity; // 1/c_p per material
    std::vector<double> m_conductance_sum;   // scratch: Σ conductances per owned particle
    thermal::TemperatureStep m_conduction_step, m_convection_step;
    double m_extra_range = 0;             // beyond r_i + r_j: the PFP lens (list and ghost range)
    chemistry::ReactionParams m_reaction; // reactive scenes
    chemistry::ReactionTotals m_reaction_sums;
    LocalFailure m_reaction_failure; // agreed by the next guard
    fluid::GasStepReport m_gas_report;
    Thermo m_last_thermo;

    double m_dt = 0, m_skin = 0, m_range = 0, m_rmax = 0;
    std::int64_t m_step = 0, m_rebuilds = 0, m_rebalances = 0;
    double m_time = 0, m_loop_seconds = 0;
    bool m_need_rebuild = false;
    mutable bool m_kick_pending = false; // see complete_kick()
    int m_request_local = 0, m_request_global = 0;
    bool m_uniform = false; // all particles share material, radius, mass (fast paths)
    contact::IdenticalParticles m_bed_particles; // a mixed scene's bed material (pair fast path)
    double m_overlap_warned = 0;
    std::vector<double> m_tc_warned; // per collision_times() entry: t_c/dt last warned about
    // the shortest t_c/dt of the last collision-time check (the same on every rank; ratio 0:
    // none yet), named by the guards' messages as the likely cause when below tc_ratio_warn
    CollisionTime m_shortest_tc;
    /// The shortest pair's diagnosis and remedy for a guard's message, or "" when every pair has
    /// t_c/dt >= stability.tc_ratio_warn (docs/stability.md).
    std::string tc_cause() const;
    void remember_shortest(const std::vector<CollisionTime>& times);
    /// The gas guards after the predictor (T_f, rho_f) or the corrector (velocity, CFL): an
    /// agreed NumericalError naming the cell, the values, the step and the remedy.
    void check_gas_state(bool after_corrector);
    /// "lightest particle of each material: ID (material, mass, at position), ..." for the
    /// collision-time guards' messages. Collective (one MPI_Allreduce, one MPI_Bcast per
    /// material present): call it on every rank, on the failure path.
    std::string lightest_particles() const;
    /// A pressure solver failure's message with the step and the remedies as case keys.
    std::string pressure_failure(const std::string& what) const;
    /// The overlap guard's message (the rank holding the deepest contact).
    std::string overlap_message(double ratio, const std::string& at) const;

    // feeding and removal
    std::vector<particles::FeederState> m_feed_states; // one per feeder, same on every rank
    std::uint64_t m_next_id = 1;
    double m_feed_time = 0; // the state time of the positions the next list build sees
    std::vector<InsertHook> m_insert_hooks;
    std::vector<ExitEvent> m_exit_events;
    std::vector<std::string> m_exit_fields;
    std::vector<particles::FieldId<double>> m_exit_field_ids;
    std::int64_t m_exited_local = 0;
    bool m_ghosts_valid = false;                  // a ghost plan exists (lists were built)
    std::vector<std::uint32_t> m_exit_candidates; // see find_exit_candidates()
    /// A GhostMode::when_changed field (T_p, radius, mass) of an owned particle changed since
    /// the ghosts last received them: the next vote() sends them with the positions.
    bool m_ghost_fields_changed = false;

    // the budget: replicated counters (the same on every rank) and this rank's own
    struct BudgetCounters {
        double origin_step = 0, origin_time = 0;
        double initial_solid = 0, initial_tar = 0, initial_gas = 0;
        double initial_particle_enthalpy = 0, initial_gas_enthalpy = 0;
        double fed = 0, fed_enthalpy = 0;
        double exited_cellulose = 0, exited_active = 0, exited_char = 0, exited = 0;
        double exited_enthalpy = 0;
        double tar_out = 0, gas_out = 0, tar_cracked = 0, tar_received = 0, gas_received = 0;
        double cracking_heat = 0, gas_heat_in = 0;
    };
    struct BudgetRankCounters {
        double released_tar = 0, released_gas = 0, solid_loss = 0, char_formed = 0;
        double reaction_heat = 0, convection_heat = 0, conduction_heat = 0;
        double mass_loss_enthalpy = 0;
    };
    static const std::vector<std::pair<std::string, double BudgetCounters::*>>& budget_table();
    static const std::vector<std::pair<std::string, double BudgetRankCounters::*>>&
    budget_rank_table();
    bool m_budget_on = false;
    bool m_budget_origin_pending = false; // set_budget_origin() at the next step or budget
    BudgetCounters m_budget;
    BudgetRankCounters m_budget_rank;

    TaskTimers m_timers;
    std::vector<StepTask> m_tasks;
    int t_integrate = -1, t_guards = -1, t_output = -1;
};

} // namespace pyrobed::simulation
