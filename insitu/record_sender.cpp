#include "insitu/record_sender.hpp"

#include <limits>

#include "base/error.hpp"

namespace pyrobed::insitu {

std::vector<int> analysis_sources(int analysis_rank, int n_sim, int n_analysis) {
    std::vector<int> s;
    if (analysis_rank >= n_sim) return {analysis_rank % n_sim}; // a shadow
    for (int r = analysis_rank; r < n_sim; r += n_analysis) s.push_back(r);
    return s;
}

std::vector<int> sender_targets(int sim_rank, int n_sim, int n_analysis) {
    std::vector<int> t{sim_rank % n_analysis};
    for (int a = n_sim; a < n_analysis; ++a)
        if (a % n_sim == sim_rank) t.push_back(a);
    return t;
}

RecordSender::RecordSender(MPI_Comm inter, int sim_rank, int n_sim, int n_analysis,
                           int max_in_flight)
    : m_inter(inter)
    , m_rank(sim_rank)
    , m_targets(sender_targets(sim_rank, n_sim, n_analysis))
    , m_max(static_cast<std::size_t>(max_in_flight)) {
    PYROBED_VERIFY(max_in_flight >= 1, "max_in_flight must be at least 1");
}

RecordSender::~RecordSender() {
    // Normally empty after drain(); on an exception path, do not leave requests behind.
    for (InFlight& f : m_queue) MPI_Wait(&f.request, MPI_STATUS_IGNORE);
}

void RecordSender::post(int target, std::vector<std::byte> message) {
    // Release completed sends first: only a genuinely full queue counts as a wait.
    while (!m_queue.empty()) {
        int done = 0;
        MPI_Test(&m_queue.front().request, &done, MPI_STATUS_IGNORE);
        if (!done) break;
        m_queue.pop_front();
    }
    if (m_queue.size() >= m_max) {
        const double t0 = MPI_Wtime();
        MPI_Wait(&m_queue.front().request, MPI_STATUS_IGNORE);
        m_queue.pop_front();
        ++m_stats.waits;
        m_stats.wait_seconds += MPI_Wtime() - t0;
    }
    PYROBED_VERIFY(message.size() < static_cast<std::size_t>(std::numeric_limits<int>::max()),
                   "record batch of " << message.size() << " bytes exceeds 2 GiB");
    m_queue.push_back({std::move(message), MPI_REQUEST_NULL});
    InFlight& f = m_queue.back();
    MPI_Isend(f.buffer.data(), static_cast<int>(f.buffer.size()), MPI_BYTE, target, tag_records,
              m_inter, &f.request);
    ++m_stats.messages;
    m_stats.bytes += static_cast<std::int64_t>(f.buffer.size());
}

void RecordSender::send(const RecordBatch& b) {
    const double t0 = MPI_Wtime();
    PYROBED_VERIFY(b.source() == m_rank,
                   "batch from source " << b.source() << " sent by simulation rank " << m_rank);
    post(m_targets.front(), encode_batch(b));
    if (b.kind().every_rank)
        for (std::size_t i = 1; i < m_targets.size(); ++i)
            post(m_targets[i], encode_batch(b, /*empty_copy=*/true));
    ++m_stats.batches;
    m_stats.send_seconds += MPI_Wtime() - t0;
}

void RecordSender::send_control(MessageType type, std::int64_t step) {
    const double t0 = MPI_Wtime();
    for (int t : m_targets) post(t, encode_control(type, m_rank, step));
    m_stats.send_seconds += MPI_Wtime() - t0;
}

void RecordSender::send_to(int analysis_rank, std::vector<std::byte> message) {
    post(analysis_rank, std::move(message));
}

void RecordSender::drain() {
    const double t0 = MPI_Wtime();
    for (InFlight& f : m_queue) MPI_Wait(&f.request, MPI_STATUS_IGNORE);
    m_queue.clear();
    m_stats.send_seconds += MPI_Wtime() - t0;
}

} // namespace pyrobed::insitu
