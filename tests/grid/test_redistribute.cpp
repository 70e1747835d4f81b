// grid::redistribute: fields move between two layouts of the same grid (other cuts, other
// factorisation) bit for bit, every owned entry from its old owner.
#include "grid_test_support.hpp"

#include "grid/field.hpp"
#include "grid/redistribute.hpp"

#include <catch2/catch.hpp>

#include <memory>

using namespace pyrobed;
using namespace pyrobed::grid;
using namespace pyrobed::grid::test;

namespace {
/// A value only the global index and staggering determine (exact in double).
double tag(Stagger s, int i, int j, int k) {
    return static_cast<int>(s) * 1e6 + i + 100.0 * j + 10000.0 * k + 0.125;
}
} // namespace

TEST_CASE("redistribute moves every owned entry of every staggering to its new owner",
          "[mpi][grid]") {
    const GridGeometry g{{0, 0, 0}, {1.2, 0.9, 1.8}, {12, 9, 18}};
    for (const std::array<bool, 3> periodic :
         {std::array<bool, 3>{false, false, false}, std::array<bool, 3>{true, false, true}}) {
        const auto fact = factorisations(world_size());
        // from the uneven cuts of the first factorisation to even cuts of each one
        const auto a = uneven(g, periodic, MPI_COMM_WORLD, fact.front());
        const Layout la(g, a, 2);
        for (const auto& dims : fact) {
            auto b = make_decomposition(g, periodic, 0.0, MPI_COMM_WORLD);
            if (dims[0] > b.max_blocks(0) || dims[1] > b.max_blocks(1) || dims[2] > b.max_blocks(2))
                continue;
            const std::vector<Vec3> none;
            b.set_cuts(b.plan(b.histogram(none, 0, false), dims));
            const Layout lb(g, b, 2);
            std::vector<std::unique_ptr<Field>> from, to;
            std::vector<const Field*> f;
            std::vector<Field*> t;
            for (Stagger s : {Stagger::cell, Stagger::face_x, Stagger::face_y, Stagger::face_z}) {
                from.push_back(std::make_unique<Field>(la, s, -1.0));
                to.push_back(std::make_unique<Field>(lb, s, -1.0));
                Field& src = *from.back();
                Field::for_each(src.owned(),
                                [&](int i, int j, int k) { src(i, j, k) = tag(s, i, j, k); });
                f.push_back(from.back().get());
                t.push_back(to.back().get());
            }
            redistribute(f, t);
            long long wrong = 0, entries = 0;
            for (const auto& dst : to)
                Field::for_each(dst->owned(), [&](int i, int j, int k) {
                    ++entries;
                    if ((*dst)(i, j, k) != tag(dst->stagger(), i, j, k)) ++wrong;
                });
            MPI_Allreduce(MPI_IN_PLACE, &wrong, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            MPI_Allreduce(MPI_IN_PLACE, &entries, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            CHECK(wrong == 0);
            // cells + faces of each axis (one more face on a non-periodic axis)
            long long expect = 12LL * 9 * 18;
            for (int d = 0; d < 3; ++d)
                expect += 12LL * 9 * 18 / g.n[static_cast<std::size_t>(d)] *
                          (g.n[static_cast<std::size_t>(d)] +
                           (periodic[static_cast<std::size_t>(d)] ? 0 : 1));
            CHECK(entries == expect);
        }
    }
}
