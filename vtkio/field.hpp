#pragma once
// Plain-data description of a VTK data array, shared by particle (point data) and grid (cell data)
// output. No VTK types here: the engine fills these from its own arrays (zero copy, the spans
// only have to outlive the write call) and vtkio turns them into VTK arrays privately.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace pyrobed::vtkio {

/// The element types a field may have. VTK XML names: Float64, Float32, Int32, Int64, UInt64.
enum class FieldType { float64, float32, int32, int64, uint64 };

/// Values of one field, tuple-major (x0 y0 z0 x1 y1 z1 ... for 3 components).
using FieldValues =
    std::variant<std::span<const double>, std::span<const float>, std::span<const std::int32_t>,
                 std::span<const std::int64_t>, std::span<const std::uint64_t>>;

/// One named data array: `values.size() == components * n_tuples`.
struct Field {
    std::string name;
    int components = 1;
    FieldValues values;
};
using PointField = Field; // per particle
using CellField = Field;  // per grid cell

/// What a parallel header (.pvtp, .pvtr) declares for each array: every piece must carry
/// exactly these arrays (name, type, components), in any order.
struct FieldDecl {
    std::string name;
    FieldType type = FieldType::float64;
    int components = 1;
    friend bool operator==(const FieldDecl&, const FieldDecl&) = default;
};

FieldType field_type(const FieldValues& values);
std::size_t field_size(const FieldValues& values); // number of scalar values
std::string_view vtk_type_name(FieldType type);    // "Float64", ...
std::vector<FieldDecl> declarations(const std::vector<Field>& fields);

/// Checks names (non-empty, unique, not "Points"), components >= 1 and sizes
/// (`values.size() == components * n_tuples`); throws InputError naming `what`, the field and the
/// sizes otherwise.
void check_fields(const std::vector<Field>& fields, std::size_t n_tuples, std::string_view what);

} // namespace pyrobed::vtkio
