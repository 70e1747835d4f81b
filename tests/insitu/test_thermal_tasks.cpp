// The particle kinds' configured columns (what the run service derives from the particle field
// registry) and the thermal tasks on hand-made particles: temperature statistics per material
// and height, heat sums and shares, the exact min/max merge. One process, no transport.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "base/error.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"
#include "insitu/exact.hpp"
#include "insitu/record.hpp"
#include "insitu/thermal_tasks.hpp"
#include "insitu/window_tasks.hpp"
#include "insitu/wire.hpp"

using namespace pyrobed;
using namespace pyrobed::insitu;

namespace {

/// The thermal module's recorded fields, as the registry gives them (thermal/particle_fields).
ParticleKindColumns thermal_columns() {
    ParticleKindColumns c;
    c.sample = {{"temperature", FieldType::f64, 1, "K"},
                {"heat_convection", FieldType::f64, 1, "W"},
                {"heat_contact", FieldType::f64, 1, "W"},
                {"heat_pfp", FieldType::f64, 1, "W"}};
    c.snapshot = c.sample;
    return c;
}

/// Configures the kinds for a scope and restores the core-only kinds after it (other tests of
/// the binary expect them).
struct KindsFor {
    explicit KindsFor(ParticleKindColumns c) { configure_particle_kinds(std::move(c)); }
    ~KindsFor() { configure_particle_kinds({}); }
    KindsFor(const KindsFor&) = delete;
    KindsFor& operator=(const KindsFor&) = delete;
};

struct Grain {
    std::int32_t material;
    double z, temperature, q_convection, q_contact, q_pfp;
};

RecordBatch thermal_batch(std::int64_t step, int source, const std::vector<Grain>& grains) {
    RecordBatch b(KindId::particle_sample, step, 1e-3 * static_cast<double>(step), source,
                  grains.size());
    for (std::size_t i = 0; i < grains.size(); ++i) {
        const Grain& g = grains[i];
        b.column<std::uint64_t>(sample_field::id)[i] = 100 * static_cast<std::uint64_t>(source) + i;
        b.column<std::int32_t>(sample_field::material)[i] = g.material;
        b.column<double>(sample_field::diameter)[i] = 1e-3;
        b.column<double>(sample_field::x)[3 * i + 2] = g.z;
        b.column<double>(temperature_column)[i] = g.temperature;
        b.column<double>(heat_convection_column)[i] = g.q_convection;
        b.column<double>(heat_contact_column)[i] = g.q_contact;
        b.column<double>(heat_pfp_column)[i] = g.q_pfp;
    }
    return b;
}

AnalysisConfig thermal_config() {
    AnalysisConfig c;
    c.sample_every = 1;
    c.window_steps = 2;
    c.material_count = 2;
    c.height_bins = 2; // [0, 0.5), [0.5, 1)
    c.z_min = 0.0;
    c.z_max = 1.0;
    c.tasks = {"temperature_profile", "heat_rates"};
    return c;
}

// Two sample steps in one window; material 7 counts as "other" (slot 2), z = 2 m is above the
// bins (only in the all-heights statistics).
const std::vector<Grain> step0 = {{0, 0.25, 400, 2.0, 1.0, 0.5},
                                  {0, 0.75, 500, 2.0, -1.0, 0.5},
                                  {1, 0.25, 300, 0.0, 3.0, 1.0},
                                  {7, 2.0, 1000, 1.0, 1.0, 1.0}};
const std::vector<Grain> step1 = {{0, 0.25, 450, 1.0, 2.0, 0.25}, {1, 0.75, 350, 0.0, 1.0, 0.0}};

std::vector<double> reals_of(const ResultFile& f, const char* group, const char* name) {
    const Dataset* d = f.find(group)->find(name);
    REQUIRE(d != nullptr);
    return std::get<std::vector<double>>(d->data);
}
std::vector<std::int64_t> ints_of(const ResultFile& f, const char* group, const char* name) {
    const Dataset* d = f.find(group)->find(name);
    REQUIRE(d != nullptr);
    return std::get<std::vector<std::int64_t>>(d->data);
}

} // namespace

