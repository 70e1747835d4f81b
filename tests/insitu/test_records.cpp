// Unit tests of the in-situ building blocks: record kinds, the wire format, configuration
// validation, fixed-point accumulation and window (de)serialization. One process, no transport.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "base/error.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"
#include "insitu/exact.hpp"
#include "insitu/record.hpp"
#include "insitu/window.hpp"
#include "insitu/window_tasks.hpp"
#include "insitu/wire.hpp"

using namespace pyrobed;
using namespace pyrobed::insitu;

namespace {

RecordBatch sample_batch(std::size_t n) {
    RecordBatch b(KindId::particle_sample, 120, 0.012, 3, n);
    auto id = b.column<std::uint64_t>(sample_field::id);
    auto mat = b.column<std::int32_t>(sample_field::material);
    auto d = b.column<double>(sample_field::diameter);
    auto x = b.column<double>(sample_field::x);
    auto v = b.column<double>(sample_field::v);
    for (std::size_t i = 0; i < n; ++i) {
        id[i] = 1000 - 7 * i;
        mat[i] = static_cast<std::int32_t>(i % 3) - 1;
        d[i] = 1e-3 * (1.0 + 0.01 * static_cast<double>(i));
        for (int c = 0; c < 3; ++c) {
            x[3 * i + c] = 0.1 * static_cast<double>(i) + c;
            v[3 * i + c] = -0.5 * static_cast<double>(i) + 1e-17 * c;
        }
    }
    return b;
}

bool same_columns(const RecordBatch& a, const RecordBatch& b) {
    const double ta = a.time(), tb = b.time();
    if (a.kind_id() != b.kind_id() || a.size() != b.size() || a.step() != b.step() ||
        a.source() != b.source() || std::memcmp(&ta, &tb, sizeof(double)) != 0)
        return false;
    for (std::size_t f = 0; f < a.columns().size(); ++f) {
        const bool same = std::visit(
            [&](const auto& va) {
                const auto& vb = std::get<std::decay_t<decltype(va)>>(b.columns()[f]);
                return va.size() == vb.size() &&
                       (va.empty() ||
                        std::memcmp(va.data(), vb.data(), va.size() * sizeof(va[0])) == 0);
            },
            a.columns()[f]);
        if (!same) return false;
    }
    return true;
}

std::string error_of(const AnalysisConfig& c) {
    try {
        validate(c);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST_CASE("record kinds: index constants match the field tables", "[unit]") {
    const RecordKind& s = record_kind(KindId::particle_sample);
    CHECK(s.index("id") == sample_field::id);
    CHECK(s.index("material") == sample_field::material);
    CHECK(s.index("diameter") == sample_field::diameter);
    CHECK(s.index("x") == sample_field::x);
    CHECK(s.index("v") == sample_field::v);
    const RecordKind& p = record_kind(KindId::particle_snapshot);
    CHECK(p.index("omega") == snapshot_field::omega);
    CHECK(p.index("v") == snapshot_field::v);
    const RecordKind& st = record_kind(KindId::status);
    CHECK(st.index("step") == status_field::step);
    CHECK(st.index("max_overlap_ratio") == status_field::max_overlap_ratio);
    const RecordKind& g = record_kind(KindId::gas_sample);
    CHECK(g.index("cell") == gas_sample_field::cell);
    CHECK(g.index("eps_f") == gas_sample_field::eps_f);
    CHECK(g.index("p") == gas_sample_field::p);
    CHECK(g.index("T_f") == gas_sample_field::T_f);
    CHECK_FALSE(st.every_rank);
    CHECK(s.layout_hash() != p.layout_hash());
    for (int k = 0; k < kind_count; ++k)
        CHECK(record_kinds()[static_cast<std::size_t>(k)].id == static_cast<KindId>(k));
}

TEST_CASE("status kind: the budget columns, and particles_by_material once configured", "[unit]") {
    const std::uint64_t plain = record_kind(KindId::status).layout_hash();
    CHECK(record_kind(KindId::status).find("particles_by_material") < 0);
    CHECK(record_kind(KindId::status).index("budget_step") > status_field::max_overlap_ratio);
    CHECK(record_kind(KindId::status).find("yield_tar") >= 0);
    CHECK(record_kind(KindId::status).find("exited_particles") >= 0);
    configure_status_kind(3);
    const RecordKind& st = record_kind(KindId::status);
    const int at = st.index("particles_by_material");
    CHECK(st.fields[static_cast<std::size_t>(at)].components == 3);
    CHECK(st.fields[static_cast<std::size_t>(at)].type == FieldType::i64);
    CHECK(st.layout_hash() != plain); // a sender configured otherwise is refused
    CHECK(st.index("step") == status_field::step);
    RecordBatch b(KindId::status, 5, 1.5, 0, 1);
    auto by = b.column<std::int64_t>("particles_by_material");
    REQUIRE(by.size() == 3);
    by[0] = 7, by[1] = 0, by[2] = 123456789012;
    b.column<std::int64_t>("budget_step")[0] = -1;
    b.column<double>("yield_tar")[0] = 0.625;
    const RecordBatch back = decode_batch(encode_batch(b));
    CHECK(back.column<std::int64_t>("particles_by_material")[2] == 123456789012);
    CHECK(back.column<std::int64_t>("budget_step")[0] == -1);
    CHECK(back.column<double>("yield_tar")[0] == 0.625);
    configure_status_kind(0); // back to the table alone
    CHECK(record_kind(KindId::status).layout_hash() == plain);
    CHECK_THROWS_AS(configure_status_kind(-1), InternalError);
}

TEST_CASE("record batch: wrong column type is an internal error", "[unit]") {
    RecordBatch b(KindId::particle_sample, 0, 0.0, 0, 2);
    CHECK_THROWS_AS(b.column<double>(sample_field::id), InternalError);
    CHECK_THROWS_AS(b.column<double>("no_such_field"), InternalError);
    CHECK(b.column<double>("x").size() == 6);
}

TEST_CASE("wire format: batches round-trip bitwise, also from misaligned buffers", "[unit]") {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}}) {
        const RecordBatch b = sample_batch(n);
        const auto msg = encode_batch(b);
        CHECK(msg.size() % 8 == 0);
        CHECK(same_columns(decode_batch(msg), b));
        // the same bytes at an odd address
        std::vector<std::byte> shifted(msg.size() + 1);
        std::memcpy(shifted.data() + 1, msg.data(), msg.size());
        CHECK(same_columns(decode_batch(std::span(shifted).subspan(1)), b));
        // a header-only copy (shadow targets) decodes to an empty batch of the same step
        const RecordBatch e = decode_batch(encode_batch(b, true));
        CHECK(e.size() == 0);
        CHECK(e.step() == b.step());
        CHECK(e.kind_id() == b.kind_id());
    }
    RecordBatch st(KindId::status, 5, 1.5, 0, 1);
    st.column<std::int64_t>(status_field::particles)[0] = 123456789012345;
    st.column<double>(status_field::imbalance)[0] = 1.25;
    CHECK(same_columns(decode_batch(encode_batch(st)), st));
}

