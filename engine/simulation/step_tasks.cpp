#include "simulation/step_tasks.hpp"

#include <cstdio>

namespace pyrobed::simulation {

std::string describe_tasks(const std::vector<StepTask>& tasks,
                           const std::vector<std::string>& timer_names) {
    std::string s = "step tasks (in order; timer; brought by):\n";
    char line[256];
    int k = 0;
    for (const auto& t : tasks) {
        const std::string timer =
            t.timer >= 0 && static_cast<std::size_t>(t.timer) < timer_names.size()
                ? timer_names[static_cast<std::size_t>(t.timer)]
                : "-";
        std::snprintf(line, sizeof line, "  [%2d] %-18s %-32s %-10s %s\n", ++k, t.name.c_str(),
                      t.cadence_name.c_str(), timer.c_str(), t.needs.c_str());
        s += line;
    }
    return s;
}

} // namespace pyrobed::simulation
