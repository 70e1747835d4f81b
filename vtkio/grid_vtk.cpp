#include "vtkio/grid_vtk.hpp"

#include "base/error.hpp"
#include "vtkio/files.hpp"
#include "vtkio/particle_vtk.hpp"
#include "vtkio/vtk_arrays.hpp"

#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLRectilinearGridWriter.h>

#include <algorithm>
#include <sstream>

namespace pyrobed::vtkio {
namespace {

void check_extent(const Extent& e, const std::string& what) {
    for (int a = 0; a < 3; ++a)
        if (e[2 * a + 1] < e[2 * a])
            throw InputError(what + ": extent axis " + std::to_string(a) + " is [" +
                             std::to_string(e[2 * a]) + ", " + std::to_string(e[2 * a + 1]) +
                             "] (high < low)");
}

std::string extent_text(const Extent& e) {
    std::ostringstream os;
    for (int i = 0; i < 6; ++i) os << (i ? " " : "") << e[i];
    return os.str();
}

} // namespace

std::size_t GridPiece::n_cells() const {
    std::size_t n = 1;
    for (int a = 0; a < 3; ++a)
        n *= static_cast<std::size_t>(std::max(extent[2 * a + 1] - extent[2 * a], 0));
    return n;
}

void write_grid_piece(const std::string& path, const GridPiece& piece) {
    const std::string what = "VTK grid piece " + path;
    check_extent(piece.extent, what);
    static const char* const axis = "xyz";
    for (int a = 0; a < 3; ++a) {
        const auto nodes =
            static_cast<std::size_t>(piece.extent[2 * a + 1] - piece.extent[2 * a]) + 1;
        if (piece.coords[a].size() != nodes)
            throw InputError(what + ": " + std::to_string(piece.coords[a].size()) + " " + axis[a] +
                             " coordinates, the extent needs " + std::to_string(nodes));
    }
    check_fields(piece.cell_fields, piece.n_cells(), what);

    vtkNew<vtkRectilinearGrid> grid;
    grid->SetExtent(const_cast<int*>(piece.extent.data()));
    grid->SetXCoordinates(detail::view_array("x", 1, piece.coords[0]));
    grid->SetYCoordinates(detail::view_array("y", 1, piece.coords[1]));
    grid->SetZCoordinates(detail::view_array("z", 1, piece.coords[2]));
    for (const CellField& f : piece.cell_fields)
        grid->GetCellData()->AddArray(detail::view_array(f.name, f.components, f.values));

    vtkNew<vtkXMLRectilinearGridWriter> writer;
    writer->SetInputData(grid);
    detail::write_with(*writer, path);
}

void write_grid_pvtr(const std::string& path, const Extent& whole_extent,
                     const std::vector<GridPieceRef>& pieces,
                     const std::vector<FieldDecl>& fields) {
    using detail::xml_escape;
    const std::string what = "VTK header " + path;
    check_extent(whole_extent, what);
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"PRectilinearGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n"
       << "  <PRectilinearGrid WholeExtent=\"" << extent_text(whole_extent)
       << "\" GhostLevel=\"0\">\n"
          "    <PCellData>\n";
    for (const FieldDecl& f : fields) {
        if (f.components < 1)
            throw InputError(what + ": field '" + f.name + "' has " + std::to_string(f.components) +
                             " components (must be >= 1)");
        os << "      <PDataArray type=\"" << vtk_type_name(f.type) << "\" Name=\""
           << xml_escape(f.name) << "\" NumberOfComponents=\"" << f.components << "\"/>\n";
    }
    os << "    </PCellData>\n"
          "    <PCoordinates>\n"
          "      <PDataArray type=\"Float64\" Name=\"x\" NumberOfComponents=\"1\"/>\n"
          "      <PDataArray type=\"Float64\" Name=\"y\" NumberOfComponents=\"1\"/>\n"
          "      <PDataArray type=\"Float64\" Name=\"z\" NumberOfComponents=\"1\"/>\n"
          "    </PCoordinates>\n";
    for (const GridPieceRef& p : pieces) {
        check_extent(p.extent, what + " piece " + p.source);
        for (int a = 0; a < 3; ++a)
            if (p.extent[2 * a] < whole_extent[2 * a] ||
                p.extent[2 * a + 1] > whole_extent[2 * a + 1])
                throw InputError(what + ": piece " + p.source + " extent " + extent_text(p.extent) +
                                 " is outside the whole extent " + extent_text(whole_extent));
        os << "    <Piece Extent=\"" << extent_text(p.extent) << "\" Source=\""
           << xml_escape(p.source) << "\"/>\n";
    }
    os << "  </PRectilinearGrid>\n"
          "</VTKFile>\n";
    detail::write_text_atomic(path, os.str());
}

std::string grid_pvtr_path(const std::string& dir, std::int64_t step) {
    return detail::join_path(dir, "fluid_" + step_tag(step) + ".pvtr");
}

std::string grid_piece_source(std::int64_t step, int piece) {
    return "fluid_" + step_tag(step) + "/" + detail::piece_tag(piece) + ".vtr";
}

std::string grid_piece_path(const std::string& dir, std::int64_t step, int piece) {
    return detail::join_path(dir, grid_piece_source(step, piece));
}

} // namespace pyrobed::vtkio
