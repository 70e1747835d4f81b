#pragma once
// Private to vtkio (includes VTK): plain-data fields to VTK arrays and the XML writer settings.
#include "vtkio/field.hpp"

#include <vtkDataArray.h>
#include <vtkSmartPointer.h>
#include <vtkXMLWriter.h>

#include <string>

namespace pyrobed::vtkio::detail {

/// A VTK array viewing `values` without a copy (VTK never frees or writes it; the array must not
/// outlive the span's storage).
vtkSmartPointer<vtkDataArray> view_array(const std::string& name, int components,
                                         const FieldValues& values);

/// Appended raw binary, ZLib, 64-bit headers, then Write() into PATH.tmp and rename: an existing
/// piece is always complete. Throws std::runtime_error naming the path.
void write_with(vtkXMLWriter& writer, const std::string& path);

} // namespace pyrobed::vtkio::detail
