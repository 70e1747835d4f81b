#pragma once
// RecordSender: the simulation side of the transport on one simulation rank. Simulation rank r
// sends its batches to analysis rank r % K over the intercommunicator with MPI_Isend, keeping at
// most max_in_flight sends outstanding; when that many are pending, send() waits for the oldest
// (back-pressure policy "block": nothing is ever dropped) and counts the wait.
//
// Shadow targets: when K > number of simulation ranks S, analysis rank a >= S has no data
// source; simulation rank a % S sends it a header-only (empty) copy of each every-rank batch and
// every control message, so that every analysis rank sees the same sequence of steps.
#include <mpi.h>

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "insitu/record.hpp"
#include "insitu/wire.hpp"

namespace pyrobed::insitu {

struct SendStats {
    std::int64_t batches = 0;  // batches sent (shadow copies not counted)
    std::int64_t messages = 0; // MPI messages posted (batches, shadow copies, control)
    std::int64_t bytes = 0;    // bytes posted
    std::int64_t waits = 0;    // send() calls that had to wait for the oldest send
    double wait_seconds = 0.0; // time spent in those waits
    double send_seconds = 0.0; // time spent in send() altogether (serialize, post, wait)
};

/// The sources of analysis rank a (simulation ranks whose batches it receives, shadows included).
std::vector<int> analysis_sources(int analysis_rank, int n_sim, int n_analysis);
/// The analysis ranks simulation rank r sends to: its primary target first, then its shadows.
std::vector<int> sender_targets(int sim_rank, int n_sim, int n_analysis);

class RecordSender {
public:
    RecordSender(MPI_Comm inter, int sim_rank, int n_sim, int n_analysis, int max_in_flight);
    ~RecordSender();
    RecordSender(const RecordSender&) = delete;
    RecordSender& operator=(const RecordSender&) = delete;

    void send(const RecordBatch& b);
    /// A control message to every target (state request, finish).
    void send_control(MessageType type, std::int64_t step);
    /// A message to one analysis rank (restore).
    void send_to(int analysis_rank, std::vector<std::byte> message);
    /// Waits for every outstanding send.
    void drain();
    const SendStats& stats() const { return m_stats; }

private:
    void post(int target, std::vector<std::byte> message);

    struct InFlight {
        std::vector<std::byte> buffer;
        MPI_Request request = MPI_REQUEST_NULL;
    };
    MPI_Comm m_inter;
    int m_rank;
    std::vector<int> m_targets;
    std::size_t m_max;
    std::deque<InFlight> m_queue;
    SendStats m_stats;
};

} // namespace pyrobed::insitu
