#pragma once
// AnalysisServer: the loop of an analysis rank. run() receives messages from its sources
// (MPI_Probe with MPI_ANY_SOURCE, MPI_Get_count, MPI_Recv; blocking, so idle ranks yield) and
// feeds the batches to its AnalysisEngine until every source has sent `finish`; then it closes
// the partial window, writes the final results (analysis rank 0) and returns.
#include <cstdint>

#include "base/mpi_env.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"

namespace pyrobed::insitu {

struct ServerStats {
    std::int64_t messages = 0, batches = 0, bytes = 0;
    double busy_seconds = 0.0; // decoding and analysing (not waiting for messages)
    double run_seconds = 0.0;  // the whole of run()
};

class AnalysisServer {
public:
    /// Call on analysis ranks only (comms.analysis valid). Validates the config.
    AnalysisServer(const Comms& comms, const AnalysisConfig& config, AnalysisHooks hooks = {});
    void run();
    const AnalysisEngine& engine() const { return m_engine; }
    const ServerStats& stats() const { return m_stats; }

private:
    Comms m_comms;
    int m_rank, m_sources;
    AnalysisEngine m_engine;
    ServerStats m_stats;
};

} // namespace pyrobed::insitu
