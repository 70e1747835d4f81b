#include "insitu/record.hpp"

#include <algorithm>
#include <numeric>

#include "base/error.hpp"

namespace pyrobed::insitu {

std::size_t field_type_size(FieldType t) {
    switch (t) {
    case FieldType::f64:
        return sizeof(double);
    case FieldType::i32:
        return sizeof(std::int32_t);
    case FieldType::i64:
        return sizeof(std::int64_t);
    case FieldType::u64:
        return sizeof(std::uint64_t);
    }
    throw InternalError("unknown field type");
}

std::string_view field_type_name(FieldType t) {
    switch (t) {
    case FieldType::f64:
        return "f64";
    case FieldType::i32:
        return "i32";
    case FieldType::i64:
        return "i64";
    case FieldType::u64:
        return "u64";
    }
    throw InternalError("unknown field type");
}

namespace {

using enum FieldType;

// The particle kinds' core columns, one line per field. Keep the index constants in record.hpp
// in step; the configured extra columns follow them (configure_particle_kinds()).
std::vector<FieldSpec> particle_core(KindId id) {
    std::vector<FieldSpec> f = {{"id", u64, 1, "-"},
                                {"material", i32, 1, "-"},
                                {"diameter", f64, 1, "m"},
                                {"x", f64, 3, "m"},
                                {"v", f64, 3, "m/s"}};
    if (id == KindId::particle_snapshot) f.push_back({"omega", f64, 3, "rad/s"});
    return f;
}

RecordKind particle_kind(KindId id, const std::vector<FieldSpec>& extra) {
    RecordKind k{id, id == KindId::particle_sample ? "particle_sample" : "particle_snapshot",
                 particle_core(id), true};
    for (const FieldSpec& f : extra) {
        PYROBED_VERIFY(k.find(f.name) < 0, "record kind '" << k.name << "': extra column '"
                                                           << f.name << "' given twice or is a "
                                                           << "core column");
        PYROBED_VERIFY(f.components >= 1, "record kind '" << k.name << "': extra column '" << f.name
                                                          << "' has " << f.components
                                                          << " components");
        k.fields.push_back(f);
    }
    return k;
}

// One row per removed particle (docs/feeding.md); the configured extra columns follow.
RecordKind exit_kind(const std::vector<FieldSpec>& extra) {
    RecordKind k{KindId::exit_event,
                 "exit_event",
                 {{"id", u64, 1, "-"},
                  {"material", i32, 1, "-"},
                  {"time", f64, 1, "s"},
                  {"birth_time", f64, 1, "s"},
                  {"diameter", f64, 1, "m"},
                  {"mass", f64, 1, "kg"},
                  {"x", f64, 3, "m"}},
                 false,
                 true};
    for (const FieldSpec& f : extra) {
        PYROBED_VERIFY(k.find(f.name) < 0, "record kind 'exit_event': extra column '"
                                               << f.name << "' given twice or is a core column");
        k.fields.push_back(f);
    }
    return k;
}

bool& exit_enabled() {
    static bool e = false;
    return e;
}

// The kinds, one line per field.
std::vector<RecordKind> make_kinds() {
    std::vector<RecordKind> k(kind_count);
    k[0] = particle_kind(KindId::particle_sample, {});
    k[1] = particle_kind(KindId::particle_snapshot, {});
    // One row from simulation rank 0. Add health indicators here (one line each).
    k[2] = {KindId::status,
            "status",
            {{"step", i64, 1, "-"},
             {"time", f64, 1, "s"},
             {"wall_s", f64, 1, "s"},
             {"particle_steps_per_s", f64, 1, "1/s"},
             {"particles", i64, 1, "-"},
             {"imbalance", f64, 1, "-"},
             {"max_overlap_ratio", f64, 1, "-"},
             {"analysis_waits", i64, 1, "-"},
             {"analysis_wait_s", f64, 1, "s"},
             {"checkpoint_step", i64, 1, "-"},
             {"steps_per_s", f64, 1, "1/s"},
             {"dt", f64, 1, "s"},
             {"state", i64, 1, "-"},
             // the budget of the latest thermo line (scenes with a budget: budget.csv's line;
             // budget_step -1: none), and the particles removed so far (-1: not counted)
             {"budget_step", i64, 1, "-"},
             {"budget_time", f64, 1, "s"},
             {"yield_char", f64, 1, "-"},
             {"yield_tar", f64, 1, "-"},
             {"yield_gas", f64, 1, "-"},
             {"unconverted", f64, 1, "-"},
             {"initial_solid", f64, 1, "kg"},
             {"fed", f64, 1, "kg"},
             {"exited", f64, 1, "kg"},
             {"tar_out", f64, 1, "kg"},
             {"gas_out", f64, 1, "kg"},
             {"tar_out_rate", f64, 1, "kg/s"},
             {"gas_out_rate", f64, 1, "kg/s"},
             {"exited_particles", i64, 1, "-"}},
            false};
    // Field slab: one row per owned gas cell, `cell` = i + nx (j + ny k) in the global grid.
    // Add gas fields here (one line each; e.g. tar mass fraction with the species equations).
    k[3] = {KindId::gas_sample,
            "gas_sample",
            {{"cell", i64, 1, "-"},
             {"eps_f", f64, 1, "-"},
             {"p", f64, 1, "Pa"},
             {"T_f", f64, 1, "K"},                 // the cell's temperature (isothermal: the gas's)
             {"Y_tar", f64, 1, "-"},               // tar mass fraction (no species: 0)
             {"Y_gas", f64, 1, "-"},               // permanent-gas mass fraction (no species: 0)
             {"tar_cracking", f64, 1, "kg/m3/s"}}, // tar → gas rate of the last fluid step
            true};
    k[4] = exit_kind({});
    return k;
}

std::vector<RecordKind>& kinds() {
    static std::vector<RecordKind> k = make_kinds();
    return k;
}

ParticleKindColumns& extra_columns() {
    static ParticleKindColumns c;
    return c;
}

Column make_column(FieldType t) {
    switch (t) {
    case f64:
        return std::vector<double>{};
    case i32:
        return std::vector<std::int32_t>{};
    case i64:
        return std::vector<std::int64_t>{};
    case u64:
        return std::vector<std::uint64_t>{};
    }
    throw InternalError("unknown field type");
}

} // namespace

int RecordKind::find(std::string_view field) const {
    for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i].name == field) return static_cast<int>(i);
    return -1;
}

