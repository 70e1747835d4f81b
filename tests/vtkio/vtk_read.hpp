#pragma once
// Test helpers: read arrays back from VTK readers as exact typed copies.
#include <catch2/catch.hpp>

#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkTypeFloat32Array.h>
#include <vtkTypeFloat64Array.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt64Array.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace vtkio_test {

template <class T> struct ArrayFor;
template <> struct ArrayFor<double> { using type = vtkTypeFloat64Array; };
template <> struct ArrayFor<float> { using type = vtkTypeFloat32Array; };
template <> struct ArrayFor<std::int32_t> { using type = vtkTypeInt32Array; };
template <> struct ArrayFor<std::int64_t> { using type = vtkTypeInt64Array; };
template <> struct ArrayFor<std::uint64_t> { using type = vtkTypeUInt64Array; };

/// The values of `a` (which must exist, hold T and have `components` components), bit for bit.
template <class T> std::vector<T> values_of(vtkDataArray* a, int components) {
    REQUIRE(a != nullptr);
    vtkNew<typename ArrayFor<T>::type> ref;
    REQUIRE(a->GetDataType() == ref->GetDataType());
    REQUIRE(a->GetNumberOfComponents() == components);
    const auto n = static_cast<std::size_t>(a->GetNumberOfTuples() * components);
    std::vector<T> out(n);
    if (n > 0) std::memcpy(out.data(), a->GetVoidPointer(0), n * sizeof(T));
    return out;
}

} // namespace vtkio_test
