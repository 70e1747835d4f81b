#pragma once
// budget.csv of a run directory (docs/chemistry.md, "Budget"): one line per thermo line of a
// scene with chemistry, feeders or removal, written by simulation rank 0; the columns of
// simulation::ReactiveBudget with their units in the header (name_unit), then the yields and
// the balance residuals. On resume the lines after the checkpoint's step are dropped and the
// run appends: the file reads as one uninterrupted run.
#include "simulation/simulation.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace pyrobed::service {

/// The header line (column names with units), without a newline.
std::string budget_csv_header();
/// One data line of b (%.17g), without a newline.
std::string budget_csv_row(const simulation::ReactiveBudget& b);
/// A fresh run: (re)create `path` with the header. A resume at `step`: keep the header and the
/// lines of steps <= step (a file missing or with another header: start it with the header).
void prepare_budget_csv(const std::string& path, bool resume, std::int64_t step);
/// Append one line of b.
void append_budget_csv(const std::string& path, const simulation::ReactiveBudget& b);

} // namespace pyrobed::service
