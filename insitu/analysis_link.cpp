#include "insitu/analysis_link.hpp"

#include "base/error.hpp"
#include "insitu/wire.hpp"

namespace pyrobed::insitu {

bool AnalysisLink::due(KindId kind, std::int64_t step) const {
    switch (kind) {
    case KindId::particle_sample:
        return step >= 0 && step % m_config.sample_every == 0;
    case KindId::particle_snapshot:
        return m_config.vtk_every > 0 && step >= 0 && step % m_config.vtk_every == 0;
    case KindId::gas_sample:
        return m_samples_gas && step >= 0 && step % m_config.sample_every == 0;
    case KindId::status:
    case KindId::exit_event: // sparse: sent by a rank when it has rows
        return true;
    }
    return false;
}

// ---- in-line (K = 0) -------------------------------------------------------------------------

namespace {

const AnalysisConfig& validated(const AnalysisConfig& c) {
    validate(c);
    return c;
}

} // namespace

InlineAnalysis::InlineAnalysis(const Comms& comms, const AnalysisConfig& config,
                               AnalysisHooks hooks)
    : AnalysisLink(validated(config))
    , m_engine(config, comms.sim, 1, comms.sim_rank, comms.sim_size, std::move(hooks)) {}

void InlineAnalysis::send(const RecordBatch& b) {
    m_engine.consume(b);
}

std::vector<std::byte> InlineAnalysis::collect_state(std::int64_t) {
    return m_engine.gather_state();
}

void InlineAnalysis::restore_state(std::span<const std::byte> blob) {
    if (m_engine.is_root() && !blob.empty()) m_engine.restore(blob);
}

void InlineAnalysis::finish() {
    m_engine.finish();
}

// ---- remote (K > 0) --------------------------------------------------------------------------

RemoteAnalysis::RemoteAnalysis(const Comms& comms, const AnalysisConfig& config)
    : AnalysisLink(validated(config))
    , m_comms(comms)
    , m_sender(comms.inter, comms.sim_rank, comms.sim_size, comms.analysis_ranks,
               config.max_in_flight) {}

void RemoteAnalysis::send(const RecordBatch& b) {
    m_sender.send(b);
}

std::vector<std::byte> RemoteAnalysis::collect_state(std::int64_t step) {
    m_sender.send_control(MessageType::state_request, step);
    std::vector<std::byte> blob;
    if (m_comms.sim_rank == 0) {
        MPI_Status st;
        MPI_Probe(0, tag_reply, m_comms.inter, &st);
        int count = 0;
        MPI_Get_count(&st, MPI_BYTE, &count);
        blob.resize(static_cast<std::size_t>(count));
        MPI_Recv(blob.data(), count, MPI_BYTE, 0, tag_reply, m_comms.inter, MPI_STATUS_IGNORE);
    }
    // No simulation rank may send batches of later steps before the analysis ranks have taken
    // the state (they would be counted in it).
    MPI_Barrier(m_comms.sim);
    return blob;
}

void RemoteAnalysis::restore_state(std::span<const std::byte> blob) {
    if (m_comms.sim_rank == 0 && !blob.empty())
        m_sender.send_to(0, encode_control(MessageType::restore, 0, 0, blob));
}

void RemoteAnalysis::finish() {
    if (m_finished) return;
    m_finished = true;
    m_sender.send_control(MessageType::finish, 0);
    m_sender.drain();
}

std::unique_ptr<AnalysisLink> make_analysis_link(const Comms& comms, const AnalysisConfig& config,
                                                 AnalysisHooks hooks) {
    PYROBED_VERIFY(comms.is_simulation(), "make_analysis_link on a non-simulation rank");
    if (comms.analysis_ranks == 0)
        return std::make_unique<InlineAnalysis>(comms, config, std::move(hooks));
    return std::make_unique<RemoteAnalysis>(comms, config);
}

} // namespace pyrobed::insitu
