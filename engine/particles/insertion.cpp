#include "particles/insertion.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unordered_map>

namespace pyrobed::particles {
namespace {

std::uint64_t splitmix64(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double sphere_mass(double r, double rho) {
    return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

std::string fmt(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

} // namespace

double uniform01(std::uint64_t seed, std::uint64_t counter) {
    const std::uint64_t h = splitmix64(splitmix64(seed) ^ (counter * 0xD1B54A32D192ED03ull));
    return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double standard_normal(std::uint64_t seed, std::uint64_t counter) {
    const double u1 = 1.0 - uniform01(seed, 2 * counter);
    const double u2 = uniform01(seed, 2 * counter + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

namespace {

/// A CSV line as a message shows it: bytes outside printable ASCII as \xNN (a binary file shows
/// as such, a NUL does not cut the message), at most 80 characters.
std::string shown_line(const std::string& line) {
    std::string s;
    for (const char ch : line) {
        const auto b = static_cast<unsigned char>(ch);
        if (b >= 0x20 && b < 0x7f) {
            s += ch;
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", b);
            s += hex;
        }
        if (s.size() >= 80) return s + "... (" + std::to_string(line.size()) + " characters)";
    }
    return s;
}

} // namespace

std::vector<std::array<double, 4>> read_particle_csv(const std::string& path,
                                                     double default_diameter,
                                                     std::vector<int>* line_numbers) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the particle file");
    std::vector<std::array<double, 4>> rows;
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        if (lineno == 1 && line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3); // a UTF-8 BOM
        if (auto h = line.find('#'); h != std::string::npos) line.erase(h);
        if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
        const std::string where = path + ":" + std::to_string(lineno) + ": ";
        const std::string expected =
            "expected 3 or 4 numbers 'x, y, z[, d]' in metres, got '" + shown_line(line) + "'";
        // fields separated by commas and/or blanks, each a whole number in double range
        std::array<double, 4> row{0, 0, 0, default_diameter};
        std::size_t k = 0;
        for (std::size_t a = line.find_first_not_of(" \t\r,"); a != std::string::npos;) {
            std::size_t b = line.find_first_of(" \t\r,", a);
            if (b == std::string::npos) b = line.size();
            if (k >= 4) throw InputError(where + expected);
            const char* first = line.data() + a;
            if (*first == '+' && b - a > 1) ++first; // from_chars takes no '+'
            double v = 0;
            const auto res = std::from_chars(first, line.data() + b, v);
            const std::string field = shown_line(line.substr(a, b - a));
            if (res.ec == std::errc::result_out_of_range)
                throw InputError(where + "'" + field + "' is outside the range of a double; " +
                                 expected);
            if (res.ec != std::errc() || res.ptr != line.data() + b)
                throw InputError(where + "'" + field + "' is not a number; " + expected);
            row[k++] = v;
            a = line.find_first_not_of(" \t\r,", b);
        }
        if (k < 3) throw InputError(where + expected);
        if (!(row[3] > 0) || !std::isfinite(row[3]))
            throw InputError(where + "diameter " + fmt(row[3]) +
                             " m is out of range; allowed (0, inf)");
        for (int d = 0; d < 3; ++d)
            if (!std::isfinite(row[static_cast<std::size_t>(d)]))
                throw InputError(where + "non-finite coordinate " + std::string(1, "xyz"[d]) +
                                 " = " + fmt(row[static_cast<std::size_t>(d)]));
        rows.push_back(row);
        if (line_numbers) line_numbers->push_back(lineno);
    }
    return rows;
}

std::vector<NewParticle> generate(const InsertRegion& reg, int mat, double rho,
                                  const std::vector<NewParticle>& existing, std::uint64_t next_id) {
    std::vector<NewParticle> out;
    const double r0 = 0.5 * reg.diameter_m;
    auto add = [&](const Vec3& x, double r) {
        out.push_back({next_id++, mat, r, sphere_mass(r, rho), x, {}});
    };
    switch (reg.kind) {
    case InsertRegion::Kind::lattice: {
        std::array<long, 3> n{};
        for (int d = 0; d < 3; ++d) {
            const double len = reg.hi_m[d] - reg.lo_m[d];
            // centres lo + (i + 1/2) a <= hi (the LAMMPS "lattice sc origin 0.5" convention)
            n[static_cast<std::size_t>(d)] =
                std::max(0L, static_cast<long>(std::floor(len / reg.spacing_m - 0.5 + 1e-9)) + 1);
        }
        for (long k = 0; k < n[2]; ++k)
            for (long j = 0; j < n[1]; ++j)
                for (long i = 0; i < n[0]; ++i)
                    add(reg.lo_m + reg.spacing_m * Vec3{i + 0.5, j + 0.5, k + 0.5}, r0);
        break;
    }
    case InsertRegion::Kind::random: {
        // sequential random placement with overlap rejection on a hash grid
        double rmax = r0;
        for (const auto& e : existing) rmax = std::max(rmax, e.radius);
        const double cell = r0 + rmax; // any overlapping partner lies in the 27 neighbour cells
        auto key = [&](const Vec3& x) {
            const auto c = [&](int d) {
                return static_cast<std::int64_t>(std::floor(x[d] / cell));
            };
            return (c(0) * 73856093) ^ (c(1) * 19349663) ^ (c(2) * 83492791);
        };
        std::unordered_multimap<std::int64_t, std::size_t> grid;
        std::vector<std::pair<Vec3, double>> placed;
        for (const auto& e : existing) {
            grid.emplace(key(e.x), placed.size());
            placed.emplace_back(e.x, e.radius);
        }
        const std::uint64_t max_attempts = 1000 * static_cast<std::uint64_t>(reg.count) + 10000;
        std::uint64_t attempt = 0;
        while (static_cast<std::int64_t>(out.size()) < reg.count) {
            if (attempt >= max_attempts) {
                throw InputError(reg.where + ": random insertion placed only " +
                                 std::to_string(out.size()) + " of " + std::to_string(reg.count) +
                                 " particles in " + std::to_string(max_attempts) +
                                 " attempts; the region is too small or too dense (enlarge "
                                 "box_lo_m/box_hi_m or lower count)");
            }
            Vec3 x;
            for (int d = 0; d < 3; ++d)
                x[d] = reg.lo_m[d] +
                       (reg.hi_m[d] - reg.lo_m[d]) *
                           uniform01(reg.seed, 3 * attempt + static_cast<std::uint64_t>(d));
            ++attempt;
            // the candidate and, on periodic axes, its image one period away when it lies
            // within a contact distance of the face (the image's partners are near the other)
            std::vector<Vec3> images{x};
            for (int d = 0; d < 3; ++d) {
                if (!(reg.period[d] > 0)) continue;
                double shift = 0;
                if (x[d] - reg.period_lo[d] < cell) shift = reg.period[d];
                if (reg.period_lo[d] + reg.period[d] - x[d] < cell) shift = -reg.period[d];
                if (shift == 0) continue;
                const std::size_t n = images.size();
                for (std::size_t q = 0; q < n; ++q) {
                    Vec3 y = images[q];
                    y[d] += shift;
                    images.push_back(y);
                }
            }
            bool ok = true;
            for (const Vec3& xi : images)
                for (int dz = -1; dz <= 1 && ok; ++dz)
                    for (int dy = -1; dy <= 1 && ok; ++dy)
                        for (int dx = -1; dx <= 1 && ok; ++dx) {
                            const Vec3 probe = xi + cell * Vec3{double(dx), double(dy), double(dz)};
                            auto range = grid.equal_range(key(probe));
                            for (auto it = range.first; it != range.second && ok; ++it) {
                                const auto& [y, ry] = placed[it->second];
                                const Vec3 dd = xi - y;
                                if (dot(dd, dd) < (r0 + ry) * (r0 + ry)) ok = false;
                            }
                        }
            if (!ok) continue;
            grid.emplace(key(x), placed.size());
            placed.emplace_back(x, r0);
            add(x, r0);
        }
        break;
    }
    case InsertRegion::Kind::file: {
        std::vector<int> lines;
        const auto rows = read_particle_csv(reg.file, reg.diameter_m, &lines);
        for (std::size_t k = 0; k < rows.size(); ++k) {
            add({rows[k][0], rows[k][1], rows[k][2]}, 0.5 * rows[k][3]);
            out.back().source_line = lines[k];
        }
        break;
    }
    }
    assign_velocities(reg.velocity, out);
    return out;
}

void assign_velocities(const VelocityInit& init, std::vector<NewParticle>& ps) {
    switch (init.kind) {
    case VelocityInit::Kind::zero:
        for (auto& p : ps) p.v = {};
        break;
    case VelocityInit::Kind::fixed:
        for (auto& p : ps) p.v = init.fixed_m_s;
        break;
    case VelocityInit::Kind::gaussian: {
        Vec3 momentum{};
        double mass = 0;
        for (auto& p : ps) {
            for (int d = 0; d < 3; ++d)
                p.v[d] = init.sigma_m_s *
                         standard_normal(init.seed, 3 * p.id + static_cast<std::uint64_t>(d));
            momentum += p.mass * p.v;
            mass += p.mass;
        }
        if (mass > 0) {
            const Vec3 mean = (1.0 / mass) * momentum;
            for (auto& p : ps) p.v -= mean;
        }
        break;
    }
    }
}

} // namespace pyrobed::particles
