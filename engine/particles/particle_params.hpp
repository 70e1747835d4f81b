#pragma once
// Plain parameter structs of the particles module, filled from the case file by
// simulation/case_schema.cpp. Physics code takes these structs only (no TOML, no files).
#include "base/vec3.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace pyrobed::particles {

/// A solid material ([[materials]] in the case file).
struct Material {
    std::string name;
    double density_kg_m3 = 0.0;
};

/// Initial velocities of inserted particles.
struct VelocityInit {
    enum class Kind { zero, fixed, gaussian };
    Kind kind = Kind::zero;
    Vec3 fixed_m_s{};     // Kind::fixed
    double sigma_m_s = 0; // Kind::gaussian: per-component standard deviation, zero net momentum
    std::uint64_t seed = 1;
};

/// One insertion ([[insert]] in the case file).
struct InsertRegion {
    enum class Kind { lattice, random, file };
    Kind kind = Kind::lattice;
    std::string material;
    double diameter_m = 0.0; // lattice, random; file rows without a diameter use it too
    Vec3 lo_m{}, hi_m{};     // lattice, random: the box region that holds the particle centres
    double spacing_m = 0.0;  // lattice: cubic lattice spacing; first centre at lo + spacing/2
    std::int64_t count = 0;  // random: number of particles
    std::uint64_t seed = 1;  // random: placement seed
    Vec3 period{};           // random: the domain length along periodic axes (0: not periodic)
    Vec3 period_lo{};        //   and the domain's lower corner: images overlap-checked too
    std::string file;        // file: CSV with x,y,z[,d] in metres; '#' starts a comment
    VelocityInit velocity;
    std::string where; // "file:line:col" of the table, for error messages
};

/// Neighbour search ([neighbor]).
struct NeighborParams {
    double skin_m = 0.0;         // Verlet skin; list rebuilt when max displacement > skin/2
    std::int64_t sort_every = 0; // spatial sort of particles every N rebuilds (0 = never)
};

} // namespace pyrobed::particles
