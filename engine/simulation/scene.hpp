#pragma once
// Scene assembly shared by `run` and `check`: the global particle list of a case, and the
// collision times of the material pairs present.
#include "contact/contact_forces.hpp"
#include "particles/insertion.hpp"
#include "simulation/case.hpp"

#include <string>
#include <vector>

namespace pyrobed::simulation {

/// All particles of all [[insert]] tables, ids 1..N in case order (same on every rank).
std::vector<particles::NewParticle> generate_case_particles(const Case& c);

/// "FILE: gas.cells = [nx, ny, nz]", the context of messages about the gas grid.
std::string gas_cells_context(const Case& c);
/// The gas conductivity k_f the particles' PFP conduction sees (W/(m K); 0 without a gas).
double gas_conductivity(const Case& c);

/// Index of each material name.
std::vector<std::string> material_names(const Case& c);

struct CollisionTime {
    std::string pair;              // "sand-sand", "sand-wall"
    double tc_s = 0;               // with the collision-time limit (stability.min_tc_steps)
    double ratio = 0;              // t_c / dt
    double tc_law_s = 0;           // of the law as given; > tc_s where the limit acts
    double mass_a = 0, mass_b = 0; // smallest masses of the two materials, kg (b = 0: a wall)
    bool limited() const { return tc_s > tc_law_s; }
};

/// Smallest t_c of every pair of materials present (min_mass[m] = +inf if m is absent) and of
/// every present material with the walls (when there are walls).
std::vector<CollisionTime> collision_times(const contact::ContactModel& model,
                                           const std::vector<std::string>& names,
                                           const std::vector<double>& min_mass, bool walls,
                                           double dt);

/// The contact laws of the case, with the collision-time limit stability.min_tc_steps × dt.
contact::ContactModel contact_model(const Case& c);

} // namespace pyrobed::simulation
