// Particles that come and go (docs/feeding.md): the Simulation's feeding and removal, run at list
// builds (rebuild()). Feeders insert the particles due by the state time at their first free
// candidate positions; particles past an open outlet face or inside a removal box are removed
// with an exit event. Everything that decides is replicated (feeder state, candidates, the
// agreed free flags), so the result does not depend on the rank count.
#include "simulation/simulation.hpp"

#include "base/error.hpp"
#include "base/log.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

namespace pyrobed::simulation {

namespace {
/// Due particles of one feeder taken at one list build, and candidates per particle and build.
/// With a fraction φ of the port's candidate area excluded by particles, all 8 candidates of a
/// particle are blocked with probability φ^8 (φ = 0.5: 0.4 %, φ = 0.8: 17 %); a blocked particle
/// keeps the deficit and tries 8 new spots at the next build (FeederParams::retry_every_steps).
constexpr int max_per_build = 256;
constexpr int attempts_per_build = 8;
} // namespace

bool Simulation::feed_wants_build() const {
    const std::int64_t this_step = m_step + 1; // vote() runs inside the step that ends there
    for (std::size_t f = 0; f < m_case.feeders.size(); ++f) {
        const auto& s = m_feed_states[f];
        if (particles::particles_due(m_case.feeders[f], m_feed_time) > s.inserted &&
            this_step >= s.next_try_step)
            return true;
    }
    return false;
}

bool Simulation::exited(const Vec3& x, double margin) const {
    const auto& dom = m_case.domain;
    const auto& rm = m_case.removal;
    for (int d = 0; d < 3; ++d) {
        const auto& open = rm.open_face[static_cast<std::size_t>(d)];
        if ((open[0] && x[d] < dom.lo_m[d] + margin) || (open[1] && x[d] > dom.hi_m[d] - margin))
            return true;
    }
    if (rm.boxes.empty()) return false;
    const Vec3 w = m_dec.wrap(x);
    return std::any_of(rm.boxes.begin(), rm.boxes.end(),
                       [&](const RemovalBox& b) { return b.contains(w, margin); });
}

void Simulation::find_exit_candidates() {
    m_exit_candidates.clear();
    if (!m_case.removal.any()) return;
    // kick_drift asks for a build once a particle has moved more than half a skin since this
    // one, so a particle farther than that from every exit cannot leave before the next build
    // (the margin's own rounding is covered by the factor 1.01)
    const double margin = 1.01 * 0.5 * m_skin;
    for (std::size_t i = 0; i < m_p.n_owned(); ++i)
        if (exited(m_p.x_at_build[i], margin))
            m_exit_candidates.push_back(static_cast<std::uint32_t>(i));
}

bool Simulation::any_exited() const {
    return std::any_of(m_exit_candidates.begin(), m_exit_candidates.end(),
                       [&](std::uint32_t i) { return exited(m_p.x[i]); });
}

std::vector<particles::FeedChoice> Simulation::choose_feed() {
    const auto& dom = m_case.domain;
    const auto candidates =
        particles::feed_candidates(m_case.feeders, m_feed_states, m_feed_time, max_per_build,
                                   attempts_per_build, dom.lo_m, dom.hi_m, dom.periodic);
    if (candidates.empty()) return {}; // the same on every rank: nothing due
    // vote() skipped the ghosts' update at this build: bring them to the current positions
    if (m_ghosts_valid) m_ghosts.update(m_p, std::exchange(m_ghost_fields_changed, false));
    // the particles that can touch a candidate: within r_c + r_max of the candidates' box
    double r_feed = 0;
    for (const auto& f : m_case.feeders) r_feed = std::max(r_feed, f.radius());
    Vec3 lo = candidates.front().x, hi = lo;
    for (const auto& c : candidates)
        for (int d = 0; d < 3; ++d)
            lo[d] = std::min(lo[d], c.x[d]), hi[d] = std::max(hi[d], c.x[d]);
    const double reach = r_feed + m_rmax;
    std::vector<Vec3> xs;
    std::vector<double> rs;
    for (std::size_t j = 0; j < m_p.n_local(); ++j) {
        const Vec3& x = m_p.x[j];
        bool near = true;
        for (int d = 0; d < 3 && near; ++d) near = x[d] >= lo[d] - reach && x[d] <= hi[d] + reach;
        if (near) xs.push_back(x), rs.push_back(m_p.radius[j]);
    }
    // the owner of each candidate tests it against its owned and ghost particles (the ghosts
    // hold every particle within the list range of the block, >= 2 r_max + skin)
    std::vector<int> free(candidates.size(), 0);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        const auto& c = candidates[k];
        if (m_dec.owner(m_dec.wrap(c.x)) != m_rank) continue;
        const double r = m_case.feeders[static_cast<std::size_t>(c.feeder)].radius();
        free[k] = particles::is_free(particles::largest_overlap(c.x, r, xs, rs)) ? 1 : 0;
    }
    if (m_size > 1)
        MPI_Allreduce(MPI_IN_PLACE, free.data(), static_cast<int>(free.size()), MPI_INT, MPI_MAX,
                      m_comm);
    const std::vector<char> flags(free.begin(), free.end());
    Vec3 period{};
    for (int d = 0; d < 3; ++d)
        if (dom.periodic[static_cast<std::size_t>(d)]) period[d] = dom.hi_m[d] - dom.lo_m[d];
    auto chosen = particles::choose_candidates(m_case.feeders, m_feed_states, candidates, flags,
                                               attempts_per_build, period);
    for (std::size_t f = 0; f < m_case.feeders.size(); ++f)
        if (m_feed_states[f].head_attempts > 0) // blocked: wait, carry the deficit
            m_feed_states[f].next_try_step = m_step + 1 + m_case.feeders[f].retry_every_steps;
    return chosen;
}

