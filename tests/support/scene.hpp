#pragma once
// Test scenes as case-file text, parsed by the real schema (so tests exercise the same path as
// users). One material "grain" with one law for pairs and walls unless said otherwise.
#include "simulation/case_schema.hpp"
#include "support/mpi_world.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace pyrobed::testing {

struct Law {
    double kn = 1600, e = 0.95, mu = 0.1, kt_ratio = 2.0 / 7.0, etat_ratio = 0.5;
};

struct Scene {
    double lo[3] = {0, 0, 0}, hi[3] = {0.01, 0.01, 0.01};
    bool periodic[3] = {false, false, false};
    double g[3] = {0, 0, 0};
    double density = 2500;
    Law pair, wall;
    double dt = 1e-6;
    long steps = 1000;
    double skin = 5e-5;
    std::string inserts;  // [[insert]] tables
    std::string extra;    // more sections
    std::string material; // more keys of the material "grain" (e.g. its thermal properties)
};

inline std::string g17(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    std::string s = b;
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

inline std::string vec(const double* v) {
    return "[" + g17(v[0]) + ", " + g17(v[1]) + ", " + g17(v[2]) + "]";
}

inline std::string law_toml(const char* b, const Law& l) {
    return std::string("[[contact.pairs]]\nmaterials = [\"grain\", \"") + b + "\"]\n" +
           "stiffness_n_m = " + g17(l.kn) + "\nrestitution = " + g17(l.e) +
           "\nfriction = " + g17(l.mu) + "\ntangential_stiffness_ratio = " + g17(l.kt_ratio) +
           "\ntangential_damping_ratio = " + g17(l.etat_ratio) + "\n";
}

inline std::string case_text(const Scene& s) {
    std::string t;
    t += "[domain]\nlo_m = " + vec(s.lo) + "\nhi_m = " + vec(s.hi) + "\nperiodic = [" +
         (s.periodic[0] ? "true" : "false") + ", " + (s.periodic[1] ? "true" : "false") + ", " +
         (s.periodic[2] ? "true" : "false") + "]\ngravity_m_s2 = " + vec(s.g) + "\n";
    t += "[[materials]]\nname = \"grain\"\ndensity_kg_m3 = " + g17(s.density) + "\n" + s.material;
    t += "[contact]\n" + law_toml("grain", s.pair);
    if (!(s.periodic[0] && s.periodic[1] && s.periodic[2])) t += law_toml("wall", s.wall);
    t += s.inserts;
    t += "[neighbor]\nskin_m = " + g17(s.skin) + "\n";
    t += "[time]\ndt_s = " + g17(s.dt) + "\nsteps = " + std::to_string(s.steps) + "\n";
    t += s.extra;
    return t;
}

/// One particle at centre c with velocity v (a lattice region holding exactly one site).
inline std::string one_particle(const double c[3], double d, const double v[3],
                                double spacing = 0) {
    const double a = spacing > 0 ? spacing : 2 * d;
    const double lo[3] = {c[0] - a / 2, c[1] - a / 2, c[2] - a / 2};
    const double hi[3] = {c[0] + a / 2, c[1] + a / 2, c[2] + a / 2};
    return "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = " + g17(d) +
           "\nbox_lo_m = " + vec(lo) + "\nbox_hi_m = " + vec(hi) + "\nspacing_m = " + g17(a) +
           "\nvelocity = \"fixed\"\nvelocity_m_s = " + vec(v) + "\n";
}

inline simulation::Case make_case(const Scene& s) {
    return simulation::parse_case(case_text(s), "test-scene.toml", {});
}

/// A dense, sheared, frictional bed: periodic in x, walls in y and z, gravity, strong random
/// velocities, so that particles migrate, contacts persist across rank boundaries (tangential
/// history) and lists are rebuilt many times within a few hundred steps.
inline Scene mixing_scene(long steps) {
    Scene s;
    s.hi[0] = 0.012;
    s.hi[1] = 0.006;
    s.hi[2] = 0.012;
    s.periodic[0] = true;
    s.g[2] = -9.81;
    s.pair = {4000, 0.8, 0.5, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    s.dt = 5e-7;
    s.steps = steps;
    s.skin = 1e-4;
    const double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.0115, 0.0055, 0.009};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.001\n";
    s.inserts += "box_lo_m = " + vec(lo) + "\nbox_hi_m = " + vec(hi);
    s.inserts += "\nspacing_m = 0.00101\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.5\n";
    s.extra = "[parallel]\nrebalance_threshold = 1.05\nrebalance_check_every = 2\n";
    return s;
}

/// max |a_i - b_i| / max |a_i| over two equally ordered vector lists.
inline double max_rel(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        diff = std::max(diff, norm(a[i] - b[i]));
        scale = std::max(scale, norm(a[i]));
    }
    return scale > 0 ? diff / scale : diff;
}

} // namespace pyrobed::testing
