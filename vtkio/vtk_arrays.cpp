#include "vtkio/vtk_arrays.hpp"

#include "vtkio/files.hpp"

#include <vtkTypeFloat32Array.h>
#include <vtkTypeFloat64Array.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt64Array.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace pyrobed::vtkio::detail {
namespace {

template <class T> struct VtkArrayFor;
template <> struct VtkArrayFor<double> { using type = vtkTypeFloat64Array; };
template <> struct VtkArrayFor<float> { using type = vtkTypeFloat32Array; };
template <> struct VtkArrayFor<std::int32_t> { using type = vtkTypeInt32Array; };
template <> struct VtkArrayFor<std::int64_t> { using type = vtkTypeInt64Array; };
template <> struct VtkArrayFor<std::uint64_t> { using type = vtkTypeUInt64Array; };

template <class T>
vtkSmartPointer<vtkDataArray> view(const std::string& name, int components,
                                   std::span<const T> values) {
    using Array = typename VtkArrayFor<T>::type;
    using Value = typename Array::ValueType;
    static_assert(sizeof(Value) == sizeof(T) && std::is_signed_v<Value> == std::is_signed_v<T> &&
                  std::is_floating_point_v<Value> == std::is_floating_point_v<T>);
    auto array = vtkSmartPointer<Array>::New();
    array->SetName(name.c_str());
    array->SetNumberOfComponents(components);
    if (values.empty()) {
        array->SetNumberOfTuples(0);
    } else {
        // save = 1: VTK does not own (free) the memory; the writers only read it.
        array->SetArray(reinterpret_cast<Value*>(const_cast<T*>(values.data())),
                        static_cast<vtkIdType>(values.size()), 1);
    }
    return array;
}

} // namespace

vtkSmartPointer<vtkDataArray> view_array(const std::string& name, int components,
                                         const FieldValues& values) {
    return std::visit([&](const auto& s) { return view(name, components, s); }, values);
}

void write_with(vtkXMLWriter& writer, const std::string& path) {
    create_parent_directory(path);
    const std::string tmp = path + ".tmp";
    writer.SetFileName(tmp.c_str());
    writer.SetDataModeToAppended();
    writer.EncodeAppendedDataOff(); // raw binary, not base64
    writer.SetCompressorTypeToZLib();
    writer.SetHeaderTypeToUInt64(); // pieces above 4 GiB stay valid
    errno = 0;
    if (writer.Write() != 1 || writer.GetErrorCode() != 0) {
        // vtkErrorCode's names live in another VTK module; the system error says more anyway.
        const int err = errno;
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot write VTK file " + path + " (VTK error code " +
                                 std::to_string(writer.GetErrorCode()) +
                                 (err != 0 ? std::string(", ") + std::strerror(err) : "") + ")");
    }
    rename_file(tmp, path);
}

} // namespace pyrobed::vtkio::detail
