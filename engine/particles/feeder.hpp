#pragma once
// Feeders: particles that enter the domain during the run through a rectangular port on a wall
// face (docs/feeding.md). The pure logic lives here: the schedule (how many particles are due by
// time t), the candidate positions in the port (a counter-based sequence keyed by the feeder's
// particle number and the attempt number, so that every rank computes the same candidates) and
// the overlap test. The simulation (Simulation::feed) asks the ranks that own the candidates
// whether they are free and inserts the first free candidate of every due particle.
#include "base/vec3.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pyrobed::particles {

/// One feeder ([[feeders]] in the case file), SI units.
struct FeederParams {
    std::string material;
    int material_index = 0;
    double diameter_m = 0;
    double density_kg_m3 = 0;
    double mass_flow_kg_s = 0;
    double temperature_k = 0; // scenes with heat transfer
    int axis = 0;             // the face holding the port: axis 0, 1, 2 ...
    int side = -1;            // ... and side -1 (lo) or +1 (hi)
    /// The port rectangle in the face's two other coordinates, in axis order ((y, z) on x
    /// faces, (x, z) on y faces, (x, y) on z faces).
    std::array<double, 2> lo_m{}, hi_m{};
    double velocity_m_s = 0; // entry speed along the inward normal
    double start_time_s = 0;
    std::uint64_t seed = 1;
    std::int64_t retry_every_steps = 100; // a blocked feeder asks for a list build this often
    std::string where;                    // "file:line:col" of the table, for messages

    double radius() const { return 0.5 * diameter_m; }
    /// m_p = ρ π d³ / 6 (a solid sphere).
    double particle_mass() const;
};

/// The state a feeder carries between list builds (checkpointed, identical on every rank).
struct FeederState {
    std::int64_t inserted = 0;      // particles inserted so far (particle numbers 0, 1, ...)
    std::int64_t head_attempts = 0; // candidates already tried for particle number `inserted`
    std::int64_t next_try_step = 0; // a blocked feeder requests no build before this step
};

/// Particles due by time t: N(t) = floor(ṁ (t − t_start) / m_p) for t >= t_start, else 0.
/// The deficit carried by a blocked feeder is N(t) − inserted: no rate is accumulated, so the
/// fed mass never drifts from ṁ t by more than one particle. A relative slack of 1e-12 keeps a
/// time that is an exact multiple of m_p/ṁ from rounding down.
std::int64_t particles_due(const FeederParams& f, double t_s);

/// Candidate centre of particle number k at attempt a: on the inward side of the face at one
/// radius from the wall plane (touching it), the tangential coordinates uniform over the port
/// shrunk by one radius (and kept one radius from the domain's other walls, `lo`/`hi` the domain
/// corners, `periodic` its periodic axes); the port's centre where the port is narrower than the
/// particle. Counter-based: (seed, k, a) alone give the position.
Vec3 candidate_position(const FeederParams& f, std::int64_t k, std::int64_t a, const Vec3& lo,
                        const Vec3& hi, const std::array<bool, 3>& periodic);

/// The entry velocity: velocity_m_s along the inward normal of the face.
Vec3 entry_velocity(const FeederParams& f);

/// Largest overlap δ = r_c + r_j − |x_c − x_j| of a sphere (x_c, r_c) with the spheres
/// (xs[j], rs[j]) (0 when it touches none). `period` (0 on non-periodic axes) gives the
/// minimum-image distance on periodic axes.
double largest_overlap(const Vec3& xc, double rc, std::span<const Vec3> xs,
                       std::span<const double> rs, const Vec3& period = {});

/// A candidate is free when it overlaps nothing: δ <= 0. Feeders insert only free candidates,
/// so an insertion never creates an overlap (in particular none above stability.overlap_warn).
inline bool is_free(double largest_overlap_m) {
    return largest_overlap_m <= 0.0;
}

/// One due particle's choice among its candidates (see choose_candidates()).
struct FeedChoice {
    int feeder = 0;
    std::int64_t number = 0;  // the feeder's particle number
    std::int64_t attempt = 0; // the attempt that was free
    Vec3 x{};
};

/// A candidate of one list build: feeder, particle number, attempt and position.
struct FeedCandidate {
    int feeder = 0;
    std::int64_t number = 0, attempt = 0;
    Vec3 x{};
};

/// The candidates of one list build: for each feeder, for each of its first `max_per_build`
/// due particles, `attempts` attempts (the head particle continuing from its head_attempts).
std::vector<FeedCandidate> feed_candidates(std::span<const FeederParams> feeders,
                                           std::span<const FeederState> states, double t_s,
                                           int max_per_build, int attempts, const Vec3& lo,
                                           const Vec3& hi, const std::array<bool, 3>& periodic);

/// Sequential choice, the same on every rank: each due particle (in feeder and number order)
/// takes its first candidate that is free of the scene's particles (`free_of_scene[i]`, from the
/// owning rank) and overlaps no particle chosen before it in this build; a particle without such
/// a candidate stops its feeder for this build (later numbers wait: ids stay in number order).
/// Updates `states` (inserted, head_attempts) and returns the chosen particles.
std::vector<FeedChoice> choose_candidates(std::span<const FeederParams> feeders,
                                          std::span<FeederState> states,
                                          std::span<const FeedCandidate> candidates,
                                          std::span<const char> free_of_scene, int attempts,
                                          const Vec3& period);

} // namespace pyrobed::particles
