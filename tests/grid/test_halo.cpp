// Halo exchange and reverse sum of cell and face fields at 1-4 ranks, every decomposition
// shape, periodic and wall axes, uneven cuts.
#include "grid/halo.hpp"
#include "grid_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace pyrobed;
using namespace pyrobed::grid;

namespace {

GridGeometry test_grid() {
    GridGeometry g;
    g.lo = {0, 0, 0};
    g.hi = {1.6, 1.4, 1.3};
    g.n = {16, 14, 13};
    return g;
}

// Index classification along one axis for a field (n_d cells; faces normal to d: 0..n_d).
struct AxisInfo {
    int n = 0; // cells
    bool periodic = false;
    bool face = false; // field normal to this axis
    int wrap(int i) const { return periodic ? ((i % n) + n) % n : i; }
    bool beyond_wall(int i) const { return !periodic && (i < 0 || i > n - (face ? 0 : 1)); }
};

std::array<AxisInfo, 3> axes(const Field& f) {
    std::array<AxisInfo, 3> a;
    const auto& L = f.layout();
    for (int d = 0; d < 3; ++d)
        a[static_cast<std::size_t>(d)] = {L.geometry().n[static_cast<std::size_t>(d)],
                                          L.periodic()[static_cast<std::size_t>(d)],
                                          f.normal_axis() == d};
    return a;
}

// Integer-valued global function of a (wrapped) index: exact in double.
double value_at(int i, int j, int k) {
    return (i + 7) + 100.0 * (j + 7) + 10000.0 * (k + 7);
}

const std::array<std::array<bool, 3>, 4> periodicities{
    {{false, false, false}, {true, false, false}, {false, true, true}, {true, true, true}}};
const std::array<Stagger, 4> staggers{Stagger::cell, Stagger::face_x, Stagger::face_y,
                                      Stagger::face_z};

std::string describe(const std::array<int, 3>& dims, const std::array<bool, 3>& per, Stagger s,
                     int g) {
    std::string t = "dims " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                    std::to_string(dims[2]) + " periodic ";
    for (bool p : per) t += p ? "1" : "0";
    t += " stagger " + std::to_string(static_cast<int>(s)) + " ghost " + std::to_string(g);
    return t;
}

} // namespace

TEST_CASE("exchange: every ghost holds the global value at its wrapped index", "[mpi]") {
    const GridGeometry geom = test_grid();
    for (const auto& dims : test::factorisations(test::world_size()))
        for (const auto& per : periodicities)
            for (int g : {1, 2})
                for (Stagger s : staggers) {
                    auto dec = test::uneven(geom, per, MPI_COMM_WORLD, dims);
                    const Layout L(geom, dec, g);
                    Field f(L, s);
                    const auto ax = axes(f);
                    auto expected = [&](int i, int j, int k) {
                        return value_at(ax[0].wrap(i), ax[1].wrap(j), ax[2].wrap(k));
                    };
                    // owned and beyond-wall entries (as boundary conditions would set them)
                    // hold the function, the other ghosts a sentinel
                    Field::for_each(f.allocated(), [&](int i, int j, int k) {
                        const bool wall =
                            ax[0].beyond_wall(i) || ax[1].beyond_wall(j) || ax[2].beyond_wall(k);
                        f(i, j, k) =
                            f.owned().contains({i, j, k}) || wall ? expected(i, j, k) : -1.0;
                    });
                    exchange(f);
                    int wrong = 0;
                    Index3 first{};
                    Field::for_each(f.allocated(), [&](int i, int j, int k) {
                        if (f(i, j, k) != expected(i, j, k) && wrong++ == 0) first = {i, j, k};
                    });
                    INFO(describe(dec.dims(), per, s, g)
                         << " rank " << L.rank() << " first " << first[0] << "," << first[1] << ","
                         << first[2]);
                    CHECK(wrong == 0);
                }
}