int RecordKind::index(std::string_view field) const {
    const int i = find(field);
    PYROBED_VERIFY(i >= 0, "record kind '" << name << "' has no field '" << field << "'");
    return i;
}

std::uint64_t RecordKind::layout_hash() const {
    std::uint64_t h = 14695981039346656037ull;
    auto mix = [&h](std::uint64_t byte) {
        h ^= byte;
        h *= 1099511628211ull;
    };
    for (const FieldSpec& f : fields) {
        for (char c : f.name) mix(static_cast<unsigned char>(c));
        mix(0xffu);
        mix(static_cast<std::uint64_t>(f.type));
        mix(static_cast<std::uint64_t>(f.components));
    }
    return h;
}

void configure_particle_kinds(ParticleKindColumns extra) {
    // build both first: a bad column leaves the kinds as they were
    RecordKind sample = particle_kind(KindId::particle_sample, extra.sample);
    RecordKind snapshot = particle_kind(KindId::particle_snapshot, extra.snapshot);
    kinds()[static_cast<std::size_t>(KindId::particle_sample)] = std::move(sample);
    kinds()[static_cast<std::size_t>(KindId::particle_snapshot)] = std::move(snapshot);
    extra_columns() = std::move(extra);
}

const ParticleKindColumns& particle_kind_columns() {
    return extra_columns();
}

void configure_status_kind(int materials) {
    PYROBED_VERIFY(materials >= 0, "status kind: " << materials << " materials");
    RecordKind k = make_kinds()[static_cast<std::size_t>(KindId::status)];
    if (materials > 0) k.fields.push_back({"particles_by_material", i64, materials, "-"});
    kinds()[static_cast<std::size_t>(KindId::status)] = std::move(k);
}

