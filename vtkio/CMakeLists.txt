# VTK output for ParaView. VTK stays private: the public headers are plain data, so nothing else
# in pyrobed includes a VTK header or links VTK directly.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

add_library(pyrobed_vtkio
  field.cpp
  files.cpp
  vtk_arrays.cpp
  particle_vtk.cpp
  grid_vtk.cpp
  pvd_series.cpp)
add_library(pyrobed::vtkio ALIAS pyrobed_vtkio)
target_include_directories(pyrobed_vtkio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(pyrobed_vtkio PUBLIC pyrobed::base
  PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML pyrobed_warnings)
