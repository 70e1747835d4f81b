#pragma once
// The exits task (docs/feeding.md): the particles removed at outlets and removal boxes, from the
// sparse exit_event records. Per window and material: the count, the mass (kg) and the summed
// residence time (s, exact fixed point), whence the mean residence time.
#include "insitu/window_tasks.hpp"

#include <memory>

namespace pyrobed::insitu {

std::unique_ptr<WindowTask> make_exits_task(const AnalysisConfig& c);

} // namespace pyrobed::insitu