void Simulation::insert_fed(const std::vector<particles::FeedChoice>& chosen) {
    const std::size_t first = m_p.n_owned();
    for (const auto& c : chosen) {
        const auto& f = m_case.feeders[static_cast<std::size_t>(c.feeder)];
        const std::uint64_t id = m_next_id++; // every rank counts every insertion
        const Vec3 x = m_dec.wrap(c.x);
        if (m_dec.owner(x) != m_rank) continue;
        m_p.add(id, f.material_index, f.radius(), f.particle_mass(), x,
                particles::entry_velocity(f));
        m_p[*m_fields.birth_time].back() = m_feed_time;
        if (m_fields.thermal) m_p[m_fields.thermal->temperature].back() = f.temperature_k;
        init_new_particle(m_p.n_owned() - 1); // the engine's modules (the chemistry's masses)
    }
    // further initialisation of the new particles by the callers' hooks
    const std::size_t last = m_p.n_owned();
    for (const auto& hook : m_insert_hooks) hook(m_p, first, last);
}

void Simulation::init_feeding_fields(std::size_t i) {
    // where it entered: the feeder's candidate position, or an initial particle's start
    m_p[*m_fields.feed_x][i] = m_p.x[i].x;
    m_p[*m_fields.feed_y][i] = m_p.x[i].y;
    m_p[*m_fields.feed_z][i] = m_p.x[i].z;
    if (m_fields.dense_bed_exit_time)
        m_p[*m_fields.dense_bed_exit_time][i] =
            m_p.x[i].z > *m_case.analysis.dense_bed_height_m ? m_feed_time : -1.0;
}

void Simulation::mark_dense_bed_exits(double t) {
    // one compare per particle: the first step whose drift takes the centre above the height
    // (a particle that falls back keeps its first time)
    const double h = *m_case.analysis.dense_bed_height_m;
    auto& exit_time = m_p[*m_fields.dense_bed_exit_time];
    for (std::size_t i = 0; i < m_p.n_owned(); ++i)
        if (exit_time[i] < 0.0 && m_p.x[i].z > h) exit_time[i] = t;
}

void Simulation::remove_exited(std::vector<std::array<std::int32_t, 2>>& owners,
                               std::vector<double>& cost) {
    const std::size_t n = m_p.n_owned();
    std::vector<char> keep(n, 1);
    std::size_t removed = 0;
    const auto birth = *m_fields.birth_time;
    for (std::size_t i = 0; i < n; ++i) {
        if (!exited(m_p.x[i])) continue;
        keep[i] = 0;
        ++removed;
        ExitEvent e;
        e.id = m_p.id[i];
        e.material = m_p.material[i];
        e.time = m_feed_time;
        e.birth_time = m_p[birth][i];
        e.diameter = 2 * m_p.radius[i];
        e.mass = m_p.mass[i];
        e.x = m_p.x[i];
        e.v = m_p.v[i];
        e.recorded.reserve(m_exit_field_ids.size());
        for (const auto fid : m_exit_field_ids) e.recorded.push_back(m_p[fid][i]);
        m_exit_events.push_back(std::move(e));
    }
    if (removed == 0) return;
    std::vector<std::int32_t> new_index(n, -1);
    std::int32_t k = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (keep[i]) new_index[i] = k++;
    for (auto& o : owners)
        for (auto& j : o)
            if (j >= 0) j = new_index[static_cast<std::size_t>(j)];
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (keep[i]) cost[kept++] = cost[i];
    cost.resize(kept);
    m_p.compact_owned(keep);
    m_exited_local += static_cast<std::int64_t>(removed);
}

std::int64_t Simulation::fed_particles() const {
    std::int64_t n = 0;
    for (const auto& s : m_feed_states) n += s.inserted;
    return n;
}

std::int64_t Simulation::exited_particles() const {
    std::int64_t total = 0;
    MPI_Allreduce(&m_exited_local, &total, 1, MPI_INT64_T, MPI_SUM, m_comm);
    return total;
}

void Simulation::resume_feeding(const ResumeState& r) {
    m_feed_time = m_time;
    m_exited_local = m_rank == 0 ? r.exited : 0; // the global count, carried by rank 0
    if (r.next_id > 0) {
        m_next_id = r.next_id;
    } else {
        // a checkpoint from before feeding: the ids so far are those of the initial particles
        std::uint64_t next = 1;
        for (std::size_t i = 0; i < m_p.n_owned(); ++i) next = std::max(next, m_p.id[i] + 1);
        MPI_Allreduce(MPI_IN_PLACE, &next, 1, MPI_UINT64_T, MPI_MAX, m_comm);
        m_next_id = next;
    }
    const std::size_t n = m_case.feeders.size();
    const std::size_t have = r.feeders ? r.feeders->size() : 0;
    if (have != n)
        throw InputError(m_case.file + ": the case has " + std::to_string(n) +
                         " [[feeders]] table(s), the checkpoint holds " +
                         (r.feeders ? "the state of " + std::to_string(have)
                                    : std::string("no feeder state (written before feeding "
                                                  "existed)")) +
                         "; resume with the case the run started with (feeders cannot be added "
                         "or removed on resume)");
    if (r.feeders) m_feed_states = *r.feeders;
}

} // namespace pyrobed::simulation
