#pragma once
// Particle insertion (lattice, random with overlap rejection, CSV file) and initial velocities.
// Every rank generates the same global list (ids 1, 2, ... in case order), so the result does
// not depend on the rank count; each rank then keeps the particles it owns.
// Random numbers come from a counter-based generator (splitmix64 of seed and counter): there is
// no generator state to checkpoint.
#include "base/vec3.hpp"
#include "particles/particle_params.hpp"

#include <cstdint>
#include <vector>

namespace pyrobed::particles {

struct NewParticle {
    std::uint64_t id = 0;
    int material = 0;
    double radius = 0, mass = 0;
    Vec3 x{}, v{};
    int region = 0;      // index of the insertion ([[insert]] table) that made it
    int source_line = 0; // kind = file: the line of its CSV row (1-based); 0 otherwise
};

/// Uniform double in [0, 1) from (seed, counter).
double uniform01(std::uint64_t seed, std::uint64_t counter);
/// Standard normal from (seed, counter) (Box-Muller on two counters).
double standard_normal(std::uint64_t seed, std::uint64_t counter);

/// Generate the particles of one insertion. `existing` (earlier insertions) is used for overlap
/// rejection of random insertion; ids continue from next_id. Throws InputError when a region
/// cannot hold its particles or a file is malformed.
std::vector<NewParticle> generate(const InsertRegion& region, int material_index,
                                  double density_kg_m3, const std::vector<NewParticle>& existing,
                                  std::uint64_t next_id);

/// Set initial velocities of `ps` (one insertion's particles) as the region asks:
/// zero, fixed, or Gaussian per component with zero net momentum (mass weighted).
void assign_velocities(const VelocityInit& init, std::vector<NewParticle>& ps);

/// Read a CSV of x,y,z[,d] (metres); '#' starts a comment. Errors name file and line. With
/// `line_numbers`, the line of each row returned (for messages about a particle).
std::vector<std::array<double, 4>> read_particle_csv(const std::string& path,
                                                     double default_diameter,
                                                     std::vector<int>* line_numbers = nullptr);

} // namespace pyrobed::particles
