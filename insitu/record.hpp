#pragma once
// Records: the plain data the simulation hands to in-situ analysis. A record kind declares its
// fields once (name, type, components, unit); a RecordBatch holds the rows of one kind, from one
// source (simulation) rank, at one step, as structure-of-arrays columns. Batches serialize to a
// byte buffer with memcpy only (wire.hpp), so no typed access is ever misaligned.
//
// Adding a column to `status` or `gas_sample` is one line in the kind's table in record.cpp. The
// particle kinds have fixed core columns (the index constants below) followed by extra columns
// that every rank, simulation or analysis, configures once at start from the scene's particle
// field registry (configure_particle_kinds(), filled by service/record_fields.hpp): a new
// particle field reaches the records and the VTK files by its declaration alone. Both sides of
// the transport build the kinds the same way, and a layout hash in every message catches a
// mismatch.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace pyrobed::insitu {

enum class FieldType : std::uint8_t { f64, i32, i64, u64 };

std::size_t field_type_size(FieldType t);
std::string_view field_type_name(FieldType t); // "f64", "i32", ...

struct FieldSpec {
    std::string name;
    FieldType type = FieldType::f64;
    int components = 1;
    std::string unit = "-";
    friend bool operator==(const FieldSpec&, const FieldSpec&) = default;
};

/// The built-in kinds; the id travels in every message.
enum class KindId : std::int32_t {
    particle_sample = 0,
    particle_snapshot = 1,
    status = 2,
    gas_sample = 3, // field slab: the owned gas cells of one rank
    exit_event = 4, // sparse: the particles a rank removed (docs/feeding.md)
};
inline constexpr int kind_count = 5;

struct RecordKind {
    KindId id = KindId::particle_sample;
    std::string name;
    std::vector<FieldSpec> fields;
    /// true: every simulation rank sends one batch (possibly empty) at every due step, and window
    /// bookkeeping waits for all of them; false: only simulation rank 0 sends (status).
    bool every_rank = true;
    /// true (exit_event): a simulation rank sends a batch only when it has rows, at any step,
    /// to its first analysis rank; the engine adds it to the window of the next sample step
    /// (sent before that step's particle_sample, so it arrives before the window can close)
    /// and counts no deliveries.
    bool sparse = false;

    /// Index of a field, or -1.
    int find(std::string_view field) const;
    /// Index of a field; InternalError if absent.
    int index(std::string_view field) const;
    /// FNV-1a over names, types and component counts: detects sender/receiver mismatches.
    std::uint64_t layout_hash() const;
};

const RecordKind& record_kind(KindId id);
/// All kinds, indexed by id.
std::span<const RecordKind> record_kinds();

/// The extra columns of the particle kinds, after their core columns: particle fields of the
/// scene (name, type, components, unit as the field registry declares them).
struct ParticleKindColumns {
    std::vector<FieldSpec> sample;   // particle_sample: after sample_field::v
    std::vector<FieldSpec> snapshot; // particle_snapshot: after snapshot_field::omega
    friend bool operator==(const ParticleKindColumns&, const ParticleKindColumns&) = default;
};

/// Sets the extra columns of particle_sample and particle_snapshot (default: none). Call on
/// every rank at start, before any batch of these kinds exists (a batch looks its kind up by
/// id). InternalError if a name repeats or is a core column's. Not thread-safe.
void configure_particle_kinds(ParticleKindColumns extra);
/// The extra columns configured now.
const ParticleKindColumns& particle_kind_columns();

/// Configures exit_event: `enabled` (the scene feeds or removes particles: the exits task then
/// runs by default) and its extra columns after the core ones (every recorded double field of
/// the scene that no core column carries). Call on every rank at start, like
/// configure_particle_kinds().
void configure_exit_kind(bool enabled, std::vector<FieldSpec> extra);
/// Whether the scene has exit events (configure_exit_kind()).
bool exit_kind_enabled();

/// Configures status: its table in record.cpp, then (materials > 0) `particles_by_material`
/// (i64, one component per material: the owned particles summed over the simulation ranks).
/// Call on every rank at start, like configure_particle_kinds(); default: no such column.
void configure_status_kind(int materials);

/// Field indices of the built-in kinds (checked against the tables by a unit test). The extra
/// columns of the particle kinds start at `first_extra`; find them by name (kind().find()).
namespace sample_field {
inline constexpr int id = 0, material = 1, diameter = 2, x = 3, v = 4, first_extra = 5;
}
namespace snapshot_field {
inline constexpr int id = 0, material = 1, diameter = 2, x = 3, v = 4, omega = 5, first_extra = 6;
}
namespace exit_field {
inline constexpr int id = 0, material = 1, time = 2, birth_time = 3, diameter = 4, mass = 5, x = 6,
                     first_extra = 7;
}
namespace gas_sample_field {
inline constexpr int cell = 0, eps_f = 1, p = 2, T_f = 3, Y_tar = 4, Y_gas = 5, tar_cracking = 6;
}
namespace status_field {
inline constexpr int step = 0, time = 1, wall_s = 2, particle_steps_per_s = 3, particles = 4,
                     imbalance = 5, max_overlap_ratio = 6;
}

using Column = std::variant<std::vector<double>, std::vector<std::int32_t>,
                            std::vector<std::int64_t>, std::vector<std::uint64_t>>;

/// The rows of one kind from one source rank at one step. Column f has size() * components values
/// (row-major: component c of row i at [i * components + c]).
class RecordBatch {
public:
    RecordBatch() = default;
    RecordBatch(KindId kind, std::int64_t step, double time, int source, std::size_t rows = 0);

    KindId kind_id() const { return m_kind; }
    const RecordKind& kind() const { return record_kind(m_kind); }
    std::int64_t step() const { return m_step; }
    double time() const { return m_time; }
    int source() const { return m_source; }
    std::size_t size() const { return m_rows; }
    bool empty() const { return m_rows == 0; }

    /// Rows are value-initialised (zeros).
    void resize(std::size_t rows);

    /// Typed column access; InternalError if T does not match the field's type.
    template <class T> std::span<T> column(int field) {
        auto* v = std::get_if<std::vector<T>>(&m_columns.at(static_cast<std::size_t>(field)));
        if (v == nullptr) type_mismatch(field);
        return {v->data(), v->size()};
    }
    template <class T> std::span<const T> column(int field) const {
        const auto* v = std::get_if<std::vector<T>>(&m_columns.at(static_cast<std::size_t>(field)));
        if (v == nullptr) type_mismatch(field);
        return {v->data(), v->size()};
    }
    template <class T> std::span<T> column(std::string_view field) {
        return column<T>(kind().index(field));
    }
    template <class T> std::span<const T> column(std::string_view field) const {
        return column<T>(kind().index(field));
    }

    const std::vector<Column>& columns() const { return m_columns; }
    std::vector<Column>& columns() { return m_columns; }

    /// Appends row `row` of `other` (same kind).
    void append_row(const RecordBatch& other, std::size_t row);

private:
    [[noreturn]] void type_mismatch(int field) const;

    KindId m_kind = KindId::particle_sample;
    std::int64_t m_step = 0;
    double m_time = 0.0;
    int m_source = 0;
    std::size_t m_rows = 0;
    std::vector<Column> m_columns;
};

/// All rows of `parts` (same kind and step) in ascending order of the u64 field `id_field`; the
/// result has source `source`. Used by the VTK snapshot so that a piece does not depend on the
/// order in which the parts arrived.
RecordBatch merge_sorted_by_id(std::span<const RecordBatch> parts, int id_field, int source);

} // namespace pyrobed::insitu
