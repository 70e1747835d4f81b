#include "contact/contact_history.hpp"

#include <bit>

namespace pyrobed::contact {

std::uint64_t HistoryTable::hash(std::uint64_t a, std::uint64_t b) {
    std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return h;
}

void HistoryTable::assign(const std::vector<HistoryRecord>& records) {
    const std::size_t cap = std::bit_ceil(2 * records.size() + 16);
    m_slots.assign(cap, {});
    m_used.assign(cap, 0);
    m_mask = cap - 1;
    m_count = 0;
    for (const auto& r : records) {
        std::size_t s = hash(r.a, r.b) & m_mask;
        bool dup = false;
        while (m_used[s]) {
            if (m_slots[s].a == r.a && m_slots[s].b == r.b) {
                // the same instance twice: a pair of two owned particles, or of an owned one and
                // a ghost without a periodic shift, seen by two ranks alike: keep one
                dup = true;
                break;
            }
            s = (s + 1) & m_mask;
        }
        if (dup) continue;
        m_used[s] = 1;
        m_slots[s] = r;
        ++m_count;
    }
}

const Vec3* HistoryTable::find(std::uint64_t a, std::uint64_t b) const {
    if (m_count == 0) return nullptr;
    std::size_t s = hash(a, b) & m_mask;
    while (m_used[s]) {
        if (m_slots[s].a == a && m_slots[s].b == b) return &m_slots[s].xi;
        s = (s + 1) & m_mask;
    }
    return nullptr;
}

} // namespace pyrobed::contact
