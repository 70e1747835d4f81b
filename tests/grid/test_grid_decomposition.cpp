// The cell-aligned decomposition (grid::make_decomposition) and the Layout built from it.
#include "grid/layout.hpp"
#include "grid_test_support.hpp"

#include "base/error.hpp"

#include <catch2/catch.hpp>

using namespace pyrobed;
using namespace pyrobed::grid;

namespace {
GridGeometry paper_like() { // the paper's grid (PHYSICS.md §1): 20 x 4 x 176 cells
    GridGeometry g;
    g.lo = {0, 0, 0};
    g.hi = {0.0381, 0.005, 0.3429};
    g.n = {20, 4, 176};
    return g;
}
} // namespace

TEST_CASE("make_decomposition: bins are whole cells, >= ghost range and min cells", "[unit]") {
    const GridGeometry g = paper_like();
    // ghost range 4.1 mm: dx = 1.905 mm -> 3 cells; dy = 1.25 mm -> 4; dz = 1.948 mm -> 3
    auto dec = make_decomposition(g, {false, false, false}, 4.1e-3, MPI_COMM_SELF, 1);
    CHECK(dec.cell_aligned());
    CHECK((dec.cells_per_bin() == std::array<int, 3>{3, 4, 3}));
    CHECK((dec.bins() == std::array<int, 3>{6, 1, 58})); // 20 = 5 x 3 + 5, 176 = 57 x 3 + 5
    CHECK(dec.bin_cell(0, 5) == 15);
    CHECK(dec.bin_cell(0, 6) == 20); // the last bin takes the remainder
    CHECK(dec.bin_cell(2, 58) == 176);
    // exactly k dx = range: k, not k + 1
    auto exact = make_decomposition(g, {false, false, false}, 2 * g.spacing(0), MPI_COMM_SELF, 1);
    CHECK(exact.cells_per_bin()[0] == 2);
    // the fluid ghost width wins when the particles need less: one-cell bins (cuts on any
    // face) but blocks of at least 3 of them; with 2-cell bins, at least 2 bins
    auto small = make_decomposition(g, {false, false, false}, 1e-4, MPI_COMM_SELF);
    CHECK((small.cells_per_bin() == std::array<int, 3>{1, 1, 1}));
    CHECK((small.min_bins() == std::array<int, 3>{3, 3, 3}));
    CHECK((small.bins() == std::array<int, 3>{20, 4, 176}));
    CHECK(small.max_blocks(1) == 1); // 4 cells: room for one 3-cell block only
    CHECK((make_decomposition(g, {false, false, false}, 2.0e-3, MPI_COMM_SELF).min_bins() ==
           std::array<int, 3>{2, 2, 2})); // 2-cell bins on every axis (range 2 mm > dx, dy, dz)
    CHECK((dec.min_bins() == std::array<int, 3>{1, 1, 1}));
    // one rank: one block, the whole grid
    const Layout L(g, small, 2);
    CHECK((L.owned_cells().lo == Index3{0, 0, 0}));
    CHECK((L.owned_cells().hi == Index3{20, 4, 176}));
    CHECK((L.owned_faces(2).hi == Index3{20, 4, 177}));
}

TEST_CASE("make_decomposition: histogram bins follow the cells, cuts lie on faces", "[unit]") {
    const GridGeometry g = paper_like();
    // ghost range 4.1 mm: bins of 3, 4, 3 cells (as above)
    auto dec = make_decomposition(g, {false, false, false}, 4.1e-3, MPI_COMM_SELF, 3);
    // a point in cell 19 (x) lands in the last, wider bin 5; one in cell 174 (z) in bin 57
    const std::vector<Vec3> x{{g.centre(0, 19), g.centre(1, 0), g.centre(2, 174)},
                              {g.centre(0, 2), g.centre(1, 3), g.centre(2, 3)}};
    const auto h = dec.histogram(x, x.size(), false);
    CHECK(h.at(5, 0, 57) == 1.0);
    CHECK(h.at(0, 0, 1) == 1.0);
    // cuts of a balanced plan for 8 blocks, as coordinates, sit on the grid's faces exactly
    const auto pts = test::piled_points(g, 5000);
    const auto cuts =
        balance(dec.histogram(pts, pts.size(), false), 8, {4, 1, 2}, {g.hi.x, g.hi.y, g.hi.z});
    for (int d = 0; d < 3; ++d)
        for (int b : cuts.cut_bins[static_cast<std::size_t>(d)]) {
            const int c = dec.bin_cell(d, b);
            CHECK((c % 3 == 0 || c == g.n[static_cast<std::size_t>(d)]));
        }
    // one-cell bins with blocks of >= 3: a plan for 8 blocks cuts on any face, every block
    // keeps >= 3 cells along each cut axis
    auto fine = make_decomposition(g, {false, false, false}, 1e-4, MPI_COMM_SELF);
    const auto f = balance(fine.histogram(pts, pts.size(), false), 8, {4, 1, 2},
                           {g.hi.x, g.hi.y, g.hi.z}, fine.min_bins());
    for (int d = 0; d < 3; ++d) {
        const auto& cb = f.cut_bins[static_cast<std::size_t>(d)];
        for (std::size_t k = 1; f.dims[static_cast<std::size_t>(d)] > 1 && k < cb.size(); ++k)
            CHECK(fine.bin_cell(d, cb[k]) - fine.bin_cell(d, cb[k - 1]) >= 3);
    }
}

