#pragma once
// Particle VTK files of a run (vtk/particles.pvd + one .pvtp per output step, one .vtp piece per
// writing rank; vtkio/particle_vtk.hpp has the layout). The same columns come from live snapshot
// records (analysis ranks) and from checkpoints (pyrobed export-vtk).
#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pyrobed::service {

struct ParticleColumns {
    std::vector<std::uint64_t> id;
    std::vector<std::int32_t> material;
    std::vector<double> diameter;                             // m
    std::vector<double> position, velocity, angular_velocity; // 3 n, SI
    std::size_t size() const { return id.size(); }
};

/// Writes piece `piece` of `n_pieces` for `step`; piece 0 also writes the step's .pvtp.
void write_particle_piece(const std::string& vtk_dir, std::int64_t step, int piece, int n_pieces,
                          const ParticleColumns& c);
/// Adds the step's .pvtp to vtk_dir/particles.pvd (call once per step, after the pieces).
void add_to_series(const std::string& vtk_dir, std::int64_t step, double time);
/// A resumed run: drops series entries after `time` (they are written again).
void truncate_series(const std::string& vtk_dir, double time);

} // namespace pyrobed::service

namespace pyrobed::service {

/// Collective: VTK files of the particles stored in checkpoint `file` (one piece per rank of
/// `comm`, an even share each), for step and time of the checkpoint, added to out_dir's
/// particles.pvd. Returns the .pvtp path.
std::string export_checkpoint_vtk(const std::string& file, const std::string& out_dir,
                                  MPI_Comm comm);

} // namespace pyrobed::service