TEST_CASE("particle kinds: configured columns follow the core columns and change the layout hash",
          "[unit]") {
    const std::uint64_t core_hash = record_kind(KindId::particle_sample).layout_hash();
    std::vector<std::byte> thermal_message;
    {
        KindsFor thermal(thermal_columns());
        const RecordKind& s = record_kind(KindId::particle_sample);
        REQUIRE(s.fields.size() == 9);
        CHECK(s.index("v") == sample_field::v);
        CHECK(s.index("temperature") == sample_field::first_extra);
        CHECK(s.index("heat_pfp") == sample_field::first_extra + 3);
        CHECK(record_kind(KindId::particle_snapshot).index("temperature") ==
              snapshot_field::first_extra);
        CHECK(s.layout_hash() != core_hash);
        CHECK(particle_kind_columns() == thermal_columns());
        thermal_message = encode_batch(thermal_batch(0, 0, step0));
        CHECK(decode_batch(thermal_message).column<double>("temperature")[3] == 1000.0);
        // a repeated or core name is refused, and the kinds stay as they were
        ParticleKindColumns bad = thermal_columns();
        bad.sample.push_back({"x", FieldType::f64, 3, "m"});
        CHECK_THROWS_AS(configure_particle_kinds(bad), InternalError);
        bad.sample.back() = bad.sample.front();
        CHECK_THROWS_AS(configure_particle_kinds(bad), InternalError);
        CHECK(record_kind(KindId::particle_sample).fields.size() == 9);
    }
    // a receiver configured for a cold scene refuses the thermal sender's message
    CHECK(record_kind(KindId::particle_sample).fields.size() == 5);
    CHECK(record_kind(KindId::particle_sample).layout_hash() == core_hash);
    CHECK_THROWS_WITH(decode_batch(thermal_message), Catch::Contains("different field layout"));
}

TEST_CASE("thermal tasks are offered and accepted only when the records carry their fields",
          "[unit]") {
    AnalysisConfig c;
    const auto cold_defaults = default_tasks(c);
    CHECK(std::find(cold_defaults.begin(), cold_defaults.end(), "temperature_profile") ==
          cold_defaults.end());
    c.tasks = {"temperature_profile"};
    try {
        validate(c);
        FAIL("a thermal task without temperature in the records was accepted");
    } catch (const InputError& e) {
        CHECK_THAT(e.what(), Catch::Contains("analysis.tasks = \"temperature_profile\"") &&
                                 Catch::Contains("temperature") &&
                                 Catch::Contains("[heat] model = \"particles\""));
    }
    KindsFor thermal(thermal_columns());
    CHECK_NOTHROW(validate(c));
    AnalysisConfig d;
    const auto hot_defaults = default_tasks(d);
    CHECK(hot_defaults.size() == cold_defaults.size() + 2);
    CHECK(hot_defaults.back() == "heat_rates");
}