TEST_CASE("reverse_sum: ghost contributions reach their owners, totals exact", "[mpi]") {
    const GridGeometry geom = test_grid();
    const int rank = test::world_rank();
    for (const auto& dims : test::factorisations(test::world_size()))
        for (const auto& per : periodicities)
            for (Stagger s : staggers) {
                const int g = 2;
                auto dec = test::uneven(geom, per, MPI_COMM_WORLD, dims);
                const Layout L(geom, dec, g);
                Field f(L, s);
                const auto ax = axes(f);
                // the expected sums on an extended global array (wall ghosts kept apart)
                const Index3 ext{ax[0].n + 1 + 2 * g, ax[1].n + 1 + 2 * g, ax[2].n + 1 + 2 * g};
                auto key = [&](int i, int j, int k) {
                    const int a = ax[0].wrap(i) + g, b = ax[1].wrap(j) + g, c = ax[2].wrap(k) + g;
                    return static_cast<std::size_t>((c * ext[1] + b) * ext[0] + a);
                };
                std::vector<double> sums(static_cast<std::size_t>(ext[0]) * ext[1] * ext[2], 0.0);
                double deposited = 0.0;
                Field::for_each(f.allocated(), [&](int i, int j, int k) {
                    const double v = (rank + 1) * (1 + (i + 2 * j + 3 * k + 40) % 5);
                    f(i, j, k) = v;
                    sums[key(i, j, k)] += v;
                    deposited += v;
                });
                MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()), MPI_DOUBLE,
                              MPI_SUM, MPI_COMM_WORLD);
                MPI_Allreduce(MPI_IN_PLACE, &deposited, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
                reverse_sum(f);
                // kept here: along every axis owned or beyond a wall; all else zero
                int wrong = 0;
                double kept_total = 0.0;
                Field::for_each(f.allocated(), [&](int i, int j, int k) {
                    const Index3 c{i, j, k};
                    bool kept = true;
                    for (std::size_t d = 0; d < 3; ++d)
                        kept = kept && ((c[d] >= f.owned().lo[d] && c[d] < f.owned().hi[d]) ||
                                        ax[d].beyond_wall(c[d]));
                    const double want = kept ? sums[key(i, j, k)] : 0.0;
                    if (f(i, j, k) != want) ++wrong;
                    if (kept) kept_total += f(i, j, k);
                });
                MPI_Allreduce(MPI_IN_PLACE, &kept_total, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
                INFO(describe(dec.dims(), per, s, g) << " rank " << L.rank());
                CHECK(wrong == 0);
                CHECK(kept_total == deposited); // exact: integer-valued doubles
            }
}

TEST_CASE("reverse_sum then exchange: a deposit is seen by every rank that stores it", "[mpi]") {
    // the coupling pattern: deposit into any stored cell, sum to owners, refresh the ghosts
    const GridGeometry geom = test_grid();
    auto dec = test::uneven(geom, {true, false, true}, MPI_COMM_WORLD);
    const Layout L(geom, dec, 2);
    Field f(L, Stagger::cell);
    // every rank deposits 1 into each of its stored cells that lies in the domain
    Field::for_each(f.allocated(), [&](int i, int j, int k) {
        const bool in_y = j >= 0 && j < geom.n[1];
        f(i, j, k) = in_y ? 1.0 : 0.0;
    });
    reverse_sum(f);
    exchange(f);
    // count how many ranks store each cell, the expected value
    std::vector<double> count(static_cast<std::size_t>(geom.n[0] * geom.n[1] * geom.n[2]), 0.0);
    auto wrapped = [&](int i, int n) { return ((i % n) + n) % n; };
    Field::for_each(f.allocated(), [&](int i, int j, int k) {
        if (j < 0 || j >= geom.n[1]) return;
        const int a = wrapped(i, geom.n[0]), c = wrapped(k, geom.n[2]);
        count[static_cast<std::size_t>((c * geom.n[1] + j) * geom.n[0] + a)] += 1.0;
    });
    MPI_Allreduce(MPI_IN_PLACE, count.data(), static_cast<int>(count.size()), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
    int wrong = 0;
    Field::for_each(f.allocated(), [&](int i, int j, int k) {
        if (j < 0 || j >= geom.n[1]) return;
        const int a = wrapped(i, geom.n[0]), c = wrapped(k, geom.n[2]);
        if (f(i, j, k) != count[static_cast<std::size_t>((c * geom.n[1] + j) * geom.n[0] + a)])
            ++wrong;
    });
    CHECK(wrong == 0);
}
