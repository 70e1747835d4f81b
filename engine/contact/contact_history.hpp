#pragma once
// Tangential-spring history. During a neighbour-list lifetime the history lives in arrays aligned
// with the list (one Vec3 per listed pair / wall contact). At a rebuild it is collected into
// records keyed by the id pair (lower id first, ξ as seen from the lower id), travels with
// migrating particles to every rank that owns one of the two, and is looked up again for the new
// list. Ownership rule: every rank that owns either particle of a touching pair keeps the record.
#include "base/vec3.hpp"

#include <cstdint>
#include <vector>

namespace pyrobed::contact {

/// Wall partners use ids above every particle id: b = wall_partner(code).
inline constexpr std::uint64_t wall_partner_base = ~std::uint64_t{0} - 64;
inline constexpr std::uint64_t wall_partner(int code) {
    return wall_partner_base + static_cast<std::uint64_t>(code);
}

struct HistoryRecord {
    std::uint64_t a = 0, b = 0; // a < b
    Vec3 xi{};                  // as seen from a
};

/// Open-addressing hash table (id pair -> ξ), rebuilt at every neighbour-list build.
class HistoryTable {
public:
    void assign(const std::vector<HistoryRecord>& records);
    /// ξ seen from a for the pair (a, b) with a < b, or nullptr.
    const Vec3* find(std::uint64_t a, std::uint64_t b) const;
    std::size_t size() const { return m_count; }

private:
    static std::uint64_t hash(std::uint64_t a, std::uint64_t b);
    std::vector<HistoryRecord> m_slots;
    std::vector<char> m_used;
    std::size_t m_mask = 0, m_count = 0;
};

} // namespace pyrobed::contact