TEST_CASE("temperature_profile and heat_rates: statistics of hand-made particles", "[unit]") {
    KindsFor thermal(thermal_columns());
    const AnalysisConfig c = thermal_config();
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    engine.consume(thermal_batch(0, 0, step0));
    engine.consume(thermal_batch(1, 0, step1));
    engine.finish();
    REQUIRE(engine.history().size() == 1);
    CHECK(engine.history()[0].complete);
    const ResultFile f = engine.result_file();

    // [window, material (0, 1, other), bin]: counts, and mean/min/max in K
    CHECK(ints_of(f, "temperature_profile", "count") ==
          std::vector<std::int64_t>{2, 1, 1, 1, 0, 0});
    const auto mean = reals_of(f, "temperature_profile", "mean_temperature");
    CHECK(mean[0] == 425.0); // (400 + 450) / 2: exact in fixed point and in the division
    CHECK(mean[1] == 500.0);
    CHECK(mean[2] == 300.0);
    CHECK(mean[3] == 350.0);
    CHECK(std::isnan(mean[4])); // no particle of "other" inside the bins
    CHECK(reals_of(f, "temperature_profile", "min_temperature")[0] == 400.0);
    CHECK(reals_of(f, "temperature_profile", "max_temperature")[0] == 450.0);
    CHECK(ints_of(f, "temperature_profile", "count_all_heights") ==
          std::vector<std::int64_t>{3, 2, 1});
    const auto mean_all = reals_of(f, "temperature_profile", "mean_temperature_all_heights");
    CHECK(mean_all[0] == 450.0); // (400 + 500 + 450) / 3
    CHECK(mean_all[2] == 1000.0);
    CHECK(reals_of(f, "temperature_profile", "min_temperature_all_heights")[1] == 300.0);
    CHECK(reals_of(f, "temperature_profile", "max_temperature_all_heights")[0] == 500.0);

    // heat sums per material (W summed over particle-samples), means per sample step, shares
    CHECK(ints_of(f, "heat_rates", "count") == std::vector<std::int64_t>{3, 2, 1});
    CHECK(reals_of(f, "heat_rates", "sum_convection") == std::vector<double>{5.0, 0.0, 1.0});
    CHECK(reals_of(f, "heat_rates", "sum_contact") == std::vector<double>{2.0, 4.0, 1.0});
    CHECK(reals_of(f, "heat_rates", "sum_pfp") == std::vector<double>{1.25, 1.0, 1.0});
    CHECK(reals_of(f, "heat_rates", "mean_contact") == std::vector<double>{1.0, 2.0, 0.5});
    // material 0: Q = 5 + 2 + 1.25 = 8.25 W; convection 5 / 8.25, conduction 3.25 / 8.25
    const auto conv = reals_of(f, "heat_rates", "share_convection");
    const auto cond = reals_of(f, "heat_rates", "share_conduction");
    CHECK(conv[0] == 5.0 / 8.25);
    CHECK(cond[0] == 3.25 / 8.25);
    CHECK(conv[1] == 0.0);
    CHECK(cond[1] == 1.0);
    for (std::size_t m = 0; m < 3; ++m)
        CHECK(std::fabs(conv[m] + cond[m] - 1.0) <= 2 * std::numeric_limits<double>::epsilon());
    CHECK(reals_of(f, "heat_rates", "share_contact")[0] == 2.0 / 8.25);

    // the status summary: T_p per material of the window
    const auto summaries = engine.summaries();
    REQUIRE(summaries.size() == 2);
    REQUIRE(summaries[0].temperature.size() == 3);
    CHECK(summaries[0].temperature[1].material == 1);
    CHECK(summaries[0].temperature[1].mean == 325.0);
    CHECK(summaries[0].temperature[1].min == 300.0);
    CHECK(summaries[0].temperature[1].max == 350.0);
    CHECK(summaries[0].plot_x.size() == 2);
}

TEST_CASE("thermal tasks: the result does not depend on how the particles are split and ordered",
          "[unit]") {
    KindsFor thermal(thermal_columns());
    const AnalysisConfig c = thermal_config();
    // one source with every particle against two sources with parts, delivered in reverse
    AnalysisEngine one(c, MPI_COMM_SELF, 1, 0, 1, {});
    one.consume(thermal_batch(0, 0, step0));
    one.consume(thermal_batch(1, 0, step1));
    one.finish();
    AnalysisEngine two(c, MPI_COMM_SELF, 2, 0, 1, {});
    const std::vector<Grain> a(step0.begin(), step0.begin() + 2), b(step0.begin() + 2, step0.end());
    two.consume(thermal_batch(0, 1, b));
    two.consume(thermal_batch(0, 0, a));
    two.consume(thermal_batch(1, 1, step1));
    two.consume(thermal_batch(1, 0, {}));
    two.finish();
    std::string why;
    CHECK(same_bits(one.result_file(), two.result_file(), &why));
    INFO(why);

    // the min/max merge of partial accumulators: commutative, zero is its identity
    const auto tasks = make_window_tasks(c);
    const WindowTask& t = *tasks[0];
    std::vector<Exact> pa(t.accumulator_size()), pb(pa.size()), whole(pa.size()), zero(pa.size());
    t.accumulate(thermal_batch(0, 0, a), 0, pa);
    t.accumulate(thermal_batch(0, 0, b), 0, pb);
    t.accumulate(thermal_batch(0, 0, step0), 0, whole);
    std::vector<Exact> ab = pa, ba = pb, z = zero;
    t.merge(ab, pb);
    t.merge(ba, pa);
    t.merge(z, whole);
    CHECK(ab == whole);
    CHECK(ba == whole);
    CHECK(z == whole);
    t.merge(ab, zero);
    CHECK(ab == whole);
}
