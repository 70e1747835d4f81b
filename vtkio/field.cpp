#include "vtkio/field.hpp"

#include "base/error.hpp"

#include <set>

namespace pyrobed::vtkio {

FieldType field_type(const FieldValues& values) {
    // The variant's alternatives are listed in FieldType's order.
    return static_cast<FieldType>(values.index());
}

std::size_t field_size(const FieldValues& values) {
    return std::visit([](const auto& s) { return s.size(); }, values);
}

std::string_view vtk_type_name(FieldType type) {
    switch (type) {
    case FieldType::float64:
        return "Float64";
    case FieldType::float32:
        return "Float32";
    case FieldType::int32:
        return "Int32";
    case FieldType::int64:
        return "Int64";
    case FieldType::uint64:
        return "UInt64";
    }
    throw InternalError("vtkio: unknown FieldType");
}

std::vector<FieldDecl> declarations(const std::vector<Field>& fields) {
    std::vector<FieldDecl> out;
    out.reserve(fields.size());
    for (const Field& f : fields) out.push_back({f.name, field_type(f.values), f.components});
    return out;
}

void check_fields(const std::vector<Field>& fields, std::size_t n_tuples, std::string_view what) {
    std::set<std::string> seen;
    for (const Field& f : fields) {
        const std::string where = std::string(what) + ": field '" + f.name + "'";
        if (f.name.empty()) throw InputError(std::string(what) + ": a field has an empty name");
        if (f.name == "Points")
            throw InputError(where + ": the name is reserved for the positions");
        if (!seen.insert(f.name).second) throw InputError(where + " appears twice");
        if (f.components < 1)
            throw InputError(where + " has " + std::to_string(f.components) +
                             " components (must be >= 1)");
        const std::size_t expected = static_cast<std::size_t>(f.components) * n_tuples;
        if (field_size(f.values) != expected)
            throw InputError(where + " has " + std::to_string(field_size(f.values)) +
                             " values, expected " + std::to_string(f.components) +
                             " components x " + std::to_string(n_tuples) +
                             " tuples = " + std::to_string(expected));
    }
}

} // namespace pyrobed::vtkio
