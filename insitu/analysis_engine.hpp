#pragma once
// AnalysisEngine: the analysis state of one rank and the rules that make it deterministic. It
// consumes record batches (from the transport, or directly when K = 0), accumulates the windowed
// tasks exactly, and at window close reduces the partial accumulators of all ranks of `comm` to
// its rank 0 (the root), which keeps the history of closed windows and rewrites the result files.
//
// Collective calls (over `comm`, in the same order on every rank): consume() of the batch that
// completes a window, gather_state(), finish(). Every rank of `comm` sees the same sequence of
// completed sample steps because every source delivers every sample step, in order.
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "insitu/analysis_config.hpp"
#include "insitu/record.hpp"
#include "insitu/result_file.hpp"
#include "insitu/window.hpp"
#include "insitu/window_tasks.hpp"

namespace pyrobed::insitu {

/// A sorted VTK piece: step, time, piece index, number of pieces, rows sorted by id.
using SnapshotSink = std::function<void(std::int64_t step, double time, int piece, int n_pieces,
                                        const RecordBatch& particles)>;
/// On the root: every status row (kind status) and a summary of every windowed task.
using StatusHook =
    std::function<void(const RecordBatch& status, const std::vector<TaskSummary>& tasks)>;
/// Every batch an engine consumes (diagnostics and tests).
using BatchObserver = std::function<void(const RecordBatch&)>;

struct AnalysisHooks {
    SnapshotSink snapshot;
    StatusHook status;
    BatchObserver on_batch;
};

class AnalysisEngine {
public:
    /// n_sources: batches expected per due step on this rank; piece / n_pieces: this rank's VTK
    /// piece. The config must be valid (validate()).
    AnalysisEngine(const AnalysisConfig& config, MPI_Comm comm, int n_sources, int piece,
                   int n_pieces, AnalysisHooks hooks);

    void consume(const RecordBatch& b);
    /// Collective: the blob (history + merged partial windows) on the root, empty elsewhere.
    std::vector<std::byte> gather_state();
    /// On the root only, before or between consume() calls: adds a blob's state (exact, so the
    /// order relative to batches already consumed does not matter). InputError if the blob
    /// was made with a different analysis configuration.
    void restore(std::span<const std::byte> blob);
    /// Collective: closes the pending (partial) windows and writes the final files.
    void finish();

    bool is_root() const { return m_rank == 0; }
    const AnalysisConfig& config() const { return m_config; }
    /// Closed windows (root).
    const std::vector<Window>& history() const { return m_history; }
    /// The result file's content from the history (root).
    ResultFile result_file() const;
    std::vector<TaskSummary> summaries() const;

private:
    Window empty_window(std::int64_t index) const;
    Window& pending(std::int64_t index);
    /// Merges accumulators the way each task defines (sums; min/max where a task keeps them).
    Window::AccumulatorMerge task_merge() const;
    void consume_sample(const RecordBatch& b);
    void consume_snapshot(const RecordBatch& b);
    /// A sparse exit_event batch: into the window of the next sample step, no delivery count.
    void consume_exits(const RecordBatch& b);
    void close_window(std::int64_t index);
    void write_files() const;
    /// Collective: every rank's windows, merged by index on the root.
    std::map<std::int64_t, Window> reduce(std::span<const Window> local);

    AnalysisConfig m_config;
    MPI_Comm m_comm;
    int m_rank;
    int m_sources, m_piece, m_pieces;
    AnalysisHooks m_hooks;
    std::vector<std::unique_ptr<WindowTask>> m_tasks;
    int m_kinds_per_sample = 1; // particle_sample, and gas_sample when a gas task runs
    std::map<std::int64_t, Window> m_pending;
    std::map<std::int64_t, int> m_deliveries; // sample step -> batches received
    std::int64_t m_closed_below = std::numeric_limits<std::int64_t>::min(); // first open window
    std::map<std::int64_t, std::vector<RecordBatch>> m_snapshots;
    std::vector<Window> m_history;
};

} // namespace pyrobed::insitu
