#include "service/simulation_state.hpp"

#include "base/error.hpp"
#include "base/log.hpp"

#include <algorithm>

#include <type_traits>
#include <variant>

namespace pyrobed::service {

namespace {

using checkpoint::Reader;
using checkpoint::Writer;

template <class T> std::span<const T> first_n(const std::vector<T>& v, std::size_t n) {
    return std::span<const T>(v.data(), n);
}
std::span<const double> as_doubles(const std::vector<Vec3>& v, std::size_t n) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    return std::span<const double>(reinterpret_cast<const double*>(v.data()), 3 * n);
}

/// The stored element type of a particle field ("f64" also for Vec3, stored as 3 components).
template <class T> const char* element_type() {
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Vec3>)
        return "f64";
    else if constexpr (std::is_same_v<T, std::int32_t>)
        return "i32";
    else
        return "u64";
}

/// Feeding and removal (docs/feeding.md): the next particle id, the exit count and the state of
/// every feeder (inserted, head_attempts, next_try_step per feeder, replicated).
void save_feeding(const simulation::ResumeState& st, Writer& w) {
    w.attribute("simulation", "next_id", static_cast<std::int64_t>(st.next_id));
    w.attribute("simulation", "exited", st.exited);
    const auto& feeders = st.feeders ? *st.feeders : std::vector<particles::FeederState>{};
    w.attribute("simulation", "feeders", static_cast<std::int64_t>(feeders.size()));
    if (feeders.empty()) return;
    std::vector<std::int64_t> state;
    for (const auto& f : feeders)
        state.insert(state.end(), {f.inserted, f.head_attempts, f.next_try_step});
    w.write_replicated<std::int64_t>("feeders/state", state);
}

