// Fluid-grid pieces (.vtr) and the .pvtr header: cell data on a rectilinear grid, read back with
// VTK's readers; the assembled whole grid has every cell value where the global index says.
#include "vtk_read.hpp"
#include "vtkio/grid_vtk.hpp"

#include "base/error.hpp"

#include <vtkCellData.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLPRectilinearGridReader.h>
#include <vtkXMLRectilinearGridReader.h>

#include <filesystem>

using namespace pyrobed;
using namespace pyrobed::vtkio;
using vtkio_test::values_of;
namespace fs = std::filesystem;

namespace {

// Whole grid: 6 x 3 x 2 cells with stretched node coordinates.
constexpr int nx = 6, ny = 3, nz = 2;

double node(int axis, int i) {
    return 0.01 * axis + 0.1 * i + 0.003 * i * i;
}
double eps(int i, int j, int k) {
    return 0.4 + 1e-3 * i + 1e-5 * j + 1e-7 * k;
}

struct Block {
    Extent extent;
    std::array<std::vector<double>, 3> coords;
    std::vector<double> eps_f, u;
    std::vector<std::int32_t> owner;

    Block(const Extent& e, int rank)
        : extent(e) {
        for (int a = 0; a < 3; ++a)
            for (int i = e[2 * a]; i <= e[2 * a + 1]; ++i) coords[a].push_back(node(a, i));
        for (int k = e[4]; k < e[5]; ++k)
            for (int j = e[2]; j < e[3]; ++j)
                for (int i = e[0]; i < e[1]; ++i) {
                    eps_f.push_back(eps(i, j, k));
                    for (int c = 0; c < 3; ++c) u.push_back(eps(i, j, k) * (c + 1));
                    owner.push_back(rank);
                }
    }
    GridPiece piece() const {
        return {extent,
                {coords[0], coords[1], coords[2]},
                {{"eps_f", 1, std::span<const double>(eps_f)},
                 {"u_gas", 3, std::span<const double>(u)},
                 {"rank", 1, std::span<const std::int32_t>(owner)}}};
    }
};

} // namespace

TEST_CASE("grid pieces and pvtr round trip", "[unit]") {
    const fs::path dir = fs::path("vtkio_unit_out") / "grid";
    fs::remove_all(dir);
    const std::int64_t step = 7;
    // Two blocks split at node i = 4 (they share that node plane), as two ranks would.
    const std::vector<Block> blocks{Block({0, 4, 0, ny, 0, nz}, 0),
                                    Block({4, nx, 0, ny, 0, nz}, 1)};
    std::vector<GridPieceRef> refs;
    for (std::size_t r = 0; r < blocks.size(); ++r) {
        const std::string path = grid_piece_path(dir.string(), step, static_cast<int>(r));
        write_grid_piece(path, blocks[r].piece());
        refs.push_back({grid_piece_source(step, static_cast<int>(r)), blocks[r].extent});

        vtkNew<vtkXMLRectilinearGridReader> reader;
        reader->SetFileName(path.c_str());
        reader->Update();
        vtkRectilinearGrid* g = reader->GetOutput();
        CHECK(g->GetNumberOfCells() == static_cast<vtkIdType>(blocks[r].eps_f.size()));
        CHECK(values_of<double>(g->GetXCoordinates(), 1) == blocks[r].coords[0]);
        CHECK(values_of<double>(g->GetZCoordinates(), 1) == blocks[r].coords[2]);
        CHECK(values_of<double>(g->GetCellData()->GetArray("eps_f"), 1) == blocks[r].eps_f);
        CHECK(values_of<double>(g->GetCellData()->GetArray("u_gas"), 3) == blocks[r].u);
    }
    const std::string pvtr = grid_pvtr_path(dir.string(), step);
    CHECK(pvtr == (dir / "fluid_000000000007.pvtr").string());
    write_grid_pvtr(pvtr, {0, nx, 0, ny, 0, nz}, refs, declarations(blocks[0].piece().cell_fields));

    vtkNew<vtkXMLPRectilinearGridReader> reader;
    reader->SetFileName(pvtr.c_str());
    reader->Update();
    CHECK(reader->GetErrorCode() == 0);
    vtkRectilinearGrid* g = reader->GetOutput();
    int ext[6];
    g->GetExtent(ext);
    CHECK(Extent{ext[0], ext[1], ext[2], ext[3], ext[4], ext[5]} == Extent{0, nx, 0, ny, 0, nz});
    const Block whole({0, nx, 0, ny, 0, nz}, 0);
    CHECK(values_of<double>(g->GetXCoordinates(), 1) == whole.coords[0]);
    CHECK(values_of<double>(g->GetYCoordinates(), 1) == whole.coords[1]);
    CHECK(values_of<double>(g->GetCellData()->GetArray("eps_f"), 1) == whole.eps_f);
    CHECK(values_of<double>(g->GetCellData()->GetArray("u_gas"), 3) == whole.u);
    const auto owner = values_of<std::int32_t>(g->GetCellData()->GetArray("rank"), 1);
    CHECK(owner[0] == 0);
    CHECK(owner[nx - 1] == 1);
}

TEST_CASE("inconsistent grid input is rejected", "[unit]") {
    const std::string path = "vtkio_unit_out/grid_bad/p.vtr";
    Block b({0, 2, 0, 2, 0, 1}, 0);
    GridPiece p = b.piece();
    p.coords[1] = std::span(b.coords[1]).first(2);
    CHECK_THROWS_WITH(write_grid_piece(path, p),
                      Catch::Contains("2 y coordinates, the extent needs 3"));
    p = b.piece();
    p.extent = {0, 2, 2, 0, 0, 1};
    CHECK_THROWS_WITH(write_grid_piece(path, p), Catch::Contains("high < low"));
    p = b.piece();
    p.cell_fields[0].values = std::span(b.eps_f).first(3);
    CHECK_THROWS_WITH(write_grid_piece(path, p),
                      Catch::Contains("field 'eps_f' has 3 values, expected 1 components x 4"));
    CHECK_THROWS_AS(write_grid_pvtr("vtkio_unit_out/grid_bad/h.pvtr", {0, 2, 0, 2, 0, 1},
                                    {{"a.vtr", {0, 3, 0, 2, 0, 1}}}, {}),
                    InputError);
}
