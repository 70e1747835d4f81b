#pragma once
// AnalysisLink: what the simulation sees of in-situ analysis, the same whether the tasks run on
// K > 0 analysis ranks (RemoteAnalysis: batches go over the intercommunicator to an
// AnalysisServer) or in-line on the simulation ranks (InlineAnalysis, K = 0).
//
// Use on every simulation rank (sim_rank = rank in the simulation communicator):
//
//     auto link = make_analysis_link(comms, config, hooks);   // collective over sim ranks
//     if (resuming) link->restore_state(blob);                // collective; blob on sim rank 0
//     for each step s (after the step):
//         if (link->due(KindId::particle_sample, s))   link->send(sample batch, maybe empty);
//         if (link->due(KindId::gas_sample, s))        link->send(gas cells, maybe empty);
//         if (link->due(KindId::particle_snapshot, s)) link->send(snapshot batch, maybe empty);
//         if (sim_rank == 0 && want a status row)      link->send(status batch, one row);
//         if (checkpoint at s) blob = link->collect_state(s);  // collective; blob on sim rank 0
//     link->finish();                                          // collective
//
// Every simulation rank sends the due every-rank kinds at every due step, in the same order.
// With K = 0, send() of the batch that completes a window and collect_state() / finish() are
// collective over the simulation ranks; with K > 0 only collect_state() and finish() are.
// On analysis ranks: AnalysisServer(comms, config, hooks).run() (analysis_server.hpp).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "base/mpi_env.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"
#include "insitu/record.hpp"
#include "insitu/record_sender.hpp"

namespace pyrobed::insitu {

class AnalysisLink {
public:
    explicit AnalysisLink(const AnalysisConfig& config)
        : m_config(config)
        , m_samples_gas(samples_gas(config)) {}
    virtual ~AnalysisLink() = default;
    AnalysisLink(const AnalysisLink&) = delete;
    AnalysisLink& operator=(const AnalysisLink&) = delete;

    /// Whether every simulation rank is to send a batch of `kind` after step `step`
    /// (particle_sample every sample_every steps, gas_sample too when a gas task runs,
    /// particle_snapshot every vtk_every steps; status: always true, simulation rank 0 chooses
    /// its cadence).
    bool due(KindId kind, std::int64_t step) const;

    /// Hands over one batch (this rank's rows; source = simulation rank).
    virtual void send(const RecordBatch& b) = 0;
    /// Collective over the simulation ranks: all batches sent so far are processed, every
    /// accumulator and the history are reduced to one blob, returned on simulation rank 0
    /// (empty elsewhere). Does not change the analysis state.
    virtual std::vector<std::byte> collect_state(std::int64_t step) = 0;
    /// Collective, before the first send(): continue from a blob of collect_state() (given on
    /// simulation rank 0; ignored elsewhere; an empty blob restores nothing). The blob does not
    /// depend on P or K.
    virtual void restore_state(std::span<const std::byte> blob) = 0;
    /// Collective: the last call. Closes the partial window and writes the final results.
    virtual void finish() = 0;
    /// Transport counters of this rank (zeros in-line).
    virtual SendStats stats() const = 0;
    /// The engine when the tasks run on this rank (in-line), else nullptr.
    virtual const AnalysisEngine* engine() const { return nullptr; }

    const AnalysisConfig& config() const { return m_config; }

protected:
    AnalysisConfig m_config;
    bool m_samples_gas = false;
};

/// K = 0: the tasks run here; their partial accumulators reduce over the simulation ranks.
class InlineAnalysis final : public AnalysisLink {
public:
    InlineAnalysis(const Comms& comms, const AnalysisConfig& config, AnalysisHooks hooks);
    void send(const RecordBatch& b) override;
    std::vector<std::byte> collect_state(std::int64_t step) override;
    void restore_state(std::span<const std::byte> blob) override;
    void finish() override;
    SendStats stats() const override { return {}; }
    const AnalysisEngine* engine() const override { return &m_engine; }

private:
    AnalysisEngine m_engine;
};

/// K > 0: batches go to the analysis ranks.
class RemoteAnalysis final : public AnalysisLink {
public:
    RemoteAnalysis(const Comms& comms, const AnalysisConfig& config);
    void send(const RecordBatch& b) override;
    std::vector<std::byte> collect_state(std::int64_t step) override;
    void restore_state(std::span<const std::byte> blob) override;
    void finish() override;
    SendStats stats() const override { return m_sender.stats(); }

private:
    Comms m_comms;
    RecordSender m_sender;
    bool m_finished = false;
};

/// InlineAnalysis when comms.analysis_ranks == 0, else RemoteAnalysis (hooks then belong to
/// the AnalysisServer). Validates the config. Call on simulation ranks only.
std::unique_ptr<AnalysisLink> make_analysis_link(const Comms& comms, const AnalysisConfig& config,
                                                 AnalysisHooks hooks = {});

} // namespace pyrobed::insitu
