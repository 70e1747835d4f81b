#include "contact/contact_forces.hpp"

#include "base/error.hpp"
#include "contact/contact_lanes.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pyrobed::contact {

ContactModel ContactModel::build(const std::vector<std::string>& names,
                                 const std::vector<PairLaw>& laws, double min_tc_s) {
    ContactModel m;
    m.n_materials = static_cast<int>(names.size());
    const auto n = names.size();
    m.pair.assign(n * n, {});
    m.wall.assign(n, {});
    m.has_pair.assign(n * n, 0);
    m.has_wall.assign(n, 0);
    auto index = [&](const std::string& s) {
        auto it = std::find(names.begin(), names.end(), s);
        return it == names.end() ? -1 : static_cast<int>(it - names.begin());
    };
    for (const auto& law : laws) {
        const int a = index(law.material_a);
        PYROBED_VERIFY(a >= 0, "unknown material " << law.material_a);
        const auto c = coefficients(law, min_tc_s);
        if (law.material_b == "wall") {
            m.wall[static_cast<std::size_t>(a)] = c;
            m.has_wall[static_cast<std::size_t>(a)] = 1;
            continue;
        }
        const int b = index(law.material_b);
        PYROBED_VERIFY(b >= 0, "unknown material " << law.material_b);
        for (auto k : {static_cast<std::size_t>(a) * n + static_cast<std::size_t>(b),
                       static_cast<std::size_t>(b) * n + static_cast<std::size_t>(a)}) {
            m.pair[k] = c;
            m.has_pair[k] = 1;
        }
        m.m_limit_max = std::max(m.m_limit_max, c.m_limit);
    }
    return m;
}

