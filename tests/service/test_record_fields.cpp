// The particle record kinds from the particle field registry (service/record_fields.hpp): which
// fields become extra columns for a cold, a thermal and a coupled scene, the layout hash that
// tells the layouts apart, and the generic fill of the columns from a store.
#include "insitu/record.hpp"
#include "particles/particle_store.hpp"
#include "service/record_fields.hpp"
#include "simulation/case_schema.hpp"
#include "thermal/particle_fields.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace pyrobed;
using insitu::KindId;

namespace {

simulation::Case load(const std::string& relative) {
    const std::string file = std::string(PYROBED_SOURCE_DIR) + "/" + relative;
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return simulation::parse_case(text.str(), file, {});
}

std::vector<std::string> names(const std::vector<insitu::FieldSpec>& fields) {
    std::vector<std::string> out;
    for (const auto& f : fields) out.push_back(f.name);
    return out;
}

/// Restores the core-only kinds when a test leaves (the other tests configure their own).
struct ResetKinds {
    ~ResetKinds() { insitu::configure_particle_kinds({}); }
};

} // namespace

TEST_CASE("particle kinds from the registry: four extra sample columns with heat, the drag with "
          "a gas, none without",
          "[unit]") {
    ResetKinds reset;
    const auto cold = service::particle_record_columns(load("tests/service/mixing_bed.toml"));
    const auto hot = service::particle_record_columns(load("tests/service/thermal_bed.toml"));
    const auto gas = service::particle_record_columns(load("cases/verify/small_bed.toml"));
    const std::vector<std::string> thermal = {"temperature", "heat_convection", "heat_contact",
                                              "heat_pfp"};
    CHECK(cold.sample.empty());
    // the coupling's fields are its inner state, except the drag it applied (Vec3, N)
    REQUIRE(names(gas.sample) == std::vector<std::string>{"drag_force"});
    CHECK((gas.sample[0].components == 3 && gas.sample[0].unit == "N"));
    CHECK(names(hot.sample) == thermal);
    CHECK(hot.sample[0].unit == "K");
    CHECK(hot.sample[1].unit == "W");
    for (const auto& f : hot.sample) CHECK((f.type == insitu::FieldType::f64 && f.components == 1));
    // snapshots (VTK): the core's exported mass, then the thermal fields
    CHECK(names(cold.snapshot) == std::vector<std::string>{"mass"});
    CHECK(names(gas.snapshot) == std::vector<std::string>{"mass", "drag_force"});
    std::vector<std::string> hot_snapshot = {"mass"};
    hot_snapshot.insert(hot_snapshot.end(), thermal.begin(), thermal.end());
    CHECK(names(hot.snapshot) == hot_snapshot);

    insitu::configure_particle_kinds(cold);
    const auto cold_hash = insitu::record_kind(KindId::particle_sample).layout_hash();
    const auto cold_snapshot_hash = insitu::record_kind(KindId::particle_snapshot).layout_hash();
    CHECK(insitu::record_kind(KindId::particle_sample).fields.size() == 5);
    service::configure_particle_records(load("tests/service/thermal_bed.toml"));
    CHECK(insitu::record_kind(KindId::particle_sample).fields.size() == 9);
    CHECK(insitu::record_kind(KindId::particle_sample).layout_hash() != cold_hash);
    CHECK(insitu::record_kind(KindId::particle_snapshot).layout_hash() != cold_snapshot_hash);
}

TEST_CASE("the extra columns are filled from the registry generically (double, Vec3, ints)",
          "[unit]") {
    ResetKinds reset;
    particles::ParticleStore p;
    const auto th = thermal::ParticleFields::declare(p);
    // fields of a module that does not exist: a Vec3 and an int field, exported and recorded
    particles::FieldInfo info{"test_vector", "m/s", true,  particles::GhostMode::none, true, true,
                              true,          0.0,   "test"};
    const auto vec = p.declare<Vec3>(info);
    info.name = "test_count";
    const auto count = p.declare<std::int32_t>(info);
    for (std::uint64_t i = 0; i < 3; ++i)
        p.add(10 + i, 0, 1e-3, 1e-6 * static_cast<double>(i + 1), {0, 0, 0}, {0, 0, 0});
    p[th.temperature] = {300.0, 600.5, 900.25};
    p[th.heat_contact] = {-1.5, 0.0, 1.5};
    p[vec] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
    p[count] = {-1, 0, 7};

    const auto cols = service::particle_record_columns(p);
    insitu::configure_particle_kinds(cols);
    REQUIRE(names(cols.sample) == std::vector<std::string>{"temperature", "heat_convection",
                                                           "heat_contact", "heat_pfp",
                                                           "test_vector", "test_count"});
    CHECK(cols.sample[4].components == 3);
    CHECK(cols.sample[5].type == insitu::FieldType::i32);
    insitu::RecordBatch s(KindId::particle_sample, 0, 0.0, 0, 3);
    service::fill_extra_columns(p, s);
    CHECK(std::vector<double>(s.column<double>("temperature").begin(),
                              s.column<double>("temperature").end()) == p[th.temperature]);
    CHECK(s.column<double>("heat_contact")[2] == 1.5);
    const auto v = s.column<double>("test_vector");
    CHECK(std::vector<double>(v.begin(), v.end()) ==
          std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9});
    CHECK(s.column<std::int32_t>("test_count")[0] == -1);
    CHECK(s.column<std::int32_t>("test_count")[2] == 7);

    insitu::RecordBatch snap(KindId::particle_snapshot, 0, 0.0, 0, 3);
    service::fill_extra_columns(p, snap);
    CHECK(snap.column<double>("mass")[1] == p.mass[1]);
    CHECK(snap.column<double>("temperature")[1] == 600.5);
}
