#include "insitu/analysis_server.hpp"

#include <map>

#include "base/error.hpp"
#include "insitu/record_sender.hpp"
#include "insitu/wire.hpp"

namespace pyrobed::insitu {

namespace {

int checked_sources(const Comms& comms, const AnalysisConfig& config) {
    validate(config);
    PYROBED_VERIFY(comms.analysis != MPI_COMM_NULL && comms.inter != MPI_COMM_NULL,
                   "AnalysisServer on a rank that is not an analysis rank");
    int n_sim = 0;
    MPI_Comm_remote_size(comms.inter, &n_sim);
    return static_cast<int>(
        analysis_sources(comm_rank(comms.analysis), n_sim, comm_size(comms.analysis)).size());
}

} // namespace

AnalysisServer::AnalysisServer(const Comms& comms, const AnalysisConfig& config,
                               AnalysisHooks hooks)
    : m_comms(comms)
    , m_rank(comm_rank(comms.analysis))
    , m_sources(checked_sources(comms, config))
    , m_engine(config, comms.analysis, m_sources, m_rank, comm_size(comms.analysis),
               std::move(hooks)) {}

void AnalysisServer::run() {
    const double t_run = MPI_Wtime();
    int finished = 0;
    std::map<std::int64_t, int> requests; // state-request step -> sources that asked
    std::vector<std::byte> buf;
    while (finished < m_sources) {
        MPI_Status st;
        MPI_Probe(MPI_ANY_SOURCE, tag_records, m_comms.inter, &st);
        int count = 0;
        MPI_Get_count(&st, MPI_BYTE, &count);
        buf.resize(static_cast<std::size_t>(count));
        MPI_Recv(buf.data(), count, MPI_BYTE, st.MPI_SOURCE, tag_records, m_comms.inter,
                 MPI_STATUS_IGNORE);
        const double t0 = MPI_Wtime();
        ++m_stats.messages;
        m_stats.bytes += count;
        const MessageHeader h = decode_header(buf);
        switch (h.type) {
        case MessageType::batch:
            ++m_stats.batches;
            m_engine.consume(decode_batch(buf));
            break;
        case MessageType::state_request:
            // Every source has sent everything up to h.step before its request, and sends nothing
            // more until the blob is delivered (collect_state waits on the simulation side).
            if (++requests[h.step] == m_sources) {
                requests.erase(h.step);
                std::vector<std::byte> blob = m_engine.gather_state();
                if (m_engine.is_root())
                    MPI_Send(blob.data(), static_cast<int>(blob.size()), MPI_BYTE, 0, tag_reply,
                             m_comms.inter);
            }
            break;
        case MessageType::restore:
            m_engine.restore(message_payload(buf));
            break;
        case MessageType::finish:
            ++finished;
            break;
        default:
            throw InputError("in-situ message of unknown type");
        }
        m_stats.busy_seconds += MPI_Wtime() - t0;
    }
    const double t0 = MPI_Wtime();
    m_engine.finish();
    m_stats.busy_seconds += MPI_Wtime() - t0;
    m_stats.run_seconds = MPI_Wtime() - t_run;
}

} // namespace pyrobed::insitu
