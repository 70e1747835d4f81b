#include "insitu/analysis_engine.hpp"

#include <filesystem>
#include <limits>

#include "base/error.hpp"
#include "base/mpi_env.hpp"

namespace pyrobed::insitu {

namespace {

constexpr std::uint64_t state_magic = 0x5059495354415445ull; // "PYISTATE"
constexpr std::uint32_t state_version = 1;
constexpr std::int64_t result_format_version = 1;

/// Gathers byte buffers of every rank of comm on rank 0 (empty elsewhere).
std::vector<std::vector<std::byte>> gather_bytes(MPI_Comm comm,
                                                 const std::vector<std::byte>& mine) {
    const int size = comm_size(comm), rank = comm_rank(comm);
    PYROBED_VERIFY(mine.size() < static_cast<std::size_t>(std::numeric_limits<int>::max()),
                   "in-situ partial accumulators exceed 2 GiB");
    int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size)), displs(counts.size());
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
    std::vector<std::byte> all;
    if (rank == 0) {
        long total = 0;
        for (std::size_t i = 0; i < counts.size(); ++i) {
            displs[i] = static_cast<int>(total);
            total += counts[i];
        }
        PYROBED_VERIFY(total < std::numeric_limits<int>::max(), "in-situ reduction exceeds 2 GiB");
        all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0,
                comm);
    std::vector<std::vector<std::byte>> out;
    if (rank == 0)
        for (std::size_t i = 0; i < counts.size(); ++i)
            out.emplace_back(all.begin() + displs[i], all.begin() + displs[i] + counts[i]);
    return out;
}

} // namespace

AnalysisEngine::AnalysisEngine(const AnalysisConfig& config, MPI_Comm comm, int n_sources,
                               int piece, int n_pieces, AnalysisHooks hooks)
    : m_config(config)
    , m_comm(comm)
    , m_rank(comm_rank(comm))
    , m_sources(n_sources)
    , m_piece(piece)
    , m_pieces(n_pieces)
    , m_hooks(std::move(hooks))
    , m_tasks(make_window_tasks(config)) {
    PYROBED_VERIFY(n_sources >= 1, "an analysis engine needs at least one source");
    // a sample step is complete when every source delivered every sampled kind
    m_kinds_per_sample = samples_gas(config) ? 2 : 1;
}

Window AnalysisEngine::empty_window(std::int64_t index) const {
    Window w;
    w.index = index;
    w.step_begin = index * m_config.window_steps;
    w.step_end = w.step_begin + m_config.window_steps;
    for (const auto& t : m_tasks) w.acc.emplace_back(t->accumulator_size(), Exact{0});
    return w;
}

Window::AccumulatorMerge AnalysisEngine::task_merge() const {
    return [this](std::size_t t, std::span<Exact> into, std::span<const Exact> from) {
        m_tasks[t]->merge(into, from);
    };
}

Window& AnalysisEngine::pending(std::int64_t index) {
    auto it = m_pending.find(index);
    if (it == m_pending.end()) it = m_pending.emplace(index, empty_window(index)).first;
    return it->second;
}

void AnalysisEngine::consume(const RecordBatch& b) {
    if (m_hooks.on_batch) m_hooks.on_batch(b);
    switch (b.kind_id()) {
    case KindId::particle_sample:
    case KindId::gas_sample:
        consume_sample(b);
        break;
    case KindId::particle_snapshot:
        consume_snapshot(b);
        break;
    case KindId::status:
        if (is_root() && m_hooks.status) m_hooks.status(b, summaries());
        break;
    case KindId::exit_event:
        consume_exits(b);
        break;
    }
}

