#include "simulation/particle_check.hpp"

#include "base/error.hpp"
#include "particles/close_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pyrobed::simulation {
namespace {

std::string fmt_g(double v, int precision = 6) {
    std::ostringstream os;
    os.precision(precision);
    os << v;
    return os.str();
}

std::string fmt_vec(const Vec3& x) {
    return "(" + fmt_g(x.x) + ", " + fmt_g(x.y) + ", " + fmt_g(x.z) + ") m";
}

/// "FILE:LINE: particle ID at (x, y, z) m, radius r m" (file rows) or
/// "insert[i] at CASE:LINE:COL: particle ID ..." (lattice and random insertions).
std::string describe(const Case& c, const particles::NewParticle& p) {
    const auto& reg = c.inserts[static_cast<std::size_t>(p.region)];
    const std::string origin = reg.kind == particles::InsertRegion::Kind::file && p.source_line > 0
                                   ? reg.file + ":" + std::to_string(p.source_line)
                                   : "insert[" + std::to_string(p.region) + "] at " + reg.where;
    return origin + ": particle " + std::to_string(p.id) + " at " + fmt_vec(p.x) + ", radius " +
           fmt_g(p.radius) + " m";
}

} // namespace

std::string InitialParticleProblems::report() const {
    std::string kinds;
    const auto add = [&](std::size_t k, const char* what) {
        if (k > 0) kinds += (kinds.empty() ? "" : ", ") + std::to_string(k) + " " + what;
    };
    add(degenerate, degenerate == 1 ? "particle of zero or infinite size or mass"
                                    : "particles of zero or infinite size or mass");
    add(outside, outside == 1 ? "particle outside the domain" : "particles outside the domain");
    add(coincident, coincident == 1 ? "coincident pair" : "coincident pairs");
    add(overlapping, overlapping == 1 ? "pair overlapping above stability.overlap_error"
                                      : "pairs overlapping above stability.overlap_error");
    std::string s = "initial particles: " + kinds;
    for (const auto& m : messages) s += "\n  " + m;
    return s;
}

InitialParticleProblems check_initial_particles(const Case& c,
                                                const std::vector<particles::NewParticle>& ps,
                                                std::size_t max_listed) {
    InitialParticleProblems out;
    const auto& dom = c.domain;
    const auto& st = c.stability;
    // Particles may press into a wall as in a settled bed (overlap <= stability.overlap_warn of
    // the diameter, like particle contacts); deeper, or a centre beyond the wall, is outside.
    std::vector<char> outside(ps.size(), 0);
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const auto& q = ps[i];
        // a diameter inside (0, inf) can still halve to 0 (5e-324 m) or give an infinite mass
        if (!(q.radius > 0 && std::isfinite(q.radius) && q.mass > 0 && std::isfinite(q.mass))) {
            outside[i] = 1; // in no pair either
            if (++out.degenerate > max_listed) continue;
            const auto& mat = c.materials[static_cast<std::size_t>(q.material)];
            out.messages.push_back(describe(c, q) + " and mass " + fmt_g(q.mass) +
                                   " kg: its diameter " + fmt_g(2 * q.radius) + " m and " +
                                   mat.name + ".density_kg_m3 = " + fmt_g(mat.density_kg_m3) +
                                   " give no positive finite radius and mass; use a "
                                   "physical diameter and density");
            continue;
        }
        for (int d = 0; d < 3 && !outside[i]; ++d) {
            if (dom.periodic[static_cast<std::size_t>(d)]) continue;
            const double ov =
                std::max(dom.lo_m[d] - (q.x[d] - q.radius), q.x[d] + q.radius - dom.hi_m[d]);
            if (!(ov > st.overlap_warn * 2 * q.radius)) continue;
            outside[i] = 1;
            if (++out.outside > max_listed) continue;
            const bool centre_out = q.x[d] < dom.lo_m[d] || q.x[d] > dom.hi_m[d];
            out.messages.push_back(
                describe(c, q) + (centre_out ? " lies outside the domain and" : "") +
                " overlaps the " + std::string(1, "xyz"[d]) + " wall by " + fmt_g(ov, 4) +
                " m, more than stability.overlap_warn = " + fmt_g(st.overlap_warn, 4) +
                " of its diameter (domain " + std::string(1, "xyz"[d]) + " from " +
                fmt_g(dom.lo_m[d]) + " to " + fmt_g(dom.hi_m[d]) +
                " m); move the insertion region or the particles away from the walls");
        }
    }
    std::vector<Vec3> x(ps.size());
    std::vector<double> r(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) x[i] = ps[i].x, r[i] = ps[i].radius;
    const particles::PairBox box{dom.lo_m, dom.hi_m, dom.periodic};
    const auto pairs = particles::find_overlapping_pairs(x, r, box, st.overlap_error, &outside);
    std::size_t coincident_listed = 0, overlap_listed = 0;
    for (const auto& p : pairs) {
        const auto &a = ps[p.a], &b = ps[p.b];
        if (p.distance_m == 0) {
            ++out.coincident;
            if (++coincident_listed > max_listed) continue;
            out.messages.push_back("coincident particles (distance 0): " + describe(c, a) +
                                   "; and " + describe(c, b) + "; remove one of them");
        } else {
            ++out.overlapping;
            if (++overlap_listed > max_listed) continue;
            out.messages.push_back("overlapping particles: " + describe(c, a) + "; and " +
                                   describe(c, b) + "; overlap " + fmt_g(100 * p.overlap_ratio, 3) +
                                   " % of the smaller diameter, above stability.overlap_error = " +
                                   fmt_g(100 * st.overlap_error, 3) + " %; move them apart");
        }
    }
    const std::size_t shown =
        std::min(out.degenerate, max_listed) + std::min(out.outside, max_listed) +
        std::min(out.coincident, max_listed) + std::min(out.overlapping, max_listed);
    const std::size_t total = out.degenerate + out.outside + out.coincident + out.overlapping;
    if (shown < total)
        out.messages.push_back("(" + std::to_string(total - shown) +
                               " more not listed: the first " + std::to_string(max_listed) +
                               " of each kind are)");
    return out;
}

void require_valid_initial_particles(const Case& c, const std::vector<particles::NewParticle>& ps) {
    const auto problems = check_initial_particles(c, ps);
    if (problems.any()) throw InputError(c.file + ": " + problems.report());
}

} // namespace pyrobed::simulation
