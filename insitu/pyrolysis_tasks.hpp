#pragma once
// The pyrolysis tasks (docs/insitu.md, "Tasks"): what the paper reports of its biomass particles.
// - residence_profile: the reacting particles' diameter, d/d0, conversion, T_p, reaction rates
//   and heat rates by mechanism against their age t - birth_time (Hu et al. 2019, Fig. 4, 10-12),
//   from the particle_sample records.
// - residence_time_distribution: the residence-time distribution at exit per material (Fig. 6),
//   from the exit_event records: histogram, mean and variance.
// - material_height_profile: per material and height bin the solid fraction, mean vertical
//   velocity and the reaction rates per unit volume (Fig. 5's velocities, Fig. 13).
// Both keep exact fixed-point sums per window (exact.hpp) and report, besides the windows, the
// totals over all closed windows (the steady profile of a long run).
#include "insitu/window_tasks.hpp"

#include <memory>
#include <string>
#include <vector>

namespace pyrobed::insitu {

std::unique_ptr<WindowTask> make_residence_profile(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_residence_time_distribution(const AnalysisConfig& c);
/// material_height_profile: per material and height bin the solid fraction, mean v_z and the
/// volumetric reaction rates (Fig. 5's velocity, Fig. 13).
std::unique_ptr<WindowTask> make_material_height_profile(const AnalysisConfig& c);

/// The particle_sample columns residence_profile reads (the chemistry, feeding and heat fields).
std::vector<std::string> residence_profile_columns();

} // namespace pyrobed::insitu
