#pragma once
// Particle VTK files of a run (vtk/particles.pvd + one .pvtp per output step, one .vtp piece per
// writing rank; vtkio/particle_vtk.hpp has the layout). The same columns come from live snapshot
// records (analysis ranks) and from checkpoints (pyrobed export-vtk).
#include <mpi.h>

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace pyrobed::service {

/// A point array beyond the core ones: a particle field of the registry (name, components).
struct ExtraPointColumn {
    std::string name;
    int components = 1;
    std::variant<std::vector<double>, std::vector<std::int32_t>, std::vector<std::int64_t>,
                 std::vector<std::uint64_t>>
        values; // components * n, tuple-major
};

struct ParticleColumns {
    std::vector<std::uint64_t> id;
    std::vector<std::int32_t> material;
    std::vector<double> diameter;                             // m
    std::vector<double> position, velocity, angular_velocity; // 3 n, SI
    /// Every other exported field (temperature, heat rates, mass, ...), written under its name.
    std::vector<ExtraPointColumn> extra;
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
/// particles.pvd. Writes every particle dataset with the attribute exported = 1 (the core ones
/// under their VTK names, the others under their own); a checkpoint without the attribute gives
/// the core set (id, material, diameter, velocity, angular_velocity). Returns the .pvtp path.
std::string export_checkpoint_vtk(const std::string& file, const std::string& out_dir,
                                  MPI_Comm comm);

} // namespace pyrobed::service
