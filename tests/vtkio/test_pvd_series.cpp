// .pvd time series: append, re-open, truncate after a restart time, atomic rewrites, parsing of
// ParaView-written files and clear errors for malformed ones.
#include "vtkio/pvd_series.hpp"

#include "base/error.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace pyrobed;
using namespace pyrobed::vtkio;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
    const fs::path dir = fs::path("vtkio_unit_out") / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir / "particles.pvd";
}

} // namespace

TEST_CASE("pvd series: add, re-open, truncate, append", "[unit]") {
    const std::string path = fresh("pvd").string();
    const double t1 = 0.1 + 0.2; // 0.30000000000000004: must survive the text exactly
    {
        PvdSeries s(path);
        CHECK(s.entries().empty());
        CHECK_FALSE(fs::exists(path)); // nothing written before the first change
        s.add(0.0, "particles_000000000000.pvtp");
        s.add(t1, "particles_000000000100.pvtp");
        s.add(t1, "fluid_000000000100.pvtr", 1);
        s.add(0.6, "particles_000000000200.pvtp");
        s.add(0.9, "particles_000000000300.pvtp");
        CHECK_FALSE(fs::exists(path + ".tmp"));
    }
    PvdSeries r(path);
    REQUIRE(r.entries().size() == 5);
    CHECK(r.entries()[1] == PvdEntry{t1, 0, "particles_000000000100.pvtp"});
    CHECK(r.entries()[2] == PvdEntry{t1, 1, "fluid_000000000100.pvtr"});
    CHECK(r.entries()[4].time == 0.9);

    // Resume from the checkpoint at t = 0.6: the output at 0.9 is dropped, 0.6 kept.
    CHECK(r.truncate_after(0.6) == 1);
    CHECK(PvdSeries(path).entries().size() == 4);
    // The resumed run writes step 200 again: same time and part replace the entry.
    r.add(0.6, "particles_000000000200.pvtp");
    r.add(0.75, "particles_000000000250.pvtp");
    const PvdSeries again(path);
    REQUIRE(again.entries().size() == 5);
    CHECK(again.entries()[3].time == 0.6);
    CHECK(again.entries()[4] == PvdEntry{0.75, 0, "particles_000000000250.pvtp"});
    CHECK(again.entries() == r.entries());

    CHECK_THROWS_WITH(r.add(0.5, "x.pvtp"), Catch::Contains("time 0.5 is before the last entry"));
    CHECK_THROWS_AS(r.add(1.0, ""), InputError);
    CHECK(r.truncate_after(-1.0) == 5);
    CHECK(PvdSeries(path).entries().empty());
}

TEST_CASE("pvd text: escaping, ParaView-style files, malformed files", "[unit]") {
    const std::vector<PvdEntry> e{{1e-300, 0, "a&b <c>.pvtp"}, {2.5, 3, "q\"'.vtp"}};
    CHECK(parse_pvd(format_pvd(e), "x.pvd") == e);

    // As ParaView writes it: single quotes, extra attributes, no part.
    const std::string paraview = "<?xml version=\"1.0\"?>\n"
                                 "<VTKFile type='Collection' version='0.1'>\n"
                                 "<Collection>\n"
                                 "<DataSet timestep='1.5' group='' file='a_0.vtp'/>\n"
                                 "<DataSet timestep=\"3\" part=\"2\" file=\"b.vtp\" />\n"
                                 "</Collection>\n"
                                 "</VTKFile>\n";
    CHECK(parse_pvd(paraview, "pv.pvd") ==
          std::vector<PvdEntry>{{1.5, 0, "a_0.vtp"}, {3.0, 2, "b.vtp"}});

    CHECK_THROWS_WITH(parse_pvd("hello", "h.pvd"), Catch::Contains("h.pvd: not a ParaView"));
    CHECK_THROWS_WITH(parse_pvd("<VTKFile type=\"PolyData\">", "p.pvd"),
                      Catch::Contains("p.pvd:1: <VTKFile> is not of type \"Collection\""));
    CHECK_THROWS_WITH(parse_pvd("<VTKFile type='Collection'>\n<Collection>\n"
                                "<DataSet timestep='abc' file='a.vtp'/>",
                                "t.pvd"),
                      Catch::Contains("t.pvd:3: timestep \"abc\" is not a number"));
    CHECK_THROWS_WITH(parse_pvd("<VTKFile type='Collection'>\n<DataSet timestep='1'/>", "f.pvd"),
                      Catch::Contains("f.pvd:2: <DataSet> without a file attribute"));
    CHECK_THROWS_WITH(parse_pvd("<VTKFile type='Collection'>\n<DataSet file=a.vtp/>", "q.pvd"),
                      Catch::Contains("not quoted"));

    const std::string path = fresh("pvd_bad").string();
    std::ofstream(path) << "not xml at all\n";
    CHECK_THROWS_AS(PvdSeries(path), InputError);
    CHECK_THROWS_WITH(PvdSeries(path), Catch::Contains(path));
}
