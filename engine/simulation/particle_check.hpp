#pragma once
// The start-up check of the initial particles, one function for `pyrobed check` and `run` (so
// the two cannot disagree): particles whose radius or mass is no positive finite double, particles
// outside the domain (pressing into a wall by more than
// stability.overlap_warn of the diameter), coincident pairs (distance 0) and pairs overlapping by
// more than stability.overlap_error of the smaller diameter. docs/user-guide.md, "check".
#include "particles/insertion.hpp"
#include "simulation/case.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace pyrobed::simulation {

struct InitialParticleProblems {
    std::size_t outside = 0, coincident = 0, overlapping = 0; // counts of each kind
    std::size_t degenerate = 0; // radius or mass not a positive finite double (5e-324 m, 1e300 m)
    std::vector<std::string> messages; // the first max_listed of each kind, one line each
    bool any() const { return outside + coincident + overlapping + degenerate > 0; }
    /// "FILE: N particle(s) outside the domain, ...:" followed by the messages, one per line.
    std::string report() const;
};

/// Checks `ps` (generate_case_particles(c)) against the domain and each other on a cell list
/// (particles::find_overlapping_pairs, O(N)). A particle of an [[insert]] file is named by
/// FILE:LINE of its CSV row, the others by their [[insert]] table's position.
InitialParticleProblems check_initial_particles(const Case& c,
                                                const std::vector<particles::NewParticle>& ps,
                                                std::size_t max_listed = 10);

/// check_initial_particles; throws InputError with its report when it found a problem.
void require_valid_initial_particles(const Case& c, const std::vector<particles::NewParticle>& ps);

} // namespace pyrobed::simulation
