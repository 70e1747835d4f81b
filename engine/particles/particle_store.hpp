#pragma once
// ParticleStore: structure of arrays, owned particles [0, n_owned) first, then ghosts
// [n_owned, n_local). One field table (ARCHITECTURE.md §4) says for every field whether it
// migrates, goes to ghosts (once when ghosts are built, or every step), is checkpointed and
// exported; migration, ghost exchange, sorting, checkpoints and VTK all iterate that table, so a
// new field is one line in the constructor.
#include "base/vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace pyrobed::particles {

enum class GhostMode { none, at_build, every_step };

struct FieldInfo {
    std::string name;
    std::string unit;
    bool migrates;
    GhostMode ghost;
    bool checkpointed;
    bool exported;
};

using FieldData = std::variant<std::vector<double>*, std::vector<Vec3>*,
                               std::vector<std::uint64_t>*, std::vector<std::int32_t>*>;

struct FieldEntry {
    FieldInfo info;
    FieldData data;
};

class ParticleStore {
public:
    /// gas: also the per-particle coupling fields (scenes with a gas phase).
    explicit ParticleStore(bool gas = false);
    ParticleStore(const ParticleStore&) = delete;
    ParticleStore& operator=(const ParticleStore&) = delete;

    // --- fields (SI units) ---
    std::vector<std::uint64_t> id;      // stable global id
    std::vector<std::int32_t> material; // index into the materials table
    std::vector<double> radius;         // m
    std::vector<double> mass;           // kg
    std::vector<double> inv_mass;       // 1/kg
    std::vector<double> inv_inertia;    // 1/(kg m^2), solid sphere I = 2/5 m r^2
    std::vector<Vec3> x;                // position, m
    std::vector<Vec3> v;                // velocity, m/s
    std::vector<Vec3> omega;            // angular velocity, rad/s
    std::vector<Vec3> force;            // N (scratch, recomputed every step)
    std::vector<Vec3> torque;           // N m (scratch)
    std::vector<Vec3> x_at_build;       // position at the last neighbour-list build, m
    // coupling (gas scenes only; empty otherwise)
    std::vector<Vec3> gas_velocity;           // u_f at the particle, frozen per fluid step, m/s
    std::vector<Vec3> gas_pressure_gradient;  // ∇p at the particle, Pa/m
    std::vector<double> gas_volume_fraction;  // ε_f at the particle
    std::vector<double> gas_density;          // ρ_f at the particle, kg/m³
    std::vector<Vec3> gas_drag_law;           // the drag law's (a, b, c) for this gas, frozen
                                              // (coupling::FrozenDrag: kg/s, kg/m, s/m)
    std::vector<double> drag_coefficient_sum; // Σ over sub-steps of K = V β/ε_s, kg/s
    std::vector<Vec3> drag_momentum_sum;      // Σ K v, N (the drag sum is u_f Σ K − Σ K v)

    const std::vector<FieldEntry>& fields() const { return m_fields; }
    const FieldEntry* field(const std::string& name) const;

    std::size_t n_owned() const { return m_owned; }
    std::size_t n_local() const { return id.size(); }
    std::size_t n_ghost() const { return id.size() - m_owned; }

    /// Append one owned particle (must be called before ghosts exist).
    void add(std::uint64_t pid, int mat, double r, double m, const Vec3& pos, const Vec3& vel,
             const Vec3& w = {});
    /// Recompute the derived fields (1/m, 1/I) of [first, last) from mass and radius (after
    /// loading the checkpointed fields).
    void derive(std::size_t first, std::size_t last);
    /// Drop all ghosts.
    void clear_ghosts() { resize(m_owned); }
    /// Resize every field; new entries are zero.
    void resize(std::size_t n);
    void set_owned(std::size_t n) { m_owned = n; }
    /// Keep only the owned particles where keep[i] is true, preserving order.
    void compact_owned(const std::vector<char>& keep);
    /// Reorder owned particles: new index k holds old index order[k].
    void permute_owned(std::span<const std::size_t> order);

    // --- packing for communication (fields selected by a predicate on FieldInfo) ---
    /// Bytes per particle of the fields selected by `sel`.
    template <class Sel> std::size_t record_bytes(Sel sel) const;
    /// Append the selected fields of particles `idx` to `buf` (field-major inside a message).
    template <class Sel>
    void pack(Sel sel, std::span<const std::int32_t> idx, std::vector<char>& buf) const;
    /// Write `count` records from `buf` (as packed by pack()) to indices [first, first+count).
    template <class Sel>
    void unpack(Sel sel, const char* buf, std::size_t count, std::size_t first);

private:
    std::vector<FieldEntry> m_fields;
    std::size_t m_owned = 0;
};

// ---- template implementations ----

namespace detail {
template <class T> std::size_t elem_size(const std::vector<T>*) {
    return sizeof(T);
}
} // namespace detail

template <class Sel> std::size_t ParticleStore::record_bytes(Sel sel) const {
    std::size_t b = 0;
    for (const auto& f : m_fields)
        if (sel(f.info)) b += std::visit([](auto* p) { return detail::elem_size(p); }, f.data);
    return b;
}

template <class Sel>
void ParticleStore::pack(Sel sel, std::span<const std::int32_t> idx, std::vector<char>& buf) const {
    for (const auto& f : m_fields) {
        if (!sel(f.info)) continue;
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                // byte buffer: fields of different sizes follow each other, so elements are
                // copied with memcpy (no misaligned typed access)
                const std::size_t off = buf.size();
                buf.resize(off + idx.size() * sizeof(T));
                char* out = buf.data() + off;
                const T* in = vec->data();
                for (std::size_t k = 0; k < idx.size(); ++k)
                    std::memcpy(out + k * sizeof(T), &in[idx[k]], sizeof(T));
            },
            f.data);
    }
}

template <class Sel>
void ParticleStore::unpack(Sel sel, const char* buf, std::size_t count, std::size_t first) {
    std::size_t off = 0;
    for (auto& f : m_fields) {
        if (!sel(f.info)) continue;
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                if (count > 0)
                    std::memcpy(static_cast<void*>(vec->data() + first), buf + off,
                                count * sizeof(T));
                off += count * sizeof(T);
            },
            f.data);
    }
}

/// Field selectors for communication.
inline bool migrating(const FieldInfo& f) {
    return f.migrates;
}
inline bool ghost_at_build(const FieldInfo& f) {
    return f.ghost != GhostMode::none;
}
inline bool ghost_every_step(const FieldInfo& f) {
    return f.ghost == GhostMode::every_step;
}

} // namespace pyrobed::particles
