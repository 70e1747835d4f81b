#include "base/timer.hpp"

#include <algorithm>
#include <cstdio>

namespace pyrobed {

int TaskTimers::id(const std::string& name) {
    auto it = std::find(m_names.begin(), m_names.end(), name);
    if (it != m_names.end()) return static_cast<int>(it - m_names.begin());
    m_names.push_back(name);
    m_seconds.push_back(0.0);
    return static_cast<int>(m_names.size() - 1);
}

double TaskTimers::seconds(const std::string& name) const {
    auto it = std::find(m_names.begin(), m_names.end(), name);
    return it == m_names.end() ? 0.0 : m_seconds[static_cast<std::size_t>(it - m_names.begin())];
}

void TaskTimers::reset() {
    std::fill(m_seconds.begin(), m_seconds.end(), 0.0);
}

std::string TaskTimers::report(MPI_Comm comm, double total_seconds) const {
    int size = 1;
    MPI_Comm_size(comm, &size);
    const int n = static_cast<int>(m_seconds.size());
    std::vector<double> mn(m_seconds.size()), mx(m_seconds.size()), sum(m_seconds.size());
    MPI_Allreduce(m_seconds.data(), mn.data(), n, MPI_DOUBLE, MPI_MIN, comm);
    MPI_Allreduce(m_seconds.data(), mx.data(), n, MPI_DOUBLE, MPI_MAX, comm);
    MPI_Allreduce(m_seconds.data(), sum.data(), n, MPI_DOUBLE, MPI_SUM, comm);
    double total = total_seconds;
    MPI_Allreduce(&total_seconds, &total, 1, MPI_DOUBLE, MPI_MAX, comm);
    std::string out;
    char line[160];
    std::snprintf(line, sizeof line, "%-14s | %10s | %10s | %10s | %7s\n", "task", "min time",
                  "avg time", "max time", "%total");
    out += line;
    out += std::string(63, '-') + "\n";
    double accounted = 0.0;
    for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double avg = sum[k] / size;
        accounted += avg;
        std::snprintf(line, sizeof line, "%-14s | %10.4g | %10.4g | %10.4g | %6.2f%%\n",
                      m_names[k].c_str(), mn[k], avg, mx[k], total > 0 ? 100.0 * avg / total : 0.0);
        out += line;
    }
    const double other = std::max(0.0, total - accounted);
    std::snprintf(line, sizeof line, "%-14s | %10s | %10.4g | %10s | %6.2f%%\n", "other", "", other,
                  "", total > 0 ? 100.0 * other / total : 0.0);
    out += line;
    return out;
}

} // namespace pyrobed
