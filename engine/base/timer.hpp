#pragma once
// Per-task wall-clock timers. The step pipeline wraps each task in a ScopedTimer; the end-of-run
// report prints min/mean/max over ranks and % of total (like LAMMPS' timing breakdown).
#include <mpi.h>

#include <string>
#include <vector>

namespace pyrobed {

class TaskTimers {
public:
    /// Index of a task timer, created on first use (order of first use is the report order).
    int id(const std::string& name);
    void add(int id, double seconds) { m_seconds[static_cast<std::size_t>(id)] += seconds; }
    double seconds(const std::string& name) const;
    /// The table, formatted on every rank (collective over comm); total_seconds is the loop time.
    std::string report(MPI_Comm comm, double total_seconds) const;
    void reset();
    const std::vector<std::string>& names() const { return m_names; }

private:
    std::vector<std::string> m_names;
    std::vector<double> m_seconds;
};

class ScopedTimer {
public:
    ScopedTimer(TaskTimers& t, int id)
        : m_timers(t)
        , m_id(id)
        , m_start(MPI_Wtime()) {}
    ~ScopedTimer() { m_timers.add(m_id, MPI_Wtime() - m_start); }
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;

private:
    TaskTimers& m_timers;
    int m_id;
    double m_start;
};

} // namespace pyrobed
