#pragma once
// A ParaView time series (.pvd): a list of (time, part, file) entries. Opening an existing file
// reads its entries, so a resumed run appends to the series of the first run; truncate_after()
// drops the outputs written after the checkpoint the run resumed from (they are rewritten).
// Every change rewrites the file atomically (FILE.tmp, fsync, rename): ParaView or a crash
// never sees half a file.
#include <string>
#include <vector>

namespace pyrobed::vtkio {

struct PvdEntry {
    double time = 0.0; // simulated time [s]
    int part = 0;      // ParaView shows parts of one time step together
    std::string file;  // relative to the .pvd's directory
    friend bool operator==(const PvdEntry&, const PvdEntry&) = default;
};

class PvdSeries {
public:
    /// Opens `path`: reads its entries if it exists (InputError naming the file and line if it is
    /// not a .pvd collection), otherwise starts empty. Nothing is written until the first change.
    explicit PvdSeries(std::string path);

    /// Appends an entry and rewrites the file. An entry with the same time and part replaces the
    /// old one; times must not decrease (InputError), since ParaView pairs them with files by
    /// order.
    void add(double time, std::string relative_file, int part = 0);

    /// Drops entries with time > `time` and rewrites the file (also when nothing was dropped, so
    /// a resumed run starts from a well-formed file). Returns the number of dropped entries.
    std::size_t truncate_after(double time);

    const std::vector<PvdEntry>& entries() const { return m_entries; }
    const std::string& path() const { return m_path; }

private:
    void save() const;

    std::string m_path;
    std::vector<PvdEntry> m_entries;
};

/// Parses .pvd text (as written by PvdSeries or ParaView); `name` is used in error messages.
std::vector<PvdEntry> parse_pvd(const std::string& text, const std::string& name);
std::string format_pvd(const std::vector<PvdEntry>& entries);

} // namespace pyrobed::vtkio
