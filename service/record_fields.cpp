#include "service/record_fields.hpp"

#include "base/error.hpp"
#include "simulation/scene_fields.hpp"

#include <algorithm>
#include <type_traits>
#include <variant>

namespace pyrobed::service {

using insitu::FieldSpec;
using insitu::FieldType;
using insitu::KindId;

namespace {

/// The registry name of the particle core's fields and the core column that carries each (the
/// same table for both kinds; omega is in particle_snapshot only).
struct Covered {
    const char* field;
    const char* column;
};
constexpr Covered covered[] = {{"id", "id"},           {"material", "material"},
                               {"radius", "diameter"}, {"position", "x"},
                               {"velocity", "v"},      {"angular_velocity", "omega"}};

/// A column for a registry field: its element type and component count.
FieldSpec column_for(const particles::FieldEntry& f) {
    return std::visit(
        [&](auto* vec) -> FieldSpec {
            using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
            if constexpr (std::is_same_v<T, double>)
                return {f.info.name, FieldType::f64, 1, f.info.unit};
            else if constexpr (std::is_same_v<T, Vec3>)
                return {f.info.name, FieldType::f64, 3, f.info.unit};
            else if constexpr (std::is_same_v<T, std::int32_t>)
                return {f.info.name, FieldType::i32, 1, f.info.unit};
            else
                return {f.info.name, FieldType::u64, 1, f.info.unit};
        },
        f.data);
}

} // namespace

std::optional<std::string> core_column(KindId kind, const std::string& field) {
    const insitu::RecordKind& k = insitu::record_kind(kind);
    for (const Covered& c : covered) {
        const int at = k.find(c.column);
        if (field == c.field && at >= 0 &&
            at < (kind == KindId::particle_sample ? insitu::sample_field::first_extra
                                                  : insitu::snapshot_field::first_extra))
            return std::string(c.column);
    }
    return std::nullopt;
}

insitu::ParticleKindColumns particle_record_columns(const particles::ParticleStore& p) {
    insitu::ParticleKindColumns out;
    for (const auto& f : p.fields()) {
        if (f.info.recorded && !core_column(KindId::particle_sample, f.info.name))
            out.sample.push_back(column_for(f));
        if (f.info.exported && !core_column(KindId::particle_snapshot, f.info.name))
            out.snapshot.push_back(column_for(f));
    }
    return out;
}

insitu::ParticleKindColumns particle_record_columns(const simulation::Case& c) {
    particles::ParticleStore scratch;
    simulation::declare_scene_fields(scratch, c);
    return particle_record_columns(scratch);
}

void configure_particle_records(const simulation::Case& c) {
    insitu::configure_particle_kinds(particle_record_columns(c));
    particles::ParticleStore scratch;
    simulation::declare_scene_fields(scratch, c);
    insitu::configure_exit_kind(!c.feeders.empty() || c.removal.any(),
                                exit_record_columns(scratch));
}

std::vector<FieldSpec> exit_record_columns(const particles::ParticleStore& p) {
    const insitu::RecordKind core = insitu::record_kind(KindId::exit_event);
    std::vector<FieldSpec> out;
    for (const auto& f : p.fields()) {
        if (!f.info.recorded || !std::holds_alternative<std::vector<double>*>(f.data)) continue;
        const int at = core.find(f.info.name);
        if (at >= 0 && at < insitu::exit_field::first_extra) continue; // birth_time
        out.push_back(column_for(f));
    }
    return out;
}

insitu::RecordBatch exit_batch(const std::vector<simulation::ExitEvent>& events,
                               const std::vector<std::string>& recorded_names, std::int64_t step,
                               double time, int source) {
    insitu::RecordBatch b(KindId::exit_event, step, time, source, events.size());
    namespace ef = insitu::exit_field;
    auto id = b.column<std::uint64_t>(ef::id);
    auto mat = b.column<std::int32_t>(ef::material);
    auto t = b.column<double>(ef::time);
    auto birth = b.column<double>(ef::birth_time);
    auto dia = b.column<double>(ef::diameter);
    auto mass = b.column<double>(ef::mass);
    auto x = b.column<double>(ef::x);
    for (std::size_t i = 0; i < events.size(); ++i) {
        const auto& e = events[i];
        id[i] = e.id;
        mat[i] = e.material;
        t[i] = e.time;
        birth[i] = e.birth_time;
        dia[i] = e.diameter;
        mass[i] = e.mass;
        for (int d = 0; d < 3; ++d) x[3 * i + static_cast<std::size_t>(d)] = e.x[d];
    }
    const auto& fields = b.kind().fields;
    for (int c = ef::first_extra; c < static_cast<int>(fields.size()); ++c) {
        const auto& name = fields[static_cast<std::size_t>(c)].name;
        const auto it = std::find(recorded_names.begin(), recorded_names.end(), name);
        PYROBED_VERIFY(it != recorded_names.end(),
                       "exit_event column '" << name << "': not a recorded field of the events");
        const auto k = static_cast<std::size_t>(it - recorded_names.begin());
        auto col = b.column<double>(c);
        for (std::size_t i = 0; i < events.size(); ++i) col[i] = events[i].recorded.at(k);
    }
    return b;
}

void fill_extra_columns(const particles::ParticleStore& p, insitu::RecordBatch& b) {
    const auto& fields = b.kind().fields;
    const int first = b.kind_id() == KindId::particle_sample ? insitu::sample_field::first_extra
                                                             : insitu::snapshot_field::first_extra;
    const std::size_t n = b.size();
    PYROBED_VERIFY(n <= p.n_owned(),
                   "record batch of " << n << " rows for " << p.n_owned() << " owned particles");
    for (int c = first; c < static_cast<int>(fields.size()); ++c) {
        const auto& spec = fields[static_cast<std::size_t>(c)];
        const particles::FieldEntry* f = p.field(spec.name);
        PYROBED_VERIFY(f != nullptr, "record column '" << spec.name << "' of " << b.kind().name
                                                       << ": no such particle field");
        PYROBED_VERIFY(column_for(*f).type == spec.type &&
                           column_for(*f).components == spec.components,
                       "record column '" << spec.name << "' does not match its particle field");
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                if constexpr (std::is_same_v<T, Vec3>) {
                    auto dst = b.column<double>(c);
                    for (std::size_t i = 0; i < n; ++i)
                        for (int d = 0; d < 3; ++d)
                            dst[3 * i + static_cast<std::size_t>(d)] = (*vec)[i][d];
                } else {
                    auto dst = b.column<T>(c);
                    std::copy_n(vec->begin(), n, dst.begin());
                }
            },
            f->data);
    }
}

} // namespace pyrobed::service