TEST_CASE("wire format: corrupt messages are rejected", "[unit]") {
    const auto msg = encode_batch(sample_batch(4));
    CHECK_THROWS_AS(decode_batch(std::span(msg).first(msg.size() - 8)), InputError);
    CHECK_THROWS_AS(decode_batch(std::span(msg).first(10)), InputError);
    auto bad_magic = msg;
    bad_magic[0] = std::byte{0};
    CHECK_THROWS_AS(decode_batch(bad_magic), InputError);
    // a different field layout on the sender (hash field of the header)
    auto bad_layout = msg;
    MessageHeader h;
    std::memcpy(&h, bad_layout.data(), sizeof(h));
    h.layout_hash ^= 1;
    std::memcpy(bad_layout.data(), &h, sizeof(h));
    CHECK_THROWS_WITH(decode_batch(bad_layout), Catch::Contains("different field layout"));
    // rows inconsistent with the payload
    std::memcpy(&h, msg.data(), sizeof(h));
    h.rows = 5;
    auto bad_rows = msg;
    std::memcpy(bad_rows.data(), &h, sizeof(h));
    CHECK_THROWS_WITH(decode_batch(bad_rows), Catch::Contains("expected"));
    // control messages carry their payload
    const std::vector<std::byte> payload{std::byte{1}, std::byte{2}, std::byte{3}};
    const auto c = encode_control(MessageType::restore, 2, 17, payload);
    CHECK(decode_header(c).type == MessageType::restore);
    CHECK(decode_header(c).step == 17);
    const auto p = message_payload(c);
    CHECK(std::vector<std::byte>(p.begin(), p.end()) == payload);
}

