// The run service end to end on the world communicator (run at 1-4 ranks, K = 0): the VTK files
// written during the run and those exported from its final checkpoint hold the particle state of
// the checkpoint exactly (read back with VTK's own XML readers).
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"
#include "service/run_service.hpp"
#include "service/vtk_output.hpp"
#include "simulation/case_schema.hpp"

#include <catch2/catch.hpp>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPRectilinearGridReader.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace pyrobed;
namespace fs = std::filesystem;

namespace {

struct Particle {
    double x[3], v[3], w[3], d;
    int material;
};

/// id -> particle from a .pvtp (all pieces).
std::map<std::uint64_t, Particle> read_pvtp(const std::string& path) {
    vtkNew<vtkXMLPPolyDataReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    REQUIRE(reader->GetErrorCode() == 0);
    vtkPolyData* poly = reader->GetOutput();
    vtkPointData* pd = poly->GetPointData();
    vtkDataArray *id = pd->GetArray("id"), *v = pd->GetArray("velocity"),
                 *w = pd->GetArray("angular_velocity"), *d = pd->GetArray("diameter"),
                 *m = pd->GetArray("material");
    REQUIRE((id && v && w && d && m));
    std::map<std::uint64_t, Particle> out;
    for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
        Particle p{};
        poly->GetPoint(i, p.x);
        for (int c = 0; c < 3; ++c) p.v[c] = v->GetComponent(i, c), p.w[c] = w->GetComponent(i, c);
        p.d = d->GetComponent(i, 0);
        p.material = static_cast<int>(m->GetComponent(i, 0));
        out[static_cast<std::uint64_t>(id->GetComponent(i, 0))] = p;
    }
    return out;
}

/// The case run to its end by the run service on the world (K = 0) in a fresh directory.
fs::path run_in_process(const simulation::Case& c, const std::string& name) {
    const fs::path run = fs::absolute(name + "_np" + std::to_string(comm_size(MPI_COMM_WORLD)));
    if (comm_rank(MPI_COMM_WORLD) == 0) fs::remove_all(run);
    MPI_Barrier(MPI_COMM_WORLD);
    Comms comms = split_world(0);
    service::RunOptions o;
    o.run_dir = run.string();
    CHECK(service::run_case(c, comms, o) == service::RunEnd::finished);
    free_comms(comms);
    MPI_Barrier(MPI_COMM_WORLD);
    return run;
}

} // namespace

TEST_CASE("VTK of a run and of its checkpoint hold the checkpointed particle state", "[mpi]") {
    testing::Scene s;
    s.hi[0] = 0.01;
    s.hi[1] = 0.004;
    s.hi[2] = 0.01;
    s.g[2] = -9.81;
    s.steps = 300;
    const double lo[3] = {0.001, 0.001, 0.001}, hi[3] = {0.009, 0.003, 0.009};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0005\n";
    s.inserts += "box_lo_m = " + testing::vec(lo) + "\nbox_hi_m = " + testing::vec(hi);
    s.inserts += "\nspacing_m = 0.0007\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.1\n";
    s.extra = "[output]\nvtk_every = 150\n[analysis]\nsample_every = 50\nwindow_steps = 150\n";
    const auto c = testing::make_case(s);
    const fs::path run = run_in_process(c, "run_vtk");

    const fs::path ckpt = checkpoint::checkpoint_path(run / "checkpoints", 300);
    const std::string exported = (run / "exported").string();
    service::export_checkpoint_vtk(ckpt.string(), exported, MPI_COMM_WORLD);
    if (comm_rank(MPI_COMM_WORLD) != 0) return;

    // the checkpoint, read serially
    MPI_Comm self = MPI_COMM_SELF;
    checkpoint::Reader r(ckpt.string(), self);
    const auto n = r.global_rows("particles/id");
    REQUIRE(n > 0); // the lattice fills the box: the comparison below compares particles
    const auto ids = r.read_rows<std::uint64_t>("particles/id", 0, n);
    const auto x = r.read_rows<double>("particles/position", 0, n);
    const auto v = r.read_rows<double>("particles/velocity", 0, n);
    const auto w = r.read_rows<double>("particles/angular_velocity", 0, n);
    const auto rad = r.read_rows<double>("particles/radius", 0, n);

    for (const std::string& pvtp : {(run / "vtk" / "particles_000000000300.pvtp").string(),
                                    exported + "/particles_000000000300.pvtp"}) {
        INFO(pvtp);
        const auto got = read_pvtp(pvtp);
        REQUIRE(got.size() == n);
        std::size_t exact = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const auto it = got.find(ids[i]);
            REQUIRE(it != got.end());
            const Particle& p = it->second;
            bool same = p.d == 2 * rad[i] && p.material == 0;
            for (int k = 0; k < 3; ++k)
                same = same && p.x[k] == x[3 * i + static_cast<std::size_t>(k)] &&
                       p.v[k] == v[3 * i + static_cast<std::size_t>(k)] &&
                       p.w[k] == w[3 * i + static_cast<std::size_t>(k)];
            exact += same ? 1 : 0;
        }
        CHECK(exact == n); // Float64 arrays: bitwise the checkpointed values
    }
    // the time series lists the three outputs of the run
    CHECK(fs::exists(run / "vtk" / "particles.pvd"));
    CHECK(fs::exists(run / "vtk" / "particles_000000000150.pvtp"));
    CHECK(fs::exists(run / "analysis" / "analysis.h5"));
    CHECK(fs::exists(run / "live" / "status.json"));
}

TEST_CASE("gas VTK of a coupled run holds the gas fields (solid volume from ε_f)", "[mpi]") {
    // the settling-grain verification case, 1,000 steps: Σ (1 - ε_f) V_cell over the .pvtr's
    // cells equals the grain's volume (DPVM conserves it; the VTK data are Float64: 1e-12)
    const std::string file =
        std::string(PYROBED_SOURCE_DIR) + "/cases/verify/settling_sand_50um.toml";
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    const auto c =
        simulation::parse_case(text.str(), file, {"time.steps=1000", "output.vtk_every=1000"});
    const fs::path run = run_in_process(c, "run_gas_vtk");
    if (comm_rank(MPI_COMM_WORLD) != 0) return;

    vtkNew<vtkXMLPRectilinearGridReader> reader;
    const std::string pvtr = (run / "vtk" / "fluid_000000001000.pvtr").string();
    reader->SetFileName(pvtr.c_str());
    reader->Update();
    REQUIRE(reader->GetErrorCode() == 0);
    vtkRectilinearGrid* grid = reader->GetOutput();
    REQUIRE(grid->GetNumberOfCells() == 4 * 4 * 16);
    vtkDataArray* eps = grid->GetCellData()->GetArray("eps_f");
    REQUIRE(eps != nullptr);
    REQUIRE(grid->GetCellData()->GetArray("velocity") != nullptr);
    double solid = 0;
    for (vtkIdType i = 0; i < grid->GetNumberOfCells(); ++i) solid += 1.0 - eps->GetComponent(i, 0);
    const double cell = 1e-3 * 1e-3 * 1e-3, r = 25e-6;
    const double vp = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
    CHECK(std::abs(solid * cell - vp) < 1e-9 * vp);
    CHECK(fs::exists(run / "vtk" / "fluid.pvd"));
}
