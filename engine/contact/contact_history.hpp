#pragma once
// Tangential-spring history. During a neighbour-list lifetime the history lives in arrays aligned
// with the list (one Vec3 per listed pair / wall contact). At a rebuild it is collected into
// records keyed by the ordered id pair (a, b), ξ as seen from a, travels with migrating particles
// to every rank that owns one of the two, and is looked up again for the new list. Ownership
// rule: every rank that owns either particle of a touching pair keeps the record.
//
// The order says which instance of the pair wrote the record (history_first()): a pair of an
// owned particle and a ghost is listed on both sides of a cut, and across a periodic boundary
// even twice on one rank (each particle owned, the other as its periodic image); the instances
// compute with positions shifted by the period and their springs differ by round-off. Each
// instance keeps its own record (a = its owned particle), so a resume on the same rank count gives
// every listed pair exactly the spring it had; a pair of two owned particles is (lower, higher).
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
    std::uint64_t a = 0, b = 0; // ordered: history_first()
    Vec3 xi{};                  // as seen from a
};

/// Whether the record of a listed pair (i, j) of ids id_i, id_j is (id_i, id_j): i is the owned
/// one, or both are owned (or neither) and id_i is the lower.
inline bool history_first(bool i_owned, bool j_owned, std::uint64_t id_i, std::uint64_t id_j) {
    return i_owned != j_owned ? i_owned : id_i < id_j;
}

/// Open-addressing hash table (id pair -> ξ), rebuilt at every neighbour-list build.
class HistoryTable {
public:
    void assign(const std::vector<HistoryRecord>& records);
    /// ξ seen from a of the record (a, b) (ordered), or nullptr.
    const Vec3* find(std::uint64_t a, std::uint64_t b) const;
    std::size_t size() const { return m_count; }

private:
    static std::uint64_t hash(std::uint64_t a, std::uint64_t b);
    std::vector<HistoryRecord> m_slots;
    std::vector<char> m_used;
    std::size_t m_mask = 0, m_count = 0;
};

} // namespace pyrobed::contact