TEST_CASE("merge_sorted_by_id orders rows of all parts by id", "[unit]") {
    RecordBatch a(KindId::particle_snapshot, 10, 0.1, 0, 3),
        b(KindId::particle_snapshot, 10, 0.1, 1, 2);
    const std::uint64_t ia[] = {9, 2, 5}, ib[] = {7, 1};
    for (int i = 0; i < 3; ++i) {
        a.column<std::uint64_t>(snapshot_field::id)[static_cast<std::size_t>(i)] = ia[i];
        a.column<double>(snapshot_field::omega)[3 * static_cast<std::size_t>(i) + 2] =
            static_cast<double>(ia[i]);
    }
    for (int i = 0; i < 2; ++i) {
        b.column<std::uint64_t>(snapshot_field::id)[static_cast<std::size_t>(i)] = ib[i];
        b.column<double>(snapshot_field::omega)[3 * static_cast<std::size_t>(i) + 2] =
            static_cast<double>(ib[i]);
    }
    const RecordBatch parts[] = {a, b}, reversed[] = {b, a};
    const RecordBatch m = merge_sorted_by_id(parts, snapshot_field::id, 4);
    REQUIRE(m.size() == 5);
    const std::uint64_t want[] = {1, 2, 5, 7, 9};
    for (std::size_t i = 0; i < 5; ++i) {
        CHECK(m.column<std::uint64_t>(snapshot_field::id)[i] == want[i]);
        CHECK(m.column<double>(snapshot_field::omega)[3 * i + 2] == static_cast<double>(want[i]));
    }
    CHECK(m.source() == 4);
    CHECK(same_columns(m, merge_sorted_by_id(reversed, snapshot_field::id, 4)));
}

TEST_CASE("config validation names the key, the value and the allowed range", "[unit]") {
    AnalysisConfig ok;
    CHECK(error_of(ok).empty());
    AnalysisConfig c = ok;
    c.window_steps = 15;
    CHECK_THAT(error_of(c),
               Catch::Contains("analysis.window_steps = 15") && Catch::Contains("multiple"));
    c = ok;
    c.sample_every = 0;
    CHECK_THAT(error_of(c),
               Catch::Contains("analysis.sample_every = 0") && Catch::Contains("[1, 2^40]"));
    c = ok;
    c.height_bins = 0;
    CHECK_THAT(error_of(c),
               Catch::Contains("analysis.height_bins = 0") && Catch::Contains("[1, 1e6]"));
    c = ok;
    c.z_max = c.z_min;
    CHECK_THAT(error_of(c), Catch::Contains("analysis.z_max = 0") && Catch::Contains("z_min"));
    c = ok;
    c.cross_section_area = -1;
    CHECK_THAT(error_of(c),
               Catch::Contains("analysis.cross_section_area = -1") && Catch::Contains("(0, inf)"));
    c = ok;
    c.speed_max = std::nan("");
    CHECK_THAT(error_of(c), Catch::Contains("analysis.speed_max"));
    c = ok;
    c.max_in_flight = 0;
    CHECK_THAT(error_of(c),
               Catch::Contains("analysis.max_in_flight = 0") && Catch::Contains("[1, 1024]"));
    c = ok;
    c.vtk_every = -3;
    CHECK_THAT(error_of(c), Catch::Contains("analysis.vtk_every = -3"));
    c = ok;
    c.tasks = {"height_profil"};
    CHECK_THAT(error_of(c),
               Catch::Contains("unknown task") && Catch::Contains("did you mean 'height_profile'"));
    c = ok;
    c.material_count = 0;
    CHECK_THAT(error_of(c), Catch::Contains("analysis.material_count = 0"));
    c = ok;
    c.tasks = {"bed_height"};
    CHECK_THAT(error_of(c), Catch::Contains("analysis.tasks = \"bed_height\"") &&
                                Catch::Contains("needs a gas phase"));
    c.gas.enabled = true;
    CHECK(error_of(c).empty());
    c.bed_surface_solid_fraction = 1.0;
    CHECK_THAT(error_of(c), Catch::Contains("analysis.bed_surface_solid_fraction = 1") &&
                                Catch::Contains("(0, 1)"));
    c.bed_surface_solid_fraction = 0.1;
    c.gas.cells[2] = 0;
    CHECK_THAT(error_of(c), Catch::Contains("analysis.gas.cells.z = 0"));
    CHECK(default_tasks(ok).size() == 3);
    CHECK(default_tasks(c).size() == 6);
}

