// The pyrobed case schema: a good case field by field, overrides, the bad-input corpus and the
// generated reference docs/case-reference.md.
#include "base/error.hpp"
#include "simulation/case_schema.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace pyrobed;
using simulation::Case;

namespace {

const std::string good_path = "tests/config/good_case.toml";

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

std::string read_error(const std::string& path, const std::vector<std::string>& sets = {}) {
    try {
        simulation::read_case(path, sets);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST_CASE("the good case is read field by field", "[unit]") {
    const Case c = simulation::read_case(good_path, {});
    CHECK(c.file == good_path);
    CHECK(c.domain.lo_m.x == 0.0);
    CHECK(c.domain.hi_m.y == 0.1);
    CHECK(c.domain.hi_m.z == 0.2);
    CHECK(c.domain.periodic == std::array<bool, 3>{true, false, false});
    CHECK(c.domain.gravity_m_s2.z == -9.81);

    REQUIRE(c.materials.size() == 2);
    CHECK(c.materials[0].name == "sand");
    CHECK(c.materials[0].density_kg_m3 == 2500.0);
    CHECK(c.materials[1].name == "glass");
    CHECK(c.materials[1].density_kg_m3 == 2200.0); // integer literal accepted for a float

    REQUIRE(c.contact_pairs.size() == 5);
    const auto& p0 = c.contact_pairs[0];
    CHECK(p0.material_a == "sand");
    CHECK(p0.material_b == "sand");
    CHECK(p0.stiffness_n_m == 1000.0);
    CHECK(p0.restitution == 0.9);
    CHECK(p0.friction == 0.3);
    CHECK(p0.tangential_stiffness_ratio == 0.2857142857142857);
    CHECK(p0.tangential_damping_ratio == 0.5);
    CHECK(p0.where == "tests/config/good_case.toml:17:1");
    CHECK(c.contact_pairs[1].material_b == "wall");
    CHECK(c.contact_pairs[2].material_a == "glass");
    CHECK(c.contact_pairs[2].friction == 0.0);
    CHECK(c.contact_pairs[3].restitution == 1.0);

    REQUIRE(c.inserts.size() == 2);
    const auto& lat = c.inserts[0];
    CHECK(lat.kind == particles::InsertRegion::Kind::lattice);
    CHECK(lat.material == "sand");
    CHECK(lat.diameter_m == 0.002);
    CHECK(lat.lo_m.x == 0.0);
    CHECK(lat.hi_m.z == 0.05);
    CHECK(lat.spacing_m == 0.0025);
    CHECK(lat.velocity.kind == particles::VelocityInit::Kind::fixed);
    CHECK(lat.velocity.fixed_m_s.z == -1.0);
    CHECK(lat.where == "tests/config/good_case.toml:57:1");
    const auto& rnd = c.inserts[1];
    CHECK(rnd.kind == particles::InsertRegion::Kind::random);
    CHECK(rnd.material == "glass");
    CHECK(rnd.count == 500);
    CHECK(rnd.seed == 7);
    CHECK(rnd.lo_m.z == 0.1);
    CHECK(rnd.velocity.kind == particles::VelocityInit::Kind::gaussian);
    CHECK(rnd.velocity.sigma_m_s == 0.01);
    CHECK(rnd.velocity.seed == 99);

    CHECK(c.neighbor.skin_m == 0.0005);
    CHECK(c.neighbor.sort_every == 20);
    CHECK(c.time.dt_s == 1e-5);
    CHECK(c.time.steps == 20000);
    CHECK(c.stability.tc_ratio_warn == 30.0);
    CHECK(c.stability.tc_ratio_error == 5.0);
    CHECK_FALSE(c.stability.allow_low_tc_ratio);
    CHECK(c.stability.overlap_warn == 0.05);
    CHECK(c.stability.overlap_error == 0.25);
    CHECK(c.stability.check_every == 50);
    CHECK(c.parallel.rebalance_threshold == 1.1);
    CHECK(c.parallel.rebalance_check_every == 10);
    CHECK(c.parallel.ranks_per_axis == std::array<int, 3>{2, 1, 0});
    CHECK(c.output.thermo_every == 1000);
}

TEST_CASE("the resolved TOML holds overrides and defaults and reads back the same", "[unit]") {
    const Case c = simulation::read_case(
        good_path,
        {"time.steps=100", "contact.pairs[0].friction=0.2", "domain.periodic=[true,true,false]",
         "materials[0].name=grit", "contact.pairs[0].materials=[\"grit\", \"grit\"]",
         "contact.pairs[1].materials=[\"grit\", \"wall\"]",
         "contact.pairs[2].materials=[\"glass\", \"grit\"]", "insert[0].material=grit",
         "output.thermo_every=10"});
    CHECK(c.time.steps == 100);
    CHECK(c.contact_pairs[0].friction == 0.2);
    CHECK(c.domain.periodic == std::array<bool, 3>{true, true, false});
    CHECK(c.materials[0].name == "grit");
    CHECK(c.output.thermo_every == 10);
    CHECK(c.resolved_toml.find("steps = 100") != std::string::npos);
    CHECK(c.resolved_toml.find("thermo_every = 10") != std::string::npos);
    CHECK(c.resolved_toml.find("sort_every = 20") != std::string::npos); // a default

    const Case again = simulation::parse_case(c.resolved_toml, "resolved.toml", {});
    CHECK(again.resolved_toml == c.resolved_toml);
    CHECK(again.time.steps == 100);
    CHECK(again.materials[0].name == "grit");
    CHECK(again.inserts[1].velocity.seed == 99);
}

TEST_CASE("override errors", "[unit]") {
    CHECK(read_error(good_path, {"time.step=5"}) ==
          "--set time.step=5: unknown key 'time.step'; did you mean 'time.steps'?");
    CHECK(read_error(good_path, {"contact.pairs[0].fricton=0.2"}) ==
          "--set contact.pairs[0].fricton=0.2: unknown key 'contact.pairs[0].fricton'; did you "
          "mean 'contact.pairs[0].friction'?");
    CHECK(read_error(good_path, {"tim.steps=5"}) ==
          "--set tim.steps=5: unknown key 'tim.steps'; did you mean 'time'?");
    CHECK(read_error(good_path, {"time.steps=-1"}) ==
          "--set time.steps=-1: time.steps = -1 (-) is out of range; allowed [0, 1e15]");
    CHECK(read_error(good_path, {"contact.pairs[0].restitution=1.5"}) ==
          "--set contact.pairs[0].restitution=1.5: contact.pairs[0].restitution = 1.5 (-) is out "
          "of range; allowed (0, 1]");
    CHECK(read_error(good_path, {"contact.pairs[7].friction=0.1"}) ==
          "--set contact.pairs[7].friction=0.1: contact.pairs[7] does not exist; the case has 5 "
          "[[contact.pairs]] entries");
    CHECK(read_error(good_path, {"domain.periodic=[true,false]"}) ==
          "--set domain.periodic=[true,false]: domain.periodic = [true, false] has the wrong "
          "type; expected an array of 3 bools");
    CHECK(read_error(good_path, {"materials[0].name=wall"}) ==
          "--set materials[0].name=wall: materials[0].name = \"wall\" is invalid: 'wall' is "
          "reserved for the domain walls");
    CHECK(
        read_error(good_path, {"insert[0].kind=file"})
            .rfind(
                "tests/config/good_case.toml:57:1: missing required key 'insert[0].file' (string) "
                "for kind = 'file'",
                0) == 0);
    CHECK(read_error(good_path, {"stability.tc_ratio_error=40"}) ==
          "--set stability.tc_ratio_error=40: stability.tc_ratio_error = 40 (-) must be smaller "
          "than stability.tc_ratio_warn = 30.0");
}

TEST_CASE("unreadable case files name the file", "[unit]") {
    CHECK(read_error("tests/config/no_such_case.toml") ==
          "cannot read case file 'tests/config/no_such_case.toml': No such file or directory");
    CHECK(read_error("tests/config") == "cannot read case file 'tests/config': it is a directory");
}

TEST_CASE("file inserts resolve paths relative to the case file, absolute in the resolved case",
          "[unit]") {
    const std::string text = slurp(good_path);
    const std::string with_file = text + "\n[[insert]]\nkind = \"file\"\nmaterial = \"sand\"\n"
                                         "diameter_m = 0.002\nfile = \"good_case.toml\"\n";
    const Case c = simulation::parse_case(with_file, "tests/config/case.toml", {});
    REQUIRE(c.inserts.size() == 3);
    CHECK(c.inserts[2].kind == particles::InsertRegion::Kind::file);
    // absolute: the resolved case is RUN/case.toml, which resume reads from the run directory
    const std::string expected = std::filesystem::absolute("tests/config/good_case.toml").string();
    CHECK(c.inserts[2].file == expected);
    CHECK_THAT(c.resolved_toml, Catch::Contains("file = '" + expected + "'"));
}

TEST_CASE("mass-inlet patches are read from [[gas.mass_inlets]]", "[unit]") {
    const std::string text = slurp("cases/verify/small_bed.toml") +
                             "\n[[gas.mass_inlets]]\nface = \"x_hi\"\nlo_m = [0.0, 0.01]\n"
                             "hi_m = [0.002, 0.012]\nmass_flow_kg_s = 2e-6\nramp_s = 0.01\n"
                             "\n[[gas.mass_inlets]]\nface = \"y_lo\"\nlo_m = [0.001, 0.0]\n"
                             "hi_m = [0.003, 0.002]\nmass_flow_kg_s = 1e-6\n";
    const Case c = simulation::parse_case(text, "inline.toml", {});
    REQUIRE(c.gas.bc.mass_inlets.size() == 2);
    const auto& a = c.gas.bc.mass_inlets[0];
    CHECK(a.axis == 0);
    CHECK(a.side == +1);
    CHECK(a.lo == std::array<double, 2>{0.0, 0.01});
    CHECK(a.hi == std::array<double, 2>{0.002, 0.012});
    CHECK(a.mass_flow == 2e-6);
    const auto& b = c.gas.bc.mass_inlets[1];
    CHECK(b.axis == 1);
    CHECK(b.side == -1);
    CHECK(c.gas.mass_inlet_ramp_s == std::vector<double>{0.01, 0.0});
    // float2 overrides, and patches without a gas model
    const Case o =
        simulation::parse_case(text, "inline.toml", {"gas.mass_inlets[1].hi_m=[0.004, 0.002]"});
    CHECK(o.gas.bc.mass_inlets[1].hi[0] == 0.004);
    const std::string dem_only = text.substr(0, text.find("[gas]")) + "[gas]\nmodel = \"none\"\n" +
                                 text.substr(text.find("[[gas.mass_inlets]]"));
    std::string msg;
    try {
        simulation::parse_case(dem_only, "inline.toml", {});
    } catch (const InputError& e) {
        msg = e.what();
    }
    CHECK(msg == "inline.toml:49:1: [[gas.mass_inlets]] needs gas.model = \"isothermal\" or "
                 "\"thermal\" (the gas model is \"none\")");
}

TEST_CASE("the thermal gas keys are read into GasParams and the boundary conditions", "[unit]") {
    std::string text = slurp("cases/verify/small_bed.toml") +
                       "\n[[gas.mass_inlets]]\nface = \"x_hi\"\nlo_m = [0.0, 0.01]\n"
                       "hi_m = [0.002, 0.012]\nmass_flow_kg_s = 2e-6\ntemperature_k = 300.0\n";
    const std::vector<std::string> sets = {
        "gas.model=\"thermal\"",         "gas.heat_capacity_j_kg_k=1121.0",
        "gas.conductivity_w_m_k=0.0565", "gas.z_lo_temperature_k=873.0",
        "gas.x_lo_thermal=\"fixed\"",    "gas.x_lo_wall_temperature_k=700.0"};
    const Case c = simulation::parse_case(text, "inline.toml", sets);
    const auto& g = c.gas;
    CHECK(g.params.model == fluid::GasModel::thermal);
    CHECK(g.params.heat_capacity == 1121.0);
    CHECK(g.params.conductivity == 0.0565);
    CHECK(g.params.temperature == 773.0); // the initial temperature
    CHECK(g.bc.at(2, -1).temperature == 873.0);
    CHECK(g.bc.at(0, -1).thermal == fluid::WallThermal::fixed);
    CHECK(g.bc.at(0, -1).temperature == 700.0);
    CHECK(g.bc.at(0, +1).thermal == fluid::WallThermal::adiabatic); // the default
    REQUIRE(g.bc.mass_inlets.size() == 1);
    CHECK(g.bc.mass_inlets[0].temperature == 300.0);
    // the isothermal case stays isothermal, with no temperatures on its faces
    const Case iso = simulation::parse_case(slurp("cases/verify/small_bed.toml"), "iso.toml", {});
    CHECK(iso.gas.params.model == fluid::GasModel::isothermal);
    CHECK(iso.gas.bc.at(2, -1).temperature == 0.0);
}

TEST_CASE("bad-input corpus: each file gives exactly its expected error", "[unit]") {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator("tests/config/bad_input"))
        if (e.path().extension() == ".toml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    CHECK(files.size() >= 30);
    for (const auto& f : files) {
        const std::string path = "tests/config/bad_input/" + f.filename().string();
        // Expected message: the "# expect: " lines at the top, one per error line.
        std::ifstream in(f);
        std::string line, expected;
        std::vector<std::string> sets;
        while (std::getline(in, line)) {
            if (line.rfind("# expect: ", 0) == 0) {
                if (!expected.empty()) expected += '\n';
                expected += line.substr(10);
            } else if (line.rfind("# set: ", 0) == 0) {
                sets.push_back(line.substr(7));
            } else {
                break;
            }
        }
        INFO(path);
        REQUIRE_FALSE(expected.empty());
        CHECK(read_error(path, sets) == expected);
    }
}

TEST_CASE("docs/case-reference.md is generated from the schema", "[unit]") {
    const std::string generated = simulation::case_reference_markdown();
    if (std::getenv("PYROBED_UPDATE_DOCS")) {
        std::ofstream("docs/case-reference.md", std::ios::binary) << generated;
    }
    const std::string stored = slurp("docs/case-reference.md");
    INFO("docs/case-reference.md is out of date; regenerate it with "
         "`build/app/pyrobed schema > docs/case-reference.md` (or "
         "`PYROBED_UPDATE_DOCS=1 build/tests/config/test_config`)");
    CHECK(stored == generated);
}