/// The feeding state of a checkpoint; checkpoints from before feeding have none (next_id 0:
/// the global max id + 1, no feeder state, no exits).
void load_feeding(Reader& r, simulation::ResumeState& st) {
    if (!r.has_attribute("simulation", "next_id")) return;
    st.next_id = static_cast<std::uint64_t>(r.attribute_int64("simulation", "next_id"));
    st.exited = r.attribute_int64("simulation", "exited");
    const auto n = static_cast<std::size_t>(r.attribute_int64("simulation", "feeders"));
    st.feeders.emplace(n);
    if (n == 0) return;
    const auto v = r.read_replicated<std::int64_t>("feeders/state");
    if (v.size() != 3 * n)
        throw checkpoint::CheckpointError(r.path() + ": feeders/state holds " +
                                          std::to_string(v.size()) + " values, expected 3 x " +
                                          std::to_string(n) + " feeders");
    for (std::size_t k = 0; k < n; ++k) (*st.feeders)[k] = {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
}

/// The budget's counters (docs/chemistry.md, "Budget"): the replicated ones, and one row per
/// writer rank of the rank-local ones (its own reaction steps' sums).
void save_budget(const simulation::ResumeState& st, Writer& w) {
    if (!st.budget) return;
    w.write_replicated<double>("budget/counters", *st.budget);
    w.write_global<double>("budget/rank_counters", st.budget_rank,
                           static_cast<int>(st.budget_rank.size()));
}

/// Checkpoints without the budget (written before it): st.budget stays empty and the budget
/// restarts at the resume. Rank-local counters: each rank its own row on the writer's rank
/// count, else rank 0 the column sums over the rows (the totals continue to round-off).
void load_budget(Reader& r, const LoadContext& ctx, simulation::ResumeState& st) {
    if (!r.exists("budget/counters")) return;
    st.budget = r.read_replicated<double>("budget/counters");
    const std::size_t cols = simulation::Simulation::budget_rank_counter_names().size();
    const std::uint64_t rows = r.global_rows("budget/rank_counters");
    if (ctx.same_layout()) {
        st.budget_rank = r.read_rows<double>("budget/rank_counters",
                                             static_cast<std::uint64_t>(ctx.sim_rank), 1);
    } else {
        const auto all =
            r.read_rows<double>("budget/rank_counters", 0, ctx.sim_rank == 0 ? rows : 0);
        st.budget_rank.assign(cols, 0.0);
        for (std::size_t k = 0; k < all.size(); ++k) st.budget_rank[k % cols] += all[k];
    }
    if (st.budget_rank.size() != cols)
        throw checkpoint::CheckpointError(r.path() + ": budget/rank_counters holds " +
                                          std::to_string(st.budget_rank.size()) +
                                          " values per rank, expected " + std::to_string(cols));
}

void save(simulation::Simulation& sim, Writer& w) {
    const auto& p = sim.particles();
    const std::size_t n = p.n_owned();
    const simulation::ResumeState st = sim.resume_state();

    w.attribute("/", "step", st.step);
    w.attribute("/", "time", st.time);
    w.attribute("/", "particles_total", sim.global_particles());
    const std::int64_t counts[1] = {static_cast<std::int64_t>(n)};
    w.write_global<std::int64_t>("particles/rank_rows", counts);
    for (const auto& f : p.fields()) {
        if (!f.info.checkpointed) continue;
        const std::string name = "particles/" + f.info.name;
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                if constexpr (std::is_same_v<T, Vec3>)
                    w.write_global<double>(name, as_doubles(*vec, n), 3);
                else
                    w.write_global<T>(name, first_n(*vec, n));
                w.attribute(name, "unit", f.info.unit);
                // for export-vtk: which fields go to VTK, and how to read them without the
                // registry of the scene that wrote them
                w.attribute(name, "exported", std::int64_t{f.info.exported ? 1 : 0});
                w.attribute(name, "element_type", element_type<T>());
            },
            f.data);
    }

    std::vector<std::uint64_t> ids(2 * st.history.size());
    std::vector<double> xi(3 * st.history.size());
    for (std::size_t k = 0; k < st.history.size(); ++k) {
        ids[2 * k] = st.history[k].a;
        ids[2 * k + 1] = st.history[k].b;
        for (int d = 0; d < 3; ++d) xi[3 * k + static_cast<std::size_t>(d)] = st.history[k].xi[d];
    }
    const std::int64_t hcounts[1] = {static_cast<std::int64_t>(st.history.size())};
    w.write_global<std::int64_t>("contact/rank_rows", hcounts);
    w.write_global<std::uint64_t>("contact/pair_ids", ids, 2);
    w.write_global<double>("contact/xi", xi, 3);
    w.attribute("contact/xi", "unit", "m");

    w.attribute("simulation", "step", st.step);
    w.attribute("simulation", "time", st.time);
    w.attribute("simulation", "rebuilds", st.rebuilds);
    w.attribute("simulation", "overlap_warned", st.overlap_warned);
    w.attribute("decomposition", "imbalance", st.imbalance);
    if (st.bins) {
        const std::vector<std::int32_t> bins(st.bins->begin(), st.bins->end());
        w.write_replicated<std::int32_t>("decomposition/bins", bins);
    }
    save_feeding(st, w);
    save_budget(st, w);
    if (st.cuts)
        for (int d = 0; d < 3; ++d) {
            const auto& cb = st.cuts->cut_bins[static_cast<std::size_t>(d)];
            w.write_replicated<std::int32_t>(std::string("decomposition/cut_bins_") + "xyz"[d], cb);
        }
}

/// Rows of a per-rank dataset written with one count per writer rank in `rank_rows`: this
/// rank's own rows for the same layout, else an even share (or everything with `all`).
checkpoint::RowRange my_rows(Reader& r, const std::string& group, const LoadContext& ctx,
                             bool all) {
    const auto counts = r.read_replicated<std::int64_t>(group + "/rank_rows");
    std::uint64_t total = 0;
    for (auto c : counts) total += static_cast<std::uint64_t>(c);
    if (all) return {0, total};
    if (ctx.same_layout()) {
        std::uint64_t first = 0;
        for (int k = 0; k < ctx.sim_rank; ++k)
            first += static_cast<std::uint64_t>(counts[static_cast<std::size_t>(k)]);
        return {first, static_cast<std::uint64_t>(counts[static_cast<std::size_t>(ctx.sim_rank)])};
    }
    return checkpoint::even_share(total, ctx.sim_rank, ctx.sim_size);
}