void AnalysisEngine::consume_sample(const RecordBatch& b) {
    const std::int64_t step = b.step();
    PYROBED_VERIFY(step >= 0 && step % m_config.sample_every == 0,
                   b.kind().name << " batch at step " << step << ", which is not a multiple of "
                                 << "sample_every = " << m_config.sample_every);
    const std::int64_t index = step / m_config.window_steps;
    PYROBED_VERIFY(index >= m_closed_below, b.kind().name << " batch at step " << step
                                                          << " arrived after its window closed");
    Window& w = pending(index);
    const std::int64_t slot = (step - w.step_begin) / m_config.sample_every;
    for (std::size_t t = 0; t < m_tasks.size(); ++t)
        if (m_tasks[t]->consumes() == b.kind_id()) m_tasks[t]->accumulate(b, slot, w.acc[t]);
    if (++m_deliveries[step] < m_sources * m_kinds_per_sample) return;
    m_deliveries.erase(step);
    w.samples.emplace(step, b.time());
    if (step == w.step_end - m_config.sample_every) close_window(index);
}

void AnalysisEngine::consume_exits(const RecordBatch& b) {
    // a source sends the events of step s before its particle_sample of the next sample step
    // s' >= s, which the window of s' waits for: the events always reach an open window
    const std::int64_t every = m_config.sample_every;
    const std::int64_t sample = (b.step() + every - 1) / every * every;
    const std::int64_t index = sample / m_config.window_steps;
    PYROBED_VERIFY(b.step() >= 0 && index >= m_closed_below,
                   "exit_event batch at step " << b.step() << " arrived after its window closed");
    Window& w = pending(index);
    const std::int64_t slot = (sample - w.step_begin) / every;
    for (std::size_t t = 0; t < m_tasks.size(); ++t)
        if (m_tasks[t]->consumes() == b.kind_id()) m_tasks[t]->accumulate(b, slot, w.acc[t]);
}

void AnalysisEngine::consume_snapshot(const RecordBatch& b) {
    auto& parts = m_snapshots[b.step()];
    parts.push_back(b);
    if (static_cast<int>(parts.size()) < m_sources) return;
    const RecordBatch merged = merge_sorted_by_id(parts, snapshot_field::id, m_piece);
    m_snapshots.erase(b.step());
    if (m_hooks.snapshot) m_hooks.snapshot(merged.step(), merged.time(), m_piece, m_pieces, merged);
}

std::map<std::int64_t, Window> AnalysisEngine::reduce(std::span<const Window> local) {
    const auto parts = gather_bytes(m_comm, pack_windows(local));
    std::map<std::int64_t, Window> merged;
    for (const auto& bytes : parts)
        for (Window& w : unpack_windows(bytes, "in-situ partial accumulators")) {
            auto it = merged.find(w.index);
            if (it == merged.end())
                merged.emplace(w.index, std::move(w));
            else
                it->second.merge(w, task_merge());
        }
    return merged;
}

void AnalysisEngine::close_window(std::int64_t index) {
    std::vector<Window> local;
    if (auto it = m_pending.find(index); it != m_pending.end()) {
        local.push_back(std::move(it->second));
        m_pending.erase(it);
    }
    auto merged = reduce(local);
    m_closed_below = index + 1;
    if (!is_root()) return;
    Window w = merged.count(index) ? std::move(merged.at(index)) : empty_window(index);
    w.complete = true;
    m_history.push_back(std::move(w));
    write_files();
}

std::vector<std::byte> AnalysisEngine::gather_state() {
    std::vector<Window> local;
    for (const auto& [index, w] : m_pending) local.push_back(w);
    auto merged = reduce(local);
    if (!is_root()) return {};
    ByteWriter out;
    out.put<std::uint64_t>(state_magic);
    out.put<std::uint32_t>(state_version);
    out.put_string(fingerprint(m_config));
    out.put_bytes(pack_windows(m_history));
    std::vector<Window> open;
    for (auto& [index, w] : merged) open.push_back(std::move(w));
    out.put_bytes(pack_windows(open));
    return out.take();
}

