#include "vtkio/particle_vtk.hpp"

#include "base/error.hpp"
#include "vtkio/files.hpp"
#include "vtkio/vtk_arrays.hpp"

#include <vtkCellArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <sstream>

namespace pyrobed::vtkio {

void write_particle_piece(const std::string& path, const ParticlePiece& piece) {
    const std::string what = "VTK particle piece " + path;
    if (piece.xyz.size() % 3 != 0)
        throw InputError(what + ": " + std::to_string(piece.xyz.size()) +
                         " position values, not a multiple of 3");
    const std::size_t n = piece.size();
    check_fields(piece.fields, n, what);

    vtkNew<vtkPoints> points;
    points->SetData(detail::view_array("Points", 3, piece.xyz));

    // One vertex cell per particle, so that ParaView's cell-based filters and representations
    // (Surface, Glyph on cells) see the particles; offsets 0..n, connectivity 0..n-1.
    vtkNew<vtkIdTypeArray> offsets;
    vtkNew<vtkIdTypeArray> connectivity;
    offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
    connectivity->SetNumberOfValues(static_cast<vtkIdType>(n));
    for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i) {
        offsets->SetValue(i, i);
        connectivity->SetValue(i, i);
    }
    offsets->SetValue(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
    vtkNew<vtkCellArray> verts;
    verts->SetData(offsets, connectivity);

    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->SetVerts(verts);
    for (const PointField& f : piece.fields)
        poly->GetPointData()->AddArray(detail::view_array(f.name, f.components, f.values));

    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(poly);
    detail::write_with(*writer, path);
}

void write_particle_pvtp(const std::string& path, const std::vector<std::string>& piece_sources,
                         const std::vector<FieldDecl>& fields) {
    using detail::xml_escape;
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n"
          "  <PPolyData GhostLevel=\"0\">\n"
          "    <PPointData>\n";
    for (const FieldDecl& f : fields) {
        if (f.components < 1)
            throw InputError("VTK header " + path + ": field '" + f.name + "' has " +
                             std::to_string(f.components) + " components (must be >= 1)");
        os << "      <PDataArray type=\"" << vtk_type_name(f.type) << "\" Name=\""
           << xml_escape(f.name) << "\" NumberOfComponents=\"" << f.components << "\"/>\n";
    }
    os << "    </PPointData>\n"
          "    <PPoints>\n"
          "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n"
          "    </PPoints>\n";
    for (const std::string& s : piece_sources)
        os << "    <Piece Source=\"" << xml_escape(s) << "\"/>\n";
    os << "  </PPolyData>\n"
          "</VTKFile>\n";
    detail::write_text_atomic(path, os.str());
}

std::string step_tag(std::int64_t step) {
    if (step < 0) throw InputError("VTK output: negative step " + std::to_string(step));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%012lld", static_cast<long long>(step));
    return buf;
}

using detail::join_path;
using detail::piece_tag;

std::string particle_pvtp_path(const std::string& dir, std::int64_t step) {
    return join_path(dir, "particles_" + step_tag(step) + ".pvtp");
}

std::string particle_piece_source(std::int64_t step, int piece) {
    return "particles_" + step_tag(step) + "/" + piece_tag(piece) + ".vtp";
}

std::string particle_piece_path(const std::string& dir, std::int64_t step, int piece) {
    return join_path(dir, particle_piece_source(step, piece));
}

std::vector<std::string> particle_piece_sources(std::int64_t step, int n_pieces) {
    std::vector<std::string> out;
    for (int k = 0; k < n_pieces; ++k) out.push_back(particle_piece_source(step, k));
    return out;
}

} // namespace pyrobed::vtkio