void load(simulation::Simulation& sim, Reader& r, const LoadContext& ctx) {
    auto& p = sim.particles();
    const auto rows = my_rows(r, "particles", ctx, false);
    const std::size_t n = rows.count;
    p.resize(n);
    p.set_owned(n);
    std::vector<std::string> defaulted;
    for (const auto& f : p.fields()) {
        if (!f.info.checkpointed) continue;
        const std::string name = "particles/" + f.info.name;
        if (!r.exists(name)) {
            // a checkpoint written before the field existed (or by a scene without its module)
            if (!f.info.restart_default)
                throw checkpoint::CheckpointError(
                    r.path() + ": has no particle field '" + f.info.name + "' (" + f.info.unit +
                    ", declared by " + f.info.owner +
                    "), which this scene needs and which has no meaningful default: the "
                    "checkpoint was written by an older pyrobed or by a scene without " +
                    f.info.owner + "; start a new run (pyrobed run) for this scene");
            const double d = *f.info.restart_default;
            std::visit(
                [&](auto* vec) {
                    using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                    if constexpr (std::is_same_v<T, Vec3>)
                        std::fill(vec->begin(), vec->begin() + static_cast<std::ptrdiff_t>(n),
                                  Vec3{d, d, d});
                    else
                        std::fill(vec->begin(), vec->begin() + static_cast<std::ptrdiff_t>(n),
                                  static_cast<T>(d));
                },
                f.data);
            defaulted.push_back(f.info.name);
            continue;
        }
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                if constexpr (std::is_same_v<T, Vec3>) {
                    const auto v = r.read_rows<double>(name, rows.first, rows.count);
                    for (std::size_t i = 0; i < n; ++i)
                        (*vec)[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
                } else {
                    const auto v = r.read_rows<T>(name, rows.first, rows.count);
                    std::copy(v.begin(), v.end(), vec->begin());
                }
            },
            f.data);
    }
    if (!defaulted.empty() && ctx.sim_rank == 0) {
        std::string names;
        for (const auto& d : defaulted) names += (names.empty() ? "" : ", ") + d;
        log::info("resume: " + r.path() + " predates the particle field(s) " + names +
                  ": each starts at its declared default");
    }
    p.derive(0, n);

    simulation::ResumeState st;
    st.step = r.attribute_int64("simulation", "step");
    st.time = r.attribute_double("simulation", "time");
    st.rebuilds = r.attribute_int64("simulation", "rebuilds");
    st.overlap_warned = r.attribute_double("simulation", "overlap_warned");
    st.imbalance = r.attribute_double("decomposition", "imbalance");
    load_feeding(r, st);
    load_budget(r, ctx, st);
    // another layout: every rank takes the whole history (each keeps what its lists need)
    const auto hrows = my_rows(r, "contact", ctx, !ctx.same_layout());
    const auto ids = r.read_rows<std::uint64_t>("contact/pair_ids", hrows.first, hrows.count);
    const auto xi = r.read_rows<double>("contact/xi", hrows.first, hrows.count);
    st.history.resize(hrows.count);
    for (std::size_t k = 0; k < hrows.count; ++k)
        st.history[k] = {ids[2 * k], ids[2 * k + 1], {xi[3 * k], xi[3 * k + 1], xi[3 * k + 2]}};
    if (ctx.same_layout()) {
        decomposition::BalancedCuts cuts;
        if (r.exists("decomposition/cut_bins_x"))
            for (int d = 0; d < 3; ++d) {
                const auto cb = r.read_replicated<std::int32_t>(
                    std::string("decomposition/cut_bins_") + "xyz"[d]);
                cuts.cut_bins[static_cast<std::size_t>(d)].assign(cb.begin(), cb.end());
                cuts.dims[static_cast<std::size_t>(d)] = static_cast<int>(cb.size()) - 1;
            }
        cuts.imbalance = st.imbalance;
        st.cuts = cuts;
        if (r.exists("decomposition/bins")) {
            const auto b = r.read_replicated<std::int32_t>("decomposition/bins");
            if (b.size() == 3) st.bins = std::array<int, 3>{b[0], b[1], b[2]};
        }
    }
    sim.resume(st);
}

} // namespace

StateSection simulation_section(simulation::Simulation& sim, MPI_Comm) {
    return {"simulation", [&sim](Writer& w) { save(sim, w); },
            [&sim](Reader& r, const LoadContext& ctx) { load(sim, r, ctx); }};
}

} // namespace pyrobed::service
