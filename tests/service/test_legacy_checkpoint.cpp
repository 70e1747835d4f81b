// Checkpoints written before the particle field registry (tests/data/checkpoint_b23db71, by
// pyrobed b23db71) still load: the same scenes resume and run on; a scene that needs a field
// the file does not have either gives it its declared default or refuses the file with a
// message that names the field.
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "checkpoint/h5_file.hpp"
#include "service/checkpoints.hpp"
#include "service/gas_state_section.hpp"
#include "service/simulation_state.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace pyrobed;

namespace {

const std::string data = std::string(PYROBED_SOURCE_DIR) + "/tests/data/checkpoint_b23db71/";

std::string read_text(const std::string& path) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Resumes `scene` (case text) from `file` and runs `steps` steps; returns the step reached.
std::int64_t resume_and_run(const std::string& scene, const std::string& file, int steps) {
    const auto c = simulation::parse_case(scene, data + "scene.toml", {});
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(sim, MPI_COMM_WORLD));
    if (c.gas.enabled) reg.add(service::gas_section(sim));
    service::read_checkpoint(file, reg, MPI_COMM_WORLD);
    for (int k = 0; k < steps; ++k) sim.step();
    sim.check_health();
    return sim.step_count();
}

} // namespace

TEST_CASE("checkpoints from before the field registry resume on any rank count", "[mpi]") {
    for (const char* kind : {"dem", "gas"}) {
        const std::string scene = read_text(data + "small_bed_" + kind + ".toml");
        REQUIRE(!scene.empty());
        CHECK(resume_and_run(scene, data + "small_bed_" + kind + "_000100.h5", 50) == 150);
    }
}

TEST_CASE("a scene with heat refuses a checkpoint without temperatures, naming the field",
          "[mpi]") {
    std::string scene = read_text(data + "small_bed_dem.toml");
    const auto after = [&](const std::string& anchor, const std::string& text) {
        const auto at = scene.find(anchor);
        REQUIRE(at != std::string::npos);
        scene.insert(at + anchor.size(), text);
    };
    after("density_kg_m3 = 2649.0\n", "heat_capacity_j_kg_k = 800.0\nconductivity_w_m_k = 1.0\n");
    after("velocity_sigma_m_s = 0.05\n", "temperature_k = 773.0\n");
    scene += "\n[heat]\nmodel = \"particles\"\nconvection = false\ncontact_conduction = "
             "\"batchelor_obrien\"\npfp_conduction = \"none\"\nevery_steps = 1\n"
             "walls = \"adiabatic\"\n";
    try {
        resume_and_run(scene, data + "small_bed_dem_000100.h5", 1);
        FAIL("the checkpoint without temperatures was accepted");
    } catch (const checkpoint::CheckpointError& e) {
        const std::string what = e.what();
        CHECK_THAT(what, Catch::Contains("no particle field 'temperature' (K, declared by "
                                         "thermal)"));
        CHECK_THAT(what, Catch::Contains("small_bed_dem_000100.h5"));
    }
}