namespace {

/// Loop constants of the particles the force pass treats as identical: r_i + r_j, sqrt(m_eff)
/// and the law of two particles of one material, radius and mass.
struct IdenticalPair {
    double radius = 0, rsum = 0, sqm = 0;
    lanes::Coefficients law{};
};

IdenticalPair identical_pair(const ContactModel& model, int material, double radius, double mass) {
    IdenticalPair c;
    c.radius = radius;
    c.rsum = 2 * radius;
    c.sqm = std::sqrt(0.5 * mass);
    c.law = lanes::splat(pair_law(model.law(material, material), 0.5 * mass, c.sqm));
    return c;
}

/// Pass 1 of the pair loop, one flat pass over the whole list (no per-row loops, whose exits
/// the branch predictor cannot know): finds the touching pairs and keeps the history flags; a
/// pair that stopped touching forgets its spring. With `identical` (the bed material of a mixed
/// scene), the touching pairs of two identical particles go to `same`, the others to `mixed`;
/// without it all go to `mixed`. Returns the counts {mixed, same}; after its valid entries each
/// list has W - 1 spares repeating its last pair.
template <bool Split>
std::array<std::int32_t, 2>
find_touching(const particles::ParticleStore& p, const particles::NeighborList& list,
              PairHistory& shear, const std::uint8_t* identical, std::vector<std::int32_t>& mixed,
              std::vector<std::int32_t>& same) {
    constexpr int W = lanes::W;
    const Vec3* __restrict x = p.x.data();
    const double* __restrict r = p.radius.data();
    const std::int32_t* nbr = list.nbr.data();
    const std::int32_t* home = list.home.data();
    Vec3* __restrict xi = shear.xi.data();
    std::uint8_t* __restrict touching = shear.touching.data();
    const auto np = static_cast<std::int32_t>(list.nbr.size());
    mixed.resize(static_cast<std::size_t>(np + W));
    same.resize(Split ? static_cast<std::size_t>(np + W) : 0);
    std::int32_t nm = 0, ns = 0;
    for (std::int32_t k = 0; k < np; ++k) {
        const std::int32_t i = home[k], j = nbr[k];
        const Vec3 d = x[i] - x[j];
        const double rsum = r[i] + r[j];
        const std::uint8_t now = dot(d, d) < rsum * rsum;
        if constexpr (Split) {
            const std::uint8_t both = identical[i] & identical[j];
            mixed[static_cast<std::size_t>(nm)] = k;
            same[static_cast<std::size_t>(ns)] = k;
            nm += now & (both ^ 1);
            ns += now & both;
        } else {
            mixed[static_cast<std::size_t>(nm)] = k;
            nm += now;
        }
        if (touching[k] != now) { // rare: a contact begins or ends
            touching[k] = now;
            if (!now) xi[k] = Vec3{};
        }
    }
    auto pad = [](std::vector<std::int32_t>& t, std::int32_t n) {
        for (int l = 1; l < W && n > 0; ++l)
            t[static_cast<std::size_t>(n - 1 + l)] = t[static_cast<std::size_t>(n) - 1];
    };
    pad(mixed, nm);
    if constexpr (Split) pad(same, ns);
    return {nm, ns};
}

/// Pass 2 of the pair loop: feeds the touching pairs `touch` (padded, see find_touching) W at a
/// time to the lane law (contact_lanes.hpp), whatever rows they come from, and scatters the
/// forces lane by lane (two lanes may share a particle); the spare lanes' results are dropped.
/// Identical: every pair is two particles of `same`'s material, radius and mass (loop
/// constants, no gathers of radius, mass and law).
template <bool Identical>
void force_pass(particles::ParticleStore& p, const particles::NeighborList& list,
                const ContactModel& model, PairHistory& shear, double dt, ContactStats& stats,
                const std::int32_t* touch, std::int32_t nt, const IdenticalPair& same) {
    using lanes::D;
    if (nt == 0) return;
    const auto n_owned = static_cast<std::int32_t>(p.n_owned());
    const Vec3* __restrict x = p.x.data();
    const Vec3* __restrict v = p.v.data();
    const Vec3* __restrict w = p.omega.data();
    const double* __restrict r = p.radius.data();
    const double* __restrict m = p.mass.data();
    const std::int32_t* __restrict mat = p.material.data();
    Vec3* __restrict f = p.force.data();
    Vec3* __restrict t = p.torque.data();
    const std::int32_t* nbr = list.nbr.data();
    const std::int32_t* home = list.home.data();
    Vec3* __restrict xi = shear.xi.data();
    constexpr int W = lanes::W;
    const D zero = lanes::splat(0.0);
    const D m_limit_max = lanes::splat(model.m_limit_max);

    std::int64_t halves = 0;
    D max_ratio = zero, max_k = zero;
    for (std::int32_t q = 0; q < nt; q += W) {
        const std::int32_t* kq = touch + q; // nt valid entries, then W - 1 spares
        std::int32_t iq[W], jq[W];
        for (int l = 0; l < W; ++l) iq[l] = home[kq[l]], jq[l] = nbr[kq[l]];
        const lanes::V3 d = lanes::gather(x, iq) - lanes::gather(x, jq);
        const D d2 = lanes::dot(d, d);
        const D ri = Identical ? lanes::splat(same.radius) : lanes::gather(r, iq);
        const D rj = Identical ? ri : lanes::gather(r, jq);
        D rsum = lanes::splat(same.rsum), sqm = lanes::splat(same.sqm);
        lanes::Coefficients c = same.law;
        if constexpr (!Identical) {
            const D mi = lanes::gather(m, iq), mj = lanes::gather(m, jq);
            rsum = ri + rj;
            const D meff = mi * mj / (mi + mj);
            sqm = lanes::sqrt(meff);
            const auto law = [&](int l) -> const LawCoefficients& {
                return model.law(mat[iq[l]], mat[jq[l]]);
            };
            c = lanes::gather(law);
            // light particles (rare): one compare for the pair loop, per lane if it passes
            if (lanes::any(meff < m_limit_max)) lanes::limit_collision_time(c, meff, sqm, law);
        }
        const lanes::V3 vr = lanes::gather(v, iq) - lanes::gather(v, jq);
        const lanes::V3 wr = ri * lanes::gather(w, iq) + rj * lanes::gather(w, jq);
        lanes::V3 s = lanes::gather(xi, kq);
        const D dist = lanes::sqrt(d2), overlap = rsum - dist;
        const lanes::Result res =
            lanes::spring_dashpot(c, d, d2, dist, overlap, vr, wr, sqm, dt, s);
        const int n_valid = std::min<std::int32_t>(W, nt - q);
        const D rmin = Identical ? ri : lanes::select(rj < ri, rj, ri);
        const D ratio = overlap / (2.0 * rmin);
        const lanes::Mask better = ratio > max_ratio; // spare lanes repeat a valid pair
        max_ratio = lanes::select(better, ratio, max_ratio);
        max_k = lanes::select(better, lanes::make([&](int l) { return double(kq[l]); }), max_k);
        for (int l = 0; l < n_valid; ++l) {
            const Vec3 fl = lanes::lane(res.force, l), tl = lanes::lane(res.n_cross_ft, l);
            xi[kq[l]] = lanes::lane(s, l);
            f[iq[l]] += fl;
            t[iq[l]] -= ri[l] * tl;
            f[jq[l]] -= fl;
            t[jq[l]] -= rj[l] * tl;
            halves += 1 + ((iq[l] < n_owned) & (jq[l] < n_owned));
        }
    }
    stats.contacts += 0.5 * static_cast<double>(halves);
    for (int l = 0; l < W; ++l) {
        if (!(max_ratio[l] > stats.max_overlap_ratio)) continue;
        const auto k = static_cast<std::size_t>(max_k[l]);
        const std::int32_t i = home[k], j = nbr[k];
        stats.max_overlap_ratio = max_ratio[l];
        const auto o = static_cast<std::size_t>(i < n_owned ? i : j);
        const auto q = static_cast<std::size_t>(i < n_owned ? j : i);
        stats.max_overlap_id = p.id[o];
        stats.max_overlap_x = p.x[o];
        stats.max_overlap_partner_id = p.id[q];
        stats.max_overlap_material = p.material[o];
        stats.max_overlap_partner_material = p.material[q];
    }
}

} // namespace

