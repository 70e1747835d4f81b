#pragma once
// Windowed tasks on the gas field slabs (gas_sample records: one row per owned gas cell with its
// global cell index, ε_f and p). Like the particle tasks they accumulate exact integers, so the
// results do not depend on the rank count, the analysis ranks or the arrival order.
//   bed_pressure_drop   per sample: mean p of the bottom cell layer minus the top layer (Pa)
//   bed_height          per sample: layer-mean solid fraction 1 - ε_f vs z, the bed surface
//                       (where it falls below analysis.bed_surface_solid_fraction) and twice
//                       the solids' centroid height
//   gas_fraction_field  per window: the time-averaged ε_f of every cell (the bubble paths)
#include <memory>

#include "insitu/window_tasks.hpp"

namespace pyrobed::insitu {

/// Fixed-point resolutions of the gas quantities (2^-bits): pressure (Pa) and ε_f (-).
inline constexpr int pressure_bits = 64;
inline constexpr int fraction_bits = 64;

std::unique_ptr<WindowTask> make_bed_pressure_drop(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_bed_height(const AnalysisConfig& c);
std::unique_ptr<WindowTask> make_gas_fraction_field(const AnalysisConfig& c);
/// tar_field: time-averaged Y_tar and tar-cracking rate per cell (scenes with gas species).
std::unique_ptr<WindowTask> make_tar_field(const AnalysisConfig& c);

} // namespace pyrobed::insitu