TEST_CASE("Layout: owned boxes tile the grid on uneven cuts", "[mpi]") {
    GridGeometry g;
    g.lo = {-0.1, 0, 0};
    g.hi = {0.2, 0.1, 0.6};
    g.n = {16, 12, 30};
    for (const auto& dims : test::factorisations(test::world_size())) {
        auto dec = test::uneven(g, {true, false, false}, MPI_COMM_WORLD, dims);
        const Layout L(g, dec, 2);
        const auto& b = L.owned_cells();
        // the block's coordinates are the cut planes, i.e. the faces of its cells, bitwise
        for (int d = 0; d < 3; ++d) {
            CHECK(dec.block_lo()[d] == g.face(d, b.lo[static_cast<std::size_t>(d)]));
            if (b.hi[static_cast<std::size_t>(d)] < g.n[static_cast<std::size_t>(d)])
                CHECK(dec.block_hi()[d] == g.face(d, b.hi[static_cast<std::size_t>(d)]));
            else
                CHECK(dec.block_hi()[d] == g.hi[d]);
        }
        // cells tile the grid: counts sum up and every cell centre's owner is its box owner
        long long total = b.cells();
        MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
        CHECK(total == 16LL * 12 * 30);
        int wrong = 0;
        for (int k = b.lo[2]; k < b.hi[2]; ++k)
            for (int j = b.lo[1]; j < b.hi[1]; ++j)
                for (int i = b.lo[0]; i < b.hi[0]; ++i)
                    if (dec.owner({g.centre(0, i), g.centre(1, j), g.centre(2, k)}) != dec.rank())
                        ++wrong;
        CHECK(wrong == 0);
        // faces: each face normal to d has exactly one owner
        for (int d = 0; d < 3; ++d) {
            long long faces = L.owned_faces(d).cells();
            MPI_Allreduce(MPI_IN_PLACE, &faces, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            Index3 nf = g.n;
            if (d > 0) nf[static_cast<std::size_t>(d)] += 1; // x is periodic: n faces
            CHECK(faces == static_cast<long long>(nf[0]) * nf[1] * nf[2]);
        }
    }
}

TEST_CASE("Layout: cuts off the cell faces and too thin blocks are input errors", "[unit]") {
    GridGeometry g;
    g.hi = {1, 1, 1};
    g.n = {10, 10, 10};
    // old-style decomposition: 3 bins of 1/3 do not fall on faces of 10 cells
    decomposition::Decomposition odd({0, 0, 0}, {1, 1, 1}, {false, false, false}, 0.3,
                                     MPI_COMM_SELF);
    decomposition::BalancedCuts c;
    c.cut_bins = {std::vector<int>{0, 3}, std::vector<int>{0, 3}, std::vector<int>{0, 3}};
    odd.set_cuts(c);
    CHECK_NOTHROW(Layout(g, odd, 2)); // one block: the domain ends are faces
    decomposition::Decomposition fine({0, 0, 0}, {1, 1, 1}, {false, false, false}, 0.2,
                                      MPI_COMM_SELF); // 5 bins, 2 cells each: exact
    CHECK_NOTHROW(Layout(g, fine, 2));
    CHECK_THROWS_AS(Layout(g, fine, 0), InputError);
    // periodic with one block: the block is its own neighbour and needs >= g + 1 cells
    g.n = {2, 10, 10};
    auto per = make_decomposition(g, {true, false, false}, 0.0, MPI_COMM_SELF, 1);
    CHECK_THROWS_AS(Layout(g, per, 2), InputError);
    CHECK_NOTHROW(Layout(g, per, 1));
}

TEST_CASE("Layout: cut planes off the cell faces are input errors", "[mpi]") {
    const int P = test::world_size();
    if (P < 2 || P > 3) return; // 3 bins along x: 2 or 3 blocks
    GridGeometry g;
    g.hi = {1, 1, 1};
    g.n = {10, 10, 10};
    decomposition::Decomposition odd({0, 0, 0}, {1, 1, 1}, {false, false, false}, 0.3,
                                     MPI_COMM_WORLD); // bins of 1/3: cuts at 10/3 cells
    const auto pts = test::piled_points(g, 1000);
    odd.set_cuts(odd.plan(odd.histogram(pts, pts.size(), false), {P, 1, 1}));
    CHECK_THROWS_AS(Layout(g, odd, 2), InputError);
}

TEST_CASE("balanced_layout: near-equal cell counts, tiling the grid, independent of particles",
          "[mpi]") {
    // The gas solver's blocks: cost = cells, bins of ghost_width + 1 = 3 cells. On the paper
    // grid with P ranks the largest block may exceed the mean by at most one bin layer of the
    // cut axis (the planner cuts whole bins), e.g. 3 of 176 z-layers: within 3 * P / 176 + 1 %.
    const GridGeometry g = paper_like();
    const Layout L = balanced_layout(g, {false, false, false}, MPI_COMM_WORLD, 2);
    const auto& b = L.owned_cells();
    long long cells = b.cells(), total = 0, most = 0;
    MPI_Allreduce(&cells, &total, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    MPI_Allreduce(&cells, &most, 1, MPI_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
    CHECK(total == 20LL * 4 * 176);
    const int P = test::world_size();
    const double mean = static_cast<double>(total) / P;
    CHECK(static_cast<double>(most) / mean <= 1.0 + 3.0 * P / 176.0 + 0.01);
    for (int d = 0; d < 3; ++d) CHECK(b.extent(d) >= 3); // >= ghost width + 1 on every rank
    // the same blocks as a second call: a pure function of the grid and the rank count
    const Layout again = balanced_layout(g, {false, false, false}, MPI_COMM_WORLD, 2);
    CHECK(again.owned_cells().lo == b.lo);
    CHECK(again.owned_cells().hi == b.hi);
}
