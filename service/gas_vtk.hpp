#pragma once
// VTK of the gas phase (vtk/fluid.pvd + fluid_<step>.pvtr, one .vtr piece per simulation rank):
// cell data ε_f, p (Pa), ρ_f (kg/m³) and the gas velocity averaged from the faces to the cell
// centres (m/s). Written by the simulation ranks (the gas fields are not streamed as records).
#include "simulation/gas_phase.hpp"

#include <mpi.h>

#include <string>

namespace pyrobed::service {

/// Collective over the simulation ranks. Never throws: a failed write is a warning (VTK is
/// for looking, not for the run).
void write_gas_vtk(const std::string& vtk_dir, std::int64_t step, double time,
                   const simulation::GasPhase& gas, MPI_Comm comm);
/// A resumed run: drop fluid.pvd entries after `time`.
void truncate_gas_series(const std::string& vtk_dir, double time);

} // namespace pyrobed::service
