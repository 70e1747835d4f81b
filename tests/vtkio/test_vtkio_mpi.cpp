// The output pattern of a run: every rank writes its piece (some ranks own no particles), rank 0
// writes the .pvtp and extends the .pvd after a barrier; every rank then reads the assembled
// step back. Runs at np 1-4.
#include "vtk_read.hpp"
#include "vtkio/particle_vtk.hpp"
#include "vtkio/pvd_series.hpp"

#include <mpi.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPPolyDataReader.h>

#include <filesystem>
#include <numeric>

using namespace pyrobed::vtkio;
using vtkio_test::values_of;

TEST_CASE("parallel particle output: pieces per rank, header and series by rank 0", "[mpi]") {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const std::string dir = "vtkio_mpi_out_np" + std::to_string(size);
    if (rank == 0) std::filesystem::remove_all(dir);
    MPI_Barrier(MPI_COMM_WORLD);

    // Rank r owns r*2 particles (rank 0 none, an empty piece) with ids following on from the
    // lower ranks; alone, rank 0 owns 3, so that every rank count reads non-empty data back.
    const auto count = [size](int r) { return static_cast<std::size_t>(size == 1 ? 3 : 2 * r); };
    std::uint64_t first = 1;
    for (int r = 0; r < rank; ++r) first += count(r);
    std::vector<std::uint64_t> id(count(rank));
    std::iota(id.begin(), id.end(), first);
    std::vector<double> xyz;
    for (const std::uint64_t i : id)
        for (int c = 0; c < 3; ++c) xyz.push_back(static_cast<double>(i) + 0.25 * c);
    const std::vector<double> diameter(id.size(), 1e-3);
    const ParticlePiece piece{xyz,
                              {{"id", 1, std::span<const std::uint64_t>(id)},
                               {"diameter", 1, std::span<const double>(diameter)}}};

    for (const std::int64_t step : {0, 100}) {
        write_particle_piece(particle_piece_path(dir, step, rank), piece);
        MPI_Barrier(MPI_COMM_WORLD);
        if (rank == 0) {
            write_particle_pvtp(particle_pvtp_path(dir, step), particle_piece_sources(step, size),
                                declarations(piece.fields));
            PvdSeries(dir + "/particles.pvd")
                .add(1e-4 * static_cast<double>(step),
                     std::filesystem::path(particle_pvtp_path(dir, step)).filename().string());
        }
        MPI_Barrier(MPI_COMM_WORLD);
    }

    vtkNew<vtkXMLPPolyDataReader> reader;
    const std::string pvtp = particle_pvtp_path(dir, 100);
    reader->SetFileName(pvtp.c_str());
    reader->Update();
    std::size_t total = 0;
    for (int r = 0; r < size; ++r) total += count(r);
    REQUIRE(total > 0); // the comparison below must compare particles
    vtkPolyData* poly = reader->GetOutput();
    REQUIRE(static_cast<std::size_t>(poly->GetNumberOfPoints()) == total);
    std::vector<std::uint64_t> expected(total);
    std::iota(expected.begin(), expected.end(), 1);
    CHECK(values_of<std::uint64_t>(poly->GetPointData()->GetArray("id"), 1) == expected);
    // the positions too (x = id + 0.25 c), point by point
    std::size_t positions_checked = 0;
    for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
        double p[3];
        poly->GetPoint(i, p);
        for (int c = 0; c < 3; ++c)
            CHECK(p[c] == static_cast<double>(expected[static_cast<std::size_t>(i)]) + 0.25 * c);
        ++positions_checked;
    }
    CHECK(positions_checked == total);
    const auto series = PvdSeries(dir + "/particles.pvd").entries();
    REQUIRE(series.size() == 2);
    CHECK(series[1].file == "particles_000000000100.pvtp");
    CHECK(series[1].time == 1e-2);
}