TEST_CASE("analysis.tasks resolves against the defaults and names the bad entry", "[unit]") {
    AnalysisConfig c;
    const std::vector<std::string> defaults = {"particle_count", "height_profile"};
    CHECK(resolve_tasks({}, {}, defaults, c) == defaults);
    CHECK(resolve_tasks({"speed_histogram", "default", "particle_count"}, {}, defaults, c) ==
          std::vector<std::string>{"speed_histogram", "particle_count", "height_profile"});
    CHECK(resolve_tasks({"speed_histogram"}, {}, defaults, c) ==
          std::vector<std::string>{"speed_histogram"});
    auto error = [&](const std::vector<std::string>& tasks) {
        try {
            resolve_tasks(tasks, {"c.toml:3:10", "c.toml:3:20"}, defaults, c);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    CHECK_THAT(error({"default", "speed_histogramm"}),
               Catch::StartsWith("c.toml:3:20: analysis.tasks[1] = \"speed_histogramm\": unknown "
                                 "task; did you mean 'speed_histogram'?"));
    CHECK_THAT(error({"bed_height"}), Catch::StartsWith("c.toml:3:10: analysis.tasks[0] = "
                                                        "\"bed_height\": needs a gas phase"));
    CHECK(task_problem("particle_count", c).empty());
    CHECK_THAT(error({"dense_bed_residence"}),
               Catch::StartsWith("c.toml:3:10: analysis.tasks[0] = \"dense_bed_residence\": needs "
                                 "analysis.dense_bed_height_m (m, allowed (0, inf))"));
}

TEST_CASE("gas tasks: pressure drop, bed surface and centroid of hand-made fields", "[unit]") {
    // one column of 5 layers, dz = 0.2 m; one sample per step, one step per window
    AnalysisConfig c;
    c.sample_every = 1;
    c.window_steps = 1;
    c.gas.enabled = true;
    c.gas.cells = {1, 1, 5};
    c.gas.lo = {0, 0, 0};
    c.gas.hi = {1, 1, 1};
    c.tasks = {"bed_pressure_drop", "bed_height", "gas_fraction_field"};
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    const std::vector<std::vector<double>> eps = {
        {0.4, 0.4, 0.7, 0.95, 1.0}, // solid 0.6 0.6 0.3 0.05 0: surface inside layer 2-3
        {1.0, 1.0, 1.0, 1.0, 1.0},  // no solids: surface 0
        {0.4, 0.4, 0.4, 0.4, 0.4}}; // full column: surface at the top
    for (std::int64_t s = 0; s < 3; ++s) {
        engine.consume(RecordBatch(KindId::particle_sample, s, 0.1 * static_cast<double>(s), 0));
        RecordBatch g(KindId::gas_sample, s, 0.1 * static_cast<double>(s), 0, 5);
        for (std::size_t k = 0; k < 5; ++k) {
            g.column<std::int64_t>(gas_sample_field::cell)[k] = static_cast<std::int64_t>(k);
            g.column<double>(gas_sample_field::eps_f)[k] = eps[static_cast<std::size_t>(s)][k];
            g.column<double>(gas_sample_field::p)[k] = 500.0 - 100.0 * static_cast<double>(k);
        }
        engine.consume(g);
    }
    engine.finish();
    const ResultFile f = engine.result_file();
    auto get = [&](const char* group, const char* name) {
        return std::get<std::vector<double>>(f.find(group)->find(name)->data);
    };
    const auto drop = get("bed_pressure_drop", "pressure_drop");
    REQUIRE(drop.size() == 3);
    for (double d : drop) CHECK(d == Approx(400.0).epsilon(1e-15));
    const auto surface = get("bed_height", "surface_height");
    // layer 2 (centre 0.5 m, φ 0.3) and layer 3 (centre 0.7 m, φ 0.05) bracket φ = 0.1:
    // 0.5 + 0.2 (0.3 - 0.1) / (0.3 - 0.05) = 0.66 m
    CHECK(surface[0] == Approx(0.66).epsilon(1e-14));
    CHECK(surface[1] == 0.0);
    CHECK(surface[2] == Approx(1.0).epsilon(1e-15));
    const auto centroid = get("bed_height", "centroid_height");
    // 2 (0.6 x 0.1 + 0.6 x 0.3 + 0.3 x 0.5 + 0.05 x 0.7) / 1.55
    CHECK(centroid[0] == Approx(2 * 0.425 / 1.55).epsilon(1e-14));
    CHECK(centroid[2] == Approx(1.0).epsilon(1e-14)); // a uniform column: twice its centroid
    const auto mean = get("gas_fraction_field", "eps_f_mean");
    REQUIRE(mean.size() == 15); // 3 windows x 5 cells
    CHECK(mean[2] == Approx(0.7).epsilon(1e-15));

    // a cell index outside the grid is an internal error, not a silent miss
    AnalysisEngine bad(c, MPI_COMM_SELF, 1, 0, 1, {});
    RecordBatch g(KindId::gas_sample, 0, 0.0, 0, 1);
    g.column<std::int64_t>(gas_sample_field::cell)[0] = 5;
    CHECK_THROWS_AS(bad.consume(g), InternalError);
}

TEST_CASE("fixed point: quantization is exact and sums do not depend on order", "[unit]") {
    CHECK(quantize(1.5, velocity_bits) == (Exact{3} << 63));
    CHECK(quantize(-0.25, velocity_bits) == -(Exact{1} << 62));
    CHECK(dequantize(quantize(0.1, velocity_bits), velocity_bits) == 0.1);
    CHECK(quantize(0x1p-66, velocity_bits) == 0);     // below the resolution: rounds to 0
    CHECK(quantize(0x1p-65 * 3, velocity_bits) == 2); // ties to even
    CHECK_THROWS_AS(quantize(std::nan(""), velocity_bits), NumericalError);
    CHECK_THROWS_AS(quantize(0x1p62, velocity_bits), NumericalError);
    CHECK_NOTHROW(quantize(0x1p61, velocity_bits));
    // a particle volume keeps ~31 significant bits at F = 96 even for 10 um particles
    const double vol = 5.2e-16;
    CHECK(std::fabs(dequantize(quantize(vol, volume_bits), volume_bits) - vol) <= 0x1p-97);

    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    std::vector<double> v(1000);
    for (double& x : v) x = u(rng) * std::pow(10.0, u(rng));
    Exact forward = 0, backward = 0;
    for (double x : v) forward += quantize(x, velocity_bits);
    for (auto it = v.rbegin(); it != v.rend(); ++it) backward += quantize(*it, velocity_bits);
    std::shuffle(v.begin(), v.end(), rng);
    Exact shuffled = 0;
    for (double x : v) shuffled += quantize(x, velocity_bits);
    CHECK(forward == backward);
    CHECK(forward == shuffled);
}

TEST_CASE("windows: pack/unpack round trip and exact merge", "[unit]") {
    Window a;
    a.index = 3;
    a.step_begin = 300;
    a.step_end = 400;
    a.samples = {{300, 0.3}, {310, 0.31}};
    a.acc = {{1, -2, (Exact{1} << 100) + 5}, {}};
    Window b = a;
    b.samples = {{320, 0.32}};
    b.acc = {{4, 5, -(Exact{1} << 100)}, {}};
    b.complete = true;
    const auto back = unpack_windows(pack_windows(std::vector<Window>{a, b}), "test");
    REQUIRE(back.size() == 2);
    CHECK(back[0].acc == a.acc);
    CHECK(back[1].samples == b.samples);
    CHECK(back[1].complete);
    Window m = back[0];
    m.merge(back[1]);
    CHECK(m.samples.size() == 3);
    CHECK(m.acc[0] == std::vector<Exact>{5, 3, 5});
    CHECK(m.complete);
    auto bytes = pack_windows(std::vector<Window>{a});
    bytes.pop_back();
    CHECK_THROWS_AS(unpack_windows(bytes, "test"), InputError);
}

TEST_CASE("task registry builds the configured tasks in registry order", "[unit]") {
    AnalysisConfig c;
    c.tasks = {"speed_histogram", "particle_count"};
    const auto tasks = make_window_tasks(c);
    REQUIRE(tasks.size() == 2);
    CHECK(tasks[0]->name() == "particle_count");
    CHECK(tasks[1]->name() == "speed_histogram");
    CHECK(tasks[1]->accumulator_size() == static_cast<std::size_t>(c.speed_bins) + 1);
}
