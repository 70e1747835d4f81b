#pragma once
// Plane walls on the non-periodic faces of the domain box; particles interact with them by the
// same spring-dashpot law (j = wall: v_j = 0, ω_j = 0, r_j = 0, m_eff = m_i).
#include "base/vec3.hpp"

#include <array>
#include <vector>

namespace pyrobed::contact {

struct Wall {
    int axis = 0;        // 0, 1, 2
    int side = 0;        // 0: low face (normal +axis), 1: high face (normal -axis)
    double position = 0; // m
    /// Signed distance of a point from the wall, positive inside the domain.
    double distance(const Vec3& x) const {
        return side == 0 ? x[axis] - position : position - x[axis];
    }
    Vec3 normal() const {
        Vec3 n{};
        n[axis] = side == 0 ? 1.0 : -1.0;
        return n;
    }
    int code() const { return 2 * axis + side; } // 0..5, stable identifier for history keys
};

inline std::vector<Wall> box_walls(const Vec3& lo, const Vec3& hi,
                                   const std::array<bool, 3>& periodic) {
    std::vector<Wall> w;
    for (int d = 0; d < 3; ++d) {
        if (periodic[static_cast<std::size_t>(d)]) continue;
        w.push_back({d, 0, lo[d]});
        w.push_back({d, 1, hi[d]});
    }
    return w;
}

} // namespace pyrobed::contact