void add_pair_forces(particles::ParticleStore& p, const particles::NeighborList& list,
                     const ContactModel& model, PairHistory& shear, double dt, ContactStats& stats,
                     bool uniform, const IdenticalParticles& bed) {
    // the variant is chosen once per loop, not per pair
    static thread_local std::vector<std::int32_t> mixed, same;
    const std::size_t n = p.n_local();
    if (uniform || n == 0 || !bed.active()) {
        const auto nt = find_touching<false>(p, list, shear, nullptr, mixed, same);
        if (uniform && n > 0)
            force_pass<true>(p, list, model, shear, dt, stats, mixed.data(), nt[0],
                             identical_pair(model, p.material[0], p.radius[0], p.mass[0]));
        else
            force_pass<false>(p, list, model, shear, dt, stats, mixed.data(), nt[0], {});
        return;
    }
    // a mixed scene: the pairs of two bed particles with loop constants, the rest gathered
    static thread_local std::vector<std::uint8_t> identical;
    identical.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        identical[i] =
            p.material[i] == bed.material && p.radius[i] == bed.radius && p.mass[i] == bed.mass;
    const auto nt = find_touching<true>(p, list, shear, identical.data(), mixed, same);
    force_pass<true>(p, list, model, shear, dt, stats, same.data(), nt[1],
                     identical_pair(model, bed.material, bed.radius, bed.mass));
    force_pass<false>(p, list, model, shear, dt, stats, mixed.data(), nt[0], {});
}

namespace {

/// The spring-dashpot law against an axis-aligned wall (normal n = ±e_axis exactly, from the
/// wall into the domain; j = wall: v_j = ω_j = 0). The same equations as spring_dashpot(), with
/// what an exact axis normal makes trivial left out: v_t and the spring have no normal
/// component (exactly 0: v - (v·n) n cancels it exactly), so the spring never needs rotating,
/// and n needs no division.
inline ContactResult wall_law(const LawCoefficients& c, const Vec3& n, double overlap,
                              const Vec3& v, const Vec3& wr, double sqm, double dt, Vec3& xi) {
    const double vnn = dot(v, n);
    const Vec3 vtr = (v - vnn * n) - cross(wr, n);
    const double fn = c.kn * overlap - c.cn * sqm * vnn;
    xi += dt * vtr;
    const double eta_t = c.ct * sqm;
    Vec3 ft = -(c.kt * xi + eta_t * vtr);
    const double ft2 = dot(ft, ft);
    const double fmax = c.mu * std::abs(fn);
    if (ft2 > fmax * fmax) { // gross sliding
        ft *= fmax / std::sqrt(ft2);
        xi = -c.inv_kt * (ft + eta_t * vtr);
    }
    return {fn * n + ft, cross(n, ft)};
}

} // namespace

void add_wall_forces(particles::ParticleStore& p, const std::vector<Wall>& walls,
                     const ContactModel& model, WallContacts& wc, double dt, ContactStats& stats) {
    std::array<Vec3, 6> normal{};
    for (std::size_t w = 0; w < walls.size() && w < normal.size(); ++w)
        normal[w] = walls[w].normal();
    for (std::size_t k = 0; k < wc.particle.size(); ++k) {
        const auto i = static_cast<std::size_t>(wc.particle[k]);
        const Wall& wall = walls[static_cast<std::size_t>(wc.wall[k])];
        const double s = wall.distance(p.x[i]);
        const double overlap = p.radius[i] - s;
        if (overlap <= 0) {
            wc.xi[k] = Vec3{};
            continue;
        }
        const LawCoefficients& law = model.wall[static_cast<std::size_t>(p.material[i])];
        const double sqm = std::sqrt(p.mass[i]);
        const Vec3& n = normal[static_cast<std::size_t>(wc.wall[k])];
        const Vec3 wr = p.radius[i] * p.omega[i];
        const ContactResult res =
            p.mass[i] < law.m_limit // a light particle: the collision-time limit
                ? wall_law(pair_law(law, p.mass[i], sqm), n, overlap, p.v[i], wr, sqm, dt, wc.xi[k])
                : wall_law(law, n, overlap, p.v[i], wr, sqm, dt, wc.xi[k]);
        p.force[i] += res.force;
        p.torque[i] -= p.radius[i] * res.n_cross_ft;
        stats.wall_contacts += 1;
        const double ratio = overlap / (2.0 * p.radius[i]);
        if (ratio > stats.max_overlap_ratio) {
            stats.max_overlap_ratio = ratio;
            stats.max_overlap_id = p.id[i];
            stats.max_overlap_x = p.x[i];
            stats.max_overlap_partner_id = 0; // a wall
            stats.max_overlap_material = p.material[i];
            stats.max_overlap_partner_material = -1;
        }
    }
}