void AnalysisEngine::restore(std::span<const std::byte> blob) {
    PYROBED_VERIFY(is_root(), "analysis state is restored on the root only");
    ByteReader in(blob, "analysis state");
    if (in.get<std::uint64_t>() != state_magic)
        throw InputError("analysis state: not an in-situ analysis state (bad magic number)");
    const auto version = in.get<std::uint32_t>();
    if (version != state_version)
        throw InputError("analysis state: format version " + std::to_string(version) +
                         ", this build reads version " + std::to_string(state_version));
    const std::string saved = in.get_string();
    if (saved != fingerprint(m_config))
        throw InputError("analysis state was written with another analysis configuration:\n"
                         "  saved:   " +
                         saved + "\n  current: " + fingerprint(m_config) +
                         "\n(these keys cannot change on resume; 'pyrobed resume RUN "
                         "--restart-analysis' starts the analysis afresh at the resume step)");
    const auto history = in.get_vector<std::byte>();
    const auto open = in.get_vector<std::byte>();
    if (!in.done()) throw InputError("analysis state: trailing bytes");
    PYROBED_VERIFY(m_history.empty(), "analysis state restored twice");
    auto windows = unpack_windows(history, "analysis state history");
    auto pending_windows = unpack_windows(open, "analysis state windows");
    // a task whose accumulator grew between builds (e.g. material_height_profile's drag sums)
    // cannot read an older build's windows: refuse them by name instead of reading past them
    for (const auto* list : {&windows, &pending_windows})
        for (const Window& w : *list) {
            PYROBED_VERIFY(w.acc.size() == m_tasks.size(), "analysis state: task count mismatch");
            for (std::size_t t = 0; t < m_tasks.size(); ++t)
                if (w.acc[t].size() != m_tasks[t]->accumulator_size())
                    throw InputError(
                        "analysis state: task '" + m_tasks[t]->name() + "' has " +
                        std::to_string(w.acc[t].size()) + " accumulator values in window " +
                        std::to_string(w.index) + ", this build's has " +
                        std::to_string(m_tasks[t]->accumulator_size()) +
                        " (a checkpoint of another pyrobed version; 'pyrobed resume RUN "
                        "--restart-analysis' starts the analysis afresh at the resume step)");
        }
    m_history = std::move(windows);
    for (const Window& w : pending_windows) pending(w.index).merge(w, task_merge());
    if (!m_history.empty()) m_closed_below = m_history.back().index + 1;
}

void AnalysisEngine::finish() {
    std::vector<Window> local;
    for (auto& [index, w] : m_pending) local.push_back(std::move(w));
    m_pending.clear();
    auto merged = reduce(local);
    if (!is_root()) return;
    for (auto& [index, w] : merged) {
        w.complete = false;
        m_history.push_back(std::move(w));
    }
    write_files();
}

ResultFile AnalysisEngine::result_file() const {
    ResultFile f;
    f.attributes = {{"format", std::string("pyrobed in-situ analysis results")},
                    {"format_version", result_format_version},
                    {"sample_every", m_config.sample_every},
                    {"window_steps", m_config.window_steps},
                    {"configuration", fingerprint(m_config)}};
    for (std::size_t t = 0; t < m_tasks.size(); ++t)
        f.groups.push_back(m_tasks[t]->results(m_history, t));
    return f;
}

std::vector<TaskSummary> AnalysisEngine::summaries() const {
    std::vector<TaskSummary> s;
    for (std::size_t t = 0; t < m_tasks.size(); ++t) s.push_back(m_tasks[t]->summary(m_history, t));
    return s;
}

void AnalysisEngine::write_files() const {
    if (m_config.output_dir.empty()) return;
    const std::filesystem::path dir(m_config.output_dir);
    std::filesystem::create_directories(dir);
    write_result_file((dir / "analysis.h5").string(), result_file());
    for (std::size_t t = 0; t < m_tasks.size(); ++t)
        write_text_file((dir / (m_tasks[t]->name() + ".csv")).string(),
                        m_tasks[t]->csv(m_history, t));
}

} // namespace pyrobed::insitu
