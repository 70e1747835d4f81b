#pragma once
// ParticleStore: structure of arrays, owned particles [0, n_owned) first, then ghosts
// [n_owned, n_local). One field registry (ARCHITECTURE.md §4) says for every field whether it
// migrates, goes to ghosts (once when ghosts are built, or every step), is checkpointed, exported
// to VTK and offered to analysis records, and what a checkpoint written before the field existed
// gives it; migration, ghost exchange, sorting, checkpoints, VTK and records all iterate the
// registry. The particle core's own fields are members declared in the constructor; every other
// module declares its fields with declare<T>() (coupling::ParticleFields,
// thermal::ParticleFields, ...), so a new field is one declaration in the module that owns it.
#include "base/vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace pyrobed::particles {

/// How a field reaches the ghosts: not at all; when they are built; at every step; or when
/// built and at the next step after the module that owns the field changed it
/// (GhostPlan::update(p, true)), for fields that change only at some steps (T_p, and radius and
/// mass in reactive scenes): the same values as every_step at a fraction of the traffic.
enum class GhostMode { none, at_build, every_step, when_changed };

struct FieldInfo {
    std::string name;
    std::string unit;
    bool migrates = true;
    GhostMode ghost = GhostMode::none;
    bool checkpointed = true;
    bool exported = false; // written to the VTK particle files
    bool recorded = false; // offered to the analysis records (particle samples)
    /// The value a field takes when it is loaded from a checkpoint written before the field
    /// existed: set only where one is physically meaningful (an accumulator that starts at
    /// zero); otherwise such a checkpoint is refused with a message naming the field.
    std::optional<double> restart_default{};
    std::string owner = "particles"; // the module that declared it (for messages and docs)
};

using FieldData = std::variant<std::vector<double>*, std::vector<Vec3>*,
                               std::vector<std::uint64_t>*, std::vector<std::int32_t>*>;

struct FieldEntry {
    FieldInfo info;
    FieldData data;
};

/// A typed handle of a declared field: store[handle] is its vector.
template <class T> struct FieldId {
    std::uint32_t index = ~0u; // position in the registry
    bool valid() const { return index != ~0u; }
};

class ParticleStore {
public:
    /// The particle core's fields (below); modules add theirs with declare().
    ParticleStore();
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
    /// Declare a module's field (before particles are added, or at any time: existing
    /// particles get zeros). InternalError if the name is taken.
    template <class T> FieldId<T> declare(FieldInfo info);
    /// The vector of a declared field.
    template <class T> std::vector<T>& operator[](FieldId<T> f) {
        return *std::get<std::vector<T>*>(m_fields.at(f.index).data);
    }
    template <class T> const std::vector<T>& operator[](FieldId<T> f) const {
        return *std::get<std::vector<T>*>(m_fields.at(f.index).data);
    }
    /// The handle of a declared field of type T; InternalError if absent or of another type.
    template <class T> FieldId<T> id_of(const std::string& name) const;
    bool has(const std::string& name) const { return field(name) != nullptr; }
    /// Change when a declared field (a core one too) goes to ghosts, e.g. radius and mass
    /// every step in a scene whose particles shrink (both ranks of a cross-rank pair then see
    /// the same size). Call before ghosts are built; InternalError for an unknown name.
    void set_ghost_mode(const std::string& name, GhostMode mode);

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
    [[noreturn]] void field_error(const std::string& what) const;

    std::vector<FieldEntry> m_fields;
    // the declared fields' vectors (a deque keeps their addresses when more are declared)
    std::deque<std::vector<double>> m_f64;
    std::deque<std::vector<Vec3>> m_vec3;
    std::deque<std::vector<std::uint64_t>> m_u64;
    std::deque<std::vector<std::int32_t>> m_i32;
    template <class T> std::deque<std::vector<T>>& storage() {
        if constexpr (std::is_same_v<T, double>)
            return m_f64;
        else if constexpr (std::is_same_v<T, Vec3>)
            return m_vec3;
        else if constexpr (std::is_same_v<T, std::uint64_t>)
            return m_u64;
        else
            return m_i32;
    }
    std::size_t m_owned = 0;
};

template <class T> FieldId<T> ParticleStore::declare(FieldInfo info) {
    if (field(info.name) != nullptr) field_error("field '" + info.name + "' declared twice");
    auto& vec = storage<T>().emplace_back(n_local());
    m_fields.push_back({std::move(info), &vec});
    return {static_cast<std::uint32_t>(m_fields.size() - 1)};
}

template <class T> FieldId<T> ParticleStore::id_of(const std::string& name) const {
    for (std::size_t k = 0; k < m_fields.size(); ++k)
        if (m_fields[k].info.name == name) {
            if (!std::holds_alternative<std::vector<T>*>(m_fields[k].data))
                field_error("field '" + name + "' has another type");
            return {static_cast<std::uint32_t>(k)};
        }
    field_error("no field '" + name + "' (not declared by this scene's modules)");
}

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
inline bool ghost_every_step_or_changed(const FieldInfo& f) {
    return f.ghost == GhostMode::every_step || f.ghost == GhostMode::when_changed;
}

} // namespace pyrobed::particles
