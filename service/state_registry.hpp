#pragma once
// One registry for everything a checkpoint holds (ARCHITECTURE.md §6): each module adds a section
// with a save and a load function, so a new module's state is a few lines where it is assembled.
// Sections are written and read in registration order, each under its own group name.
#include "checkpoint/h5_file.hpp"

#include <functional>
#include <string>
#include <vector>

namespace pyrobed::service {

/// How the file being read relates to the run reading it.
struct LoadContext {
    int writer_sim_ranks = 1; // simulation ranks that wrote the file
    int sim_rank = 0, sim_size = 1;
    bool same_layout() const { return writer_sim_ranks == sim_size; }
};

struct StateSection {
    std::string name; // group in the file
    std::function<void(checkpoint::Writer&)> save;
    std::function<void(checkpoint::Reader&, const LoadContext&)> load;
};

class StateRegistry {
public:
    void add(StateSection s) { m_sections.push_back(std::move(s)); }
    void save(checkpoint::Writer& w) const {
        for (const auto& s : m_sections) s.save(w);
    }
    void load(checkpoint::Reader& r, const LoadContext& ctx) const {
        for (const auto& s : m_sections) s.load(r, ctx);
    }
    std::vector<std::string> names() const {
        std::vector<std::string> n;
        for (const auto& s : m_sections) n.push_back(s.name);
        return n;
    }

private:
    std::vector<StateSection> m_sections;
};

} // namespace pyrobed::service
