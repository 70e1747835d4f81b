#include "service/vtk_output.hpp"

#include "vtkio/particle_vtk.hpp"
#include "vtkio/pvd_series.hpp"

#include <filesystem>

namespace pyrobed::service {

namespace {
std::vector<vtkio::PointField> fields(const ParticleColumns& c) {
    std::vector<vtkio::PointField> f = {
        {"id", 1, std::span<const std::uint64_t>(c.id)},
        {"material", 1, std::span<const std::int32_t>(c.material)},
        {"diameter", 1, std::span<const double>(c.diameter)},
        {"velocity", 3, std::span<const double>(c.velocity)},
        {"angular_velocity", 3, std::span<const double>(c.angular_velocity)}};
    for (const ExtraPointColumn& e : c.extra)
        std::visit(
            [&](const auto& v) {
                using T = typename std::decay_t<decltype(v)>::value_type;
                f.push_back({e.name, e.components, std::span<const T>(v)});
            },
            e.values);
    return f;
}
} // namespace

void write_particle_piece(const std::string& vtk_dir, std::int64_t step, int piece, int n_pieces,
                          const ParticleColumns& c) {
    vtkio::ParticlePiece p;
    p.xyz = c.position;
    p.fields = fields(c);
    vtkio::write_particle_piece(vtkio::particle_piece_path(vtk_dir, step, piece), p);
    if (piece == 0)
        vtkio::write_particle_pvtp(vtkio::particle_pvtp_path(vtk_dir, step),
                                   vtkio::particle_piece_sources(step, n_pieces),
                                   vtkio::declarations(p.fields));
}

void add_to_series(const std::string& vtk_dir, std::int64_t step, double time) {
    vtkio::PvdSeries series(vtk_dir + "/particles.pvd");
    const auto rel = std::filesystem::path(vtkio::particle_pvtp_path(vtk_dir, step))
                         .lexically_relative(vtk_dir)
                         .string();
    series.add(time, rel);
}

void truncate_series(const std::string& vtk_dir, double time) {
    if (!std::filesystem::exists(vtk_dir + "/particles.pvd")) return;
    vtkio::PvdSeries series(vtk_dir + "/particles.pvd");
    series.truncate_after(time);
}

} // namespace pyrobed::service

#include "base/mpi_env.hpp"
#include "checkpoint/h5_file.hpp"

namespace pyrobed::service {

namespace {
/// The checkpoint datasets the core arrays come from (always written, exported or not).
bool is_core_array(const std::string& name) {
    return name == "id" || name == "material" || name == "radius" || name == "position" ||
           name == "velocity" || name == "angular_velocity";
}
} // namespace

std::string export_checkpoint_vtk(const std::string& file, const std::string& out_dir,
                                  MPI_Comm comm) {
    checkpoint::Reader r(file, comm);
    const auto problems = r.verify();
    if (!problems.empty())
        throw checkpoint::CheckpointError(file + ": does not verify: " + problems.front());
    const std::int64_t step = r.attribute_int64("/", "step");
    const double time = r.attribute_double("/", "time");
    const auto rows =
        checkpoint::even_share(r.global_rows("particles/id"), comm_rank(comm), comm_size(comm));
    ParticleColumns c;
    // the core arrays (required), then every other dataset flagged exported
    c.id = r.read_rows<std::uint64_t>("particles/id", rows.first, rows.count);
    c.material = r.read_rows<std::int32_t>("particles/material", rows.first, rows.count);
    c.diameter = r.read_rows<double>("particles/radius", rows.first, rows.count);
    for (auto& d : c.diameter) d *= 2;
    c.position = r.read_rows<double>("particles/position", rows.first, rows.count);
    c.velocity = r.read_rows<double>("particles/velocity", rows.first, rows.count);
    c.angular_velocity = r.read_rows<double>("particles/angular_velocity", rows.first, rows.count);
    const std::string prefix = "particles/";
    for (const std::string& ds : r.datasets()) {
        if (ds.rfind(prefix, 0) != 0 || ds.find('/', prefix.size()) != std::string::npos) continue;
        const std::string name = ds.substr(prefix.size());
        if (is_core_array(name) || !r.has_attribute(ds, "exported") ||
            r.attribute_int64(ds, "exported") == 0)
            continue;
        if (!r.has_attribute(ds, "element_type"))
            throw checkpoint::CheckpointError(file + ": " + ds +
                                              " is exported but has no element_type attribute");
        const std::string type = r.attribute_string(ds, "element_type");
        ExtraPointColumn e{name, r.components(ds), {}};
        if (type == "f64")
            e.values = r.read_rows<double>(ds, rows.first, rows.count);
        else if (type == "i32")
            e.values = r.read_rows<std::int32_t>(ds, rows.first, rows.count);
        else if (type == "i64")
            e.values = r.read_rows<std::int64_t>(ds, rows.first, rows.count);
        else if (type == "u64")
            e.values = r.read_rows<std::uint64_t>(ds, rows.first, rows.count);
        else
            throw checkpoint::CheckpointError(file + ": " + ds + " has element_type '" + type +
                                              "', allowed f64, i32, i64, u64");
        c.extra.push_back(std::move(e));
    }
    write_particle_piece(out_dir, step, comm_rank(comm), comm_size(comm), c);
    MPI_Barrier(comm);
    if (comm_rank(comm) == 0) add_to_series(out_dir, step, time);
    MPI_Barrier(comm);
    return vtkio::particle_pvtp_path(out_dir, step);
}

} // namespace pyrobed::service
