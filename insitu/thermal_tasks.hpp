#pragma once
// Windowed tasks on the particles' thermal fields, present when the particle_sample records carry
// them (scenes with [heat]: the thermal module's fields are `recorded` in the particle field
// registry, so they are extra columns of the kind, found by name). Exact like the other tasks
// (exact.hpp): bitwise independent of the rank count, the analysis ranks and the arrival order.
//   temperature_profile  per window, material and height bin: particle-samples, mean, min and
//                        max of T_p (K); and the same over all heights per material
//   heat_rates           per window and material: sums of the heat rates q_convection,
//                        q_contact, q_pfp (W) over the window's particle-samples, their means
//                        per sample, and the shares of the net heat by mechanism (conduction =
//                        contact + particle-fluid-particle, against convection from the gas)
#include <memory>

#include "insitu/window_tasks.hpp"

namespace pyrobed::insitu {

/// The particle_sample columns the thermal tasks read (names of the thermal module's fields).
inline constexpr const char* temperature_column = "temperature";
inline constexpr const char* heat_convection_column = "heat_convection";
inline constexpr const char* heat_contact_column = "heat_contact";
inline constexpr const char* heat_pfp_column = "heat_pfp";

std::unique_ptr<WindowTask> make_temperature_profile(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_heat_rates(const AnalysisConfig& c);

} // namespace pyrobed::insitu
