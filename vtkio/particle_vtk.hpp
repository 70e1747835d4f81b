#pragma once
// Particle output for ParaView: one .vtp piece per simulation rank (vtkXMLPolyDataWriter,
// appended raw binary, ZLib compressed, one vertex cell per particle) and one .pvtp per output
// step that lists the pieces. Layout inside the run's vtk/ directory:
//
//   vtk/particles_000000001200.pvtp               header, written by one rank
//   vtk/particles_000000001200/piece_0000.vtp     one piece per simulation rank (maybe 0 points)
//   vtk/particles.pvd                             time series (pvd_series.hpp)
//
// One sub-directory per step keeps vtk/ listable after thousands of outputs with hundreds of
// ranks, and ParaView's file dialog shows the .pvtp files as one grouped series.
#include "vtkio/field.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pyrobed::vtkio {

/// The particles of one rank: positions and per-particle fields (id, material, diameter,
/// velocity, ...). Spans only have to stay valid during the write call.
struct ParticlePiece {
    std::span<const double> xyz; // 3 n: x0 y0 z0 x1 y1 z1 ... [m]
    std::vector<PointField> fields;
    std::size_t size() const { return xyz.size() / 3; }
};

/// Writes one .vtp piece (creating the parent directory if needed). Throws InputError on
/// inconsistent input (xyz not a multiple of 3, field sizes, duplicate names) and
/// std::runtime_error when the file cannot be written.
void write_particle_piece(const std::string& path, const ParticlePiece& piece);

/// Writes the .pvtp header that references `piece_sources` (paths relative to the .pvtp's
/// directory, written verbatim; use particle_piece_source()). `fields` must match what each piece
/// carries (use declarations(piece.fields)). Written atomically (tmp + rename).
void write_particle_pvtp(const std::string& path, const std::vector<std::string>& piece_sources,
                         const std::vector<FieldDecl>& fields);

// Naming of the layout above. `dir` is the vtk/ directory; steps have 12 digits, pieces 4 (more
// digits appear if ever needed, the names stay sortable up to 10^4 pieces).
std::string step_tag(std::int64_t step); // "000000001200"
std::string particle_pvtp_path(const std::string& dir, std::int64_t step);
std::string particle_piece_source(std::int64_t step, int piece); // relative to dir
std::string particle_piece_path(const std::string& dir, std::int64_t step, int piece);
std::vector<std::string> particle_piece_sources(std::int64_t step, int n_pieces);

} // namespace pyrobed::vtkio