void collect_history(const particles::ParticleStore& p, const particles::NeighborList& list,
                     const PairHistory& shear, const std::vector<Wall>& walls,
                     const WallContacts& wc, std::vector<HistoryRecord>& out,
                     std::vector<std::array<std::int32_t, 2>>& owner_index) {
    out.clear();
    owner_index.clear();
    const auto n_owned = static_cast<std::int32_t>(p.n_owned());
    const std::size_t n = p.n_local();
    for (std::size_t ii = 0; ii + 1 <= n && ii < list.first.size() - 1; ++ii) {
        for (std::int32_t k = list.first[ii]; k < list.first[ii + 1]; ++k) {
            const Vec3& s = shear.xi[static_cast<std::size_t>(k)];
            if (s.x == 0 && s.y == 0 && s.z == 0) continue;
            const auto i = static_cast<std::int32_t>(ii);
            const std::int32_t j = list.nbr[static_cast<std::size_t>(k)];
            const std::uint64_t a = p.id[ii], b = p.id[static_cast<std::size_t>(j)];
            out.push_back(history_first(i < n_owned, j < n_owned, a, b) ? HistoryRecord{a, b, s}
                                                                        : HistoryRecord{b, a, -s});
            owner_index.push_back({i < n_owned ? i : -1, j < n_owned ? j : -1});
        }
    }
    for (std::size_t k = 0; k < wc.particle.size(); ++k) {
        const Vec3& s = wc.xi[k];
        if (s.x == 0 && s.y == 0 && s.z == 0) continue;
        const std::int32_t i = wc.particle[k];
        out.push_back({p.id[static_cast<std::size_t>(i)],
                       wall_partner(walls[static_cast<std::size_t>(wc.wall[k])].code()), s});
        owner_index.push_back({i, -1});
    }
}

void restore_pair_history(const particles::ParticleStore& p, const particles::NeighborList& list,
                          const HistoryTable& table, PairHistory& shear) {
    shear.xi.assign(list.nbr.size(), Vec3{});
    shear.touching.assign(list.nbr.size(), 0);
    if (table.size() == 0) return;
    const std::size_t n = p.n_local();
    const std::size_t n_owned = p.n_owned();
    for (std::size_t ii = 0; ii < n; ++ii) {
        const std::uint64_t a = p.id[ii];
        for (std::int32_t k = list.first[ii]; k < list.first[ii + 1]; ++k) {
            const auto j = static_cast<std::size_t>(list.nbr[static_cast<std::size_t>(k)]);
            const std::uint64_t b = p.id[j];
            // this instance's own record first (the one collect_history wrote for it), else the
            // pair's other instance (another rank's, or one from before a migration)
            const bool home_first = history_first(ii < n_owned, j < n_owned, a, b);
            const Vec3* s = home_first ? table.find(a, b) : table.find(b, a);
            bool seen_from_home = home_first;
            if (!s) {
                s = home_first ? table.find(b, a) : table.find(a, b);
                seen_from_home = !home_first;
            }
            if (!s) continue;
            shear.xi[static_cast<std::size_t>(k)] = seen_from_home ? *s : -*s;
            shear.touching[static_cast<std::size_t>(k)] = 1;
        }
    }
}

void build_wall_contacts(const particles::ParticleStore& p, const std::vector<Wall>& walls,
                         double skin, const HistoryTable& table, WallContacts& wc) {
    wc.particle.clear();
    wc.wall.clear();
    wc.xi.clear();
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        for (std::size_t w = 0; w < walls.size(); ++w) {
            if (walls[w].distance(p.x[i]) >= p.radius[i] + skin) continue;
            wc.particle.push_back(static_cast<std::int32_t>(i));
            wc.wall.push_back(static_cast<std::int8_t>(w));
            const Vec3* s =
                table.size() ? table.find(p.id[i], wall_partner(walls[w].code())) : nullptr;
            wc.xi.push_back(s ? *s : Vec3{});
        }
    }
}

} // namespace pyrobed::contact