void configure_exit_kind(bool enabled, std::vector<FieldSpec> extra) {
    RecordKind k = exit_kind(extra);
    kinds()[static_cast<std::size_t>(KindId::exit_event)] = std::move(k);
    exit_enabled() = enabled;
}

bool exit_kind_enabled() {
    return exit_enabled();
}

const RecordKind& record_kind(KindId id) {
    const auto i = static_cast<std::size_t>(id);
    PYROBED_VERIFY(i < kinds().size(), "unknown record kind id " << i);
    return kinds()[i];
}

std::span<const RecordKind> record_kinds() {
    return kinds();
}

RecordBatch::RecordBatch(KindId kind, std::int64_t step, double time, int source, std::size_t rows)
    : m_kind(kind)
    , m_step(step)
    , m_time(time)
    , m_source(source) {
    for (const FieldSpec& f : record_kind(kind).fields) m_columns.push_back(make_column(f.type));
    resize(rows);
}

void RecordBatch::resize(std::size_t rows) {
    const auto& fields = kind().fields;
    for (std::size_t f = 0; f < fields.size(); ++f) {
        const auto n = rows * static_cast<std::size_t>(fields[f].components);
        std::visit([n](auto& v) { v.resize(n); }, m_columns[f]);
    }
    m_rows = rows;
}

void RecordBatch::append_row(const RecordBatch& other, std::size_t row) {
    PYROBED_VERIFY(other.m_kind == m_kind, "append_row across kinds");
    const auto& fields = kind().fields;
    for (std::size_t f = 0; f < fields.size(); ++f) {
        const auto c = static_cast<std::size_t>(fields[f].components);
        std::visit(
            [&](auto& dst) {
                using V = std::decay_t<decltype(dst)>;
                const auto& src = std::get<V>(other.m_columns[f]);
                dst.insert(dst.end(), src.begin() + static_cast<std::ptrdiff_t>(row * c),
                           src.begin() + static_cast<std::ptrdiff_t>((row + 1) * c));
            },
            m_columns[f]);
    }
    ++m_rows;
}

void RecordBatch::type_mismatch(int field) const {
    const auto& f = kind().fields.at(static_cast<std::size_t>(field));
    throw InternalError("record field " + kind().name + "." + f.name + " is " +
                        std::string(field_type_name(f.type)) + ", accessed with another type");
}

RecordBatch merge_sorted_by_id(std::span<const RecordBatch> parts, int id_field, int source) {
    PYROBED_VERIFY(!parts.empty(), "merge of no batches");
    const RecordBatch& first = parts.front();
    struct Ref {
        std::uint64_t id;
        std::size_t part, row;
    };
    std::vector<Ref> refs;
    for (std::size_t p = 0; p < parts.size(); ++p) {
        PYROBED_VERIFY(parts[p].kind_id() == first.kind_id() && parts[p].step() == first.step(),
                       "merging batches of different kinds or steps");
        auto ids = parts[p].column<std::uint64_t>(id_field);
        for (std::size_t i = 0; i < parts[p].size(); ++i) refs.push_back({ids[i], p, i});
    }
    std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
        return a.id != b.id ? a.id < b.id : (a.part != b.part ? a.part < b.part : a.row < b.row);
    });
    // Gather column by column (one type dispatch per column, not per row).
    RecordBatch out(first.kind_id(), first.step(), first.time(), source, refs.size());
    const auto& fields = first.kind().fields;
    for (std::size_t f = 0; f < fields.size(); ++f) {
        const auto c = static_cast<std::size_t>(fields[f].components);
        std::visit(
            [&](auto& dst) {
                using V = std::decay_t<decltype(dst)>;
                for (std::size_t k = 0; k < refs.size(); ++k) {
                    const auto& src = std::get<V>(parts[refs[k].part].columns()[f]);
                    std::copy_n(src.begin() + static_cast<std::ptrdiff_t>(refs[k].row * c), c,
                                dst.begin() + static_cast<std::ptrdiff_t>(k * c));
                }
            },
            out.columns()[f]);
    }
    return out;
}

} // namespace pyrobed::insitu
