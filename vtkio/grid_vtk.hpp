#pragma once
// Fluid-grid output for ParaView: one rectilinear .vtr piece per simulation rank
// (vtkXMLRectilinearGridWriter, appended raw binary, ZLib) with cell data, and one .pvtr per step.
// Layout like the particles: vtk/fluid_<step>.pvtr, vtk/fluid_<step>/piece_<k>.vtr, fluid.pvd.
//
// Extents are in global node indices: a block of nx x ny x nz cells starting at global cell
// (i0, j0, k0) has extent {i0, i0+nx, j0, j0+ny, k0, k0+nz} and nx+1, ny+1, nz+1 node
// coordinates. Neighbouring pieces share their boundary nodes (VTK's convention), so the
// pieces tile the whole extent without gaps.
#include "vtkio/field.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pyrobed::vtkio {

using Extent = std::array<int, 6>; // i_lo i_hi j_lo j_hi k_lo k_hi (node indices, inclusive)

/// One rank's block: node coordinates per axis and cell fields, cells ordered x fastest, then y,
/// then z (VTK's order), values tuple-major.
struct GridPiece {
    Extent extent{};
    std::array<std::span<const double>, 3> coords; // sizes = extent[2a+1] - extent[2a] + 1 [m]
    std::vector<CellField> cell_fields;
    std::size_t n_cells() const;
};

/// Writes one .vtr piece (creating the parent directory). Errors as write_particle_piece.
void write_grid_piece(const std::string& path, const GridPiece& piece);

struct GridPieceRef {
    std::string source; // relative to the .pvtr's directory
    Extent extent{};
};

/// Writes the .pvtr header (atomically) for pieces that tile `whole_extent`.
void write_grid_pvtr(const std::string& path, const Extent& whole_extent,
                     const std::vector<GridPieceRef>& pieces, const std::vector<FieldDecl>& fields);

std::string grid_pvtr_path(const std::string& dir, std::int64_t step);
std::string grid_piece_source(std::int64_t step, int piece);
std::string grid_piece_path(const std::string& dir, std::int64_t step, int piece);

} // namespace pyrobed::vtkio
