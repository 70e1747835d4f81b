// The residence tasks (insitu/residence_tasks.hpp) against a brute-force recomputation from the
// same hand-made exit events: dense_bed_residence (Table 5: time in the dense bed before the
// centre first rose above the height) and exit_position_residence (Fig. 7: residence against
// the exit x and the feed x); the independence of their accumulators of how the events are split
// and in which order partial accumulators merge; when they are offered and the bad inputs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "base/error.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"
#include "insitu/record.hpp"
#include "insitu/residence_tasks.hpp"
#include "insitu/window_tasks.hpp"

using namespace pyrobed;
using namespace pyrobed::insitu;

namespace {

/// The exit kind of a fed scene with the dense-bed height set: the residence fields as extra
/// columns (as service::exit_record_columns() gives them from the registry).
struct ExitKind {
    explicit ExitKind(bool dense = true, bool feed = true) {
        std::vector<FieldSpec> extra;
        if (feed) {
            extra.push_back({"feed_x", FieldType::f64, 1, "m"});
            extra.push_back({"feed_y", FieldType::f64, 1, "m"});
            extra.push_back({"feed_z", FieldType::f64, 1, "m"});
        }
        if (dense) extra.push_back({"dense_bed_exit_time", FieldType::f64, 1, "s"});
        configure_exit_kind(true, std::move(extra));
    }
    ~ExitKind() { configure_exit_kind(false, {}); }
    ExitKind(const ExitKind&) = delete;
    ExitKind& operator=(const ExitKind&) = delete;
};

struct Exit {
    std::int64_t step;
    std::int32_t material;
    double time, birth, left; // left: dense_bed_exit_time (-1: never crossed)
    double x, feed_x;         // feed_x NaN: from a checkpoint without it
};

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

/// Random exits over steps [0, steps): materials 0, 1 and 7 ("other"), residence times up to
/// 1.25 rtd_max (some overflow), a fifth never crossed, a tenth without a feed position, x a
/// little beyond both walls sometimes (the edge bins).
std::vector<Exit> random_exits(std::mt19937_64& rng, int n, std::int64_t steps, double rtd_max) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Exit> e;
    for (int i = 0; i < n; ++i) {
        Exit x{};
        x.step = static_cast<std::int64_t>(u(rng) * static_cast<double>(steps));
        const double r = u(rng);
        x.material = r < 0.15 ? 0 : (r < 0.95 ? 1 : 7);
        x.birth = 0.5 + 2.0 * u(rng);
        const double rt = 1.25 * rtd_max * u(rng);
        x.time = x.birth + rt;
        x.left = u(rng) < 0.2 ? -1.0 : x.birth + rt * u(rng);
        x.x = -0.002 + 0.042 * u(rng); // domain [0, 0.038]
        x.feed_x = u(rng) < 0.1 ? nan_v : 0.038 * u(rng);
        e.push_back(x);
    }
    return e;
}

RecordBatch exit_batch(const std::vector<Exit>& ex, std::int64_t step, int source) {
    RecordBatch b(KindId::exit_event, step, 0.0, source, ex.size());
    for (std::size_t i = 0; i < ex.size(); ++i) {
        b.column<std::uint64_t>(exit_field::id)[i] = 100 * static_cast<std::uint64_t>(step) + i;
        b.column<std::int32_t>(exit_field::material)[i] = ex[i].material;
        b.column<double>(exit_field::time)[i] = ex[i].time;
        b.column<double>(exit_field::birth_time)[i] = ex[i].birth;
        b.column<double>(exit_field::x)[3 * i] = ex[i].x;
        // the feed position along z (the tasks' feed_axis); x a value outside every bin range
        if (b.kind().find("feed_z") >= 0) b.column<double>("feed_z")[i] = ex[i].feed_x;
        if (b.kind().find("feed_x") >= 0) b.column<double>("feed_x")[i] = 99.0;
        if (b.kind().find("dense_bed_exit_time") >= 0)
            b.column<double>("dense_bed_exit_time")[i] = ex[i].left;
    }
    return b;
}

AnalysisConfig residence_config() {
    AnalysisConfig c;
    c.sample_every = 10;
    c.window_steps = 50;
    c.material_count = 2;
    c.rtd_bins = 8;
    c.rtd_max_s = 4.0;
    c.dense_bed_height_m = 0.08;
    c.position_bins = 6;
    c.position_rt_bins = 5;
    c.x_min = 0.0;
    c.x_max = 0.038;
    c.feed_axis = 2; // the feed position binned along z ...
    c.feed_min = 0.0;
    c.feed_max = 0.038; // ... over this range
    c.tasks = {"dense_bed_residence", "exit_position_residence"};
    return c;
}

/// Feeds the events (one batch per event step and source) and the sample steps of the windows
/// into `engine`, then finishes it.
void run_engine(AnalysisEngine& engine, const std::vector<Exit>& exits, std::int64_t steps,
                int sources) {
    std::vector<Exit> sorted = exits;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const Exit& a, const Exit& b) { return a.step < b.step; });
    for (std::size_t i = 0; i < sorted.size();) {
        std::size_t j = i;
        while (j < sorted.size() && sorted[j].step == sorted[i].step) ++j;
        // split the events of one step over the sources, the last source first
        for (int s = sources - 1; s >= 0; --s) {
            std::vector<Exit> part;
            for (std::size_t k = i; k < j; ++k)
                if (static_cast<int>(k % static_cast<std::size_t>(sources)) == s)
                    part.push_back(sorted[k]);
            if (!part.empty()) engine.consume(exit_batch(part, sorted[i].step, s));
        }
        i = j;
    }
    for (std::int64_t s = 0; s < steps; s += 10)
        for (int src = 0; src < sources; ++src)
            engine.consume(RecordBatch(KindId::particle_sample, s, 1e-3 * s, src, 0));
    engine.finish();
}

template <class T>
std::vector<T> data_of(const ResultFile& f, const char* group, const std::string& name) {
    const ResultGroup* g = f.find(group);
    REQUIRE(g != nullptr);
    const Dataset* d = g->find(name);
    INFO(name);
    REQUIRE(d != nullptr);
    return std::get<std::vector<T>>(d->data);
}

int slot_of(std::int32_t m) {
    return m >= 0 && m < 2 ? m : 2;
}

int bin_of(double t, double max, int bins) {
    return t < max ? static_cast<int>(t / max * bins) : bins;
}

int xbin_of(double x, double lo, double hi, int bins) {
    if (x < lo) return 0;
    return std::min(static_cast<int>((x - lo) / (hi - lo) * bins), bins - 1);
}

/// The window of an exit event: that of the next sample step (steps s with s % 10 != 0 belong
/// to the window of the sample step that follows).
int window_of(std::int64_t step, std::int64_t window_steps) {
    const std::int64_t next = (step + 9) / 10 * 10;
    return static_cast<int>(next / window_steps);
}

} // namespace

TEST_CASE("dense_bed_residence: histogram, mean and variance against brute force", "[unit]") {
    ExitKind kind;
    const AnalysisConfig c = residence_config();
    const std::int64_t steps = 200; // four windows
    std::mt19937_64 rng(11);
    const auto exits = random_exits(rng, 400, steps - 9, c.rtd_max_s);
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    run_engine(engine, exits, steps, 1);
    REQUIRE(engine.history().size() == 4);
    // brute force: per slot the histogram, the double sums, the never crossed; per window the
    // crossed counts
    const int slots = 3, hist = c.rtd_bins + 1;
    std::vector<std::int64_t> count(slots * hist, 0), never(slots, 0), crossed_w(4 * slots, 0);
    std::vector<double> sum(slots, 0), sum2(slots, 0);
    int overflow = 0;
    for (const Exit& e : exits) {
        const int s = slot_of(e.material);
        if (e.left < 0) {
            ++never[s];
            continue;
        }
        const double t = e.left - e.birth;
        const int k = bin_of(t, c.rtd_max_s, c.rtd_bins);
        overflow += k == c.rtd_bins;
        ++count[s * hist + k];
        sum[s] += t;
        sum2[s] += t * t;
        ++crossed_w[window_of(e.step, c.window_steps) * slots + s];
    }
    REQUIRE(overflow > 0); // the overflow bin is exercised
    const ResultFile f = engine.result_file();
    CHECK(data_of<std::int64_t>(f, "dense_bed_residence", "total_count") == count);
    CHECK(data_of<std::int64_t>(f, "dense_bed_residence", "total_never_crossed") == never);
    CHECK(data_of<std::int64_t>(f, "dense_bed_residence", "crossed") == crossed_w);
    const auto mean = data_of<double>(f, "dense_bed_residence", "total_mean");
    const auto var = data_of<double>(f, "dense_bed_residence", "total_variance");
    const auto crossed = data_of<std::int64_t>(f, "dense_bed_residence", "total_crossed");
    int checked = 0;
    for (int s = 0; s < slots; ++s) {
        const auto n = static_cast<double>(crossed[s]);
        REQUIRE(n > 5);
        // times quantized to 2^-64 s (each within 2^-65), one division: against < 400 double
        // additions of values < 5 s (each rounded to an ulp of a sum < 2000 s, 2.3e-13 s), the
        // mean agrees to 1e-13 s; the variance E[t²] - mean² to 1e-12 s² (t² < 25 s², sums
        // < 1e4 s²: ulp 1.8e-12 accumulated over the terms, relative to n)
        CHECK(std::fabs(mean[s] - sum[s] / n) <= 1e-13);
        const double v = sum2[s] / n - (sum[s] / n) * (sum[s] / n);
        CHECK(std::fabs(var[s] - v) <= 1e-12);
        ++checked;
    }
    CHECK(checked == slots);
    // pdf = count / (n Δ)
    const auto pdf = data_of<double>(f, "dense_bed_residence", "total_pdf");
    CHECK(pdf[1 * c.rtd_bins + 2] ==
          Approx(static_cast<double>(count[1 * hist + 2]) / (crossed[1] * 0.5)).epsilon(1e-15));
}

TEST_CASE("dense_bed_escapes: each crossing counted once, at the first sample after it", "[unit]") {
    // the particle_sample records carry birth_time and dense_bed_exit_time
    struct SampleKind {
        SampleKind() {
            ParticleKindColumns cols;
            cols.sample.push_back({"birth_time", FieldType::f64, 1, "s"});
            cols.sample.push_back({"dense_bed_exit_time", FieldType::f64, 1, "s"});
            configure_particle_kinds(cols);
        }
        ~SampleKind() { configure_particle_kinds({}); }
        SampleKind(const SampleKind&) = delete;
        SampleKind& operator=(const SampleKind&) = delete;
    } sample_kind;
    ExitKind kind;
    AnalysisConfig c = residence_config();
    c.dt_s = 1e-3;
    c.rtd_max_s = 0.2;
    c.tasks = {"dense_bed_escapes"};
    const std::int64_t steps = 200; // samples at 0, 10, ..., 190; four windows
    // 120 particles of two materials, born at random steps, crossing at a random later step
    // or never; the times are step end times accumulated as the simulation does (t += dt), so
    // the half-step margins are exercised against round-off
    std::vector<double> time(steps + 1, 0.0);
    for (std::int64_t k = 1; k <= steps; ++k) time[k] = time[k - 1] + c.dt_s;
    std::mt19937_64 rng(14);
    std::uniform_int_distribution<int> step_of(0, static_cast<int>(steps) - 1);
    struct P {
        int material, born, crossed; // crossed: step, -1 never
    };
    std::vector<P> ps;
    for (int i = 0; i < 120; ++i) {
        const int b = step_of(rng) / 2, x = step_of(rng);
        ps.push_back({i % 3 == 0 ? 0 : 1, b, x % 5 == 0 ? -1 : b + x / 2});
    }
    AnalysisEngine engine(c, MPI_COMM_SELF, 2, 0, 1, {});
    for (std::int64_t s = 0; s < steps; s += c.sample_every) {
        // every particle born by now, split over two sources, the second first
        for (int src = 1; src >= 0; --src) {
            std::vector<const P*> mine;
            for (std::size_t i = 0; i < ps.size(); ++i)
                if (ps[i].born <= s && static_cast<int>(i % 2) == src) mine.push_back(&ps[i]);
            RecordBatch b(KindId::particle_sample, s, time[s], src, mine.size());
            for (std::size_t i = 0; i < mine.size(); ++i) {
                b.column<std::int32_t>(sample_field::material)[i] = mine[i]->material;
                b.column<double>("birth_time")[i] = time[mine[i]->born];
                b.column<double>("dense_bed_exit_time")[i] =
                    mine[i]->crossed >= 0 && mine[i]->crossed <= s ? time[mine[i]->crossed] : -1.0;
            }
            engine.consume(b);
        }
    }
    engine.finish();
    // brute force: a particle crossing at step k is counted at sample step ceil(k / 10) 10, if
    // that is < steps
    const int hist = c.rtd_bins + 1;
    std::vector<std::int64_t> count(3 * hist, 0), crossed_w(4 * 3, 0);
    std::vector<double> sum(3, 0.0);
    int counted = 0;
    for (const P& p : ps) {
        if (p.crossed < 0) continue;
        const std::int64_t at = (p.crossed + 9) / 10 * 10;
        if (at >= steps) continue;
        const double t = time[p.crossed] - time[p.born];
        ++count[p.material * hist + bin_of(t, c.rtd_max_s, c.rtd_bins)];
        ++crossed_w[(at / c.window_steps) * 3 + p.material];
        sum[p.material] += t;
        ++counted;
    }
    REQUIRE(counted > 50);
    const ResultFile f = engine.result_file();
    CHECK(data_of<std::int64_t>(f, "dense_bed_escapes", "total_count") == count);
    CHECK(data_of<std::int64_t>(f, "dense_bed_escapes", "crossed") == crossed_w);
    const auto mean = data_of<double>(f, "dense_bed_escapes", "total_mean");
    const auto n = data_of<std::int64_t>(f, "dense_bed_escapes", "total_crossed");
    for (int m = 0; m < 2; ++m) {
        REQUIRE(n[m] > 10);
        // < 120 double additions of times < 0.2 s: 1e-15 s; quantization 2^-65 s
        CHECK(std::fabs(mean[m] - sum[m] / static_cast<double>(n[m])) <= 1e-15);
    }
    const ResultGroup* g = f.find("dense_bed_escapes");
    REQUIRE(g != nullptr);
    CHECK(g->find("total_never_crossed") == nullptr); // only the exit-based task has it
    // offered with these columns, the height and the time step; refused without the time step
    AnalysisConfig d;
    d.dense_bed_height_m = 0.08;
    d.dt_s = 1e-6;
    auto t = default_tasks(d);
    CHECK(std::find(t.begin(), t.end(), "dense_bed_escapes") != t.end());
    d.dt_s = 0.0;
    t = default_tasks(d);
    CHECK(std::find(t.begin(), t.end(), "dense_bed_escapes") == t.end());
    d.tasks = {"dense_bed_escapes"};
    CHECK_THROWS_WITH(validate(d), Catch::Contains("analysis.dt_s = 0"));
}

TEST_CASE("exit_position_residence: residence per exit and feed x bin against brute force",
          "[unit]") {
    ExitKind kind;
    const AnalysisConfig c = residence_config();
    const std::int64_t steps = 200;
    std::mt19937_64 rng(12);
    const auto exits = random_exits(rng, 500, steps - 9, c.rtd_max_s);
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    run_engine(engine, exits, steps, 1);
    const int slots = 3, nx = c.position_bins, hist = c.position_rt_bins + 1;
    // [block][slot][x][k]
    std::vector<std::int64_t> h(2 * slots * nx * hist, 0), n(2 * slots * nx, 0), unfed(slots, 0);
    std::vector<double> sum(2 * slots * nx, 0), sum2(2 * slots * nx, 0);
    int edge = 0;
    for (const Exit& e : exits) {
        const int s = slot_of(e.material);
        const double rt = e.time - e.birth;
        const int k = bin_of(rt, c.rtd_max_s, c.position_rt_bins);
        auto add = [&](int block, double x) {
            const int i = xbin_of(x, c.x_min, c.x_max, nx);
            const int cell = (block * slots + s) * nx + i;
            ++h[cell * hist + k];
            ++n[cell];
            sum[cell] += rt;
            sum2[cell] += rt * rt;
        };
        add(0, e.x);
        edge += e.x < c.x_min || e.x >= c.x_max;
        if (std::isnan(e.feed_x))
            ++unfed[s];
        else
            add(1, e.feed_x);
    }
    REQUIRE(edge > 0);
    const ResultFile f = engine.result_file();
    const char* g = "exit_position_residence";
    CHECK(data_of<std::int64_t>(f, g, "total_no_feed_position") == unfed);
    int checked = 0;
    for (int block = 0; block < 2; ++block) {
        const std::string p = block == 0 ? "total_exit_" : "total_feed_";
        const auto th = data_of<std::int64_t>(f, g, p + "histogram");
        const auto tn = data_of<std::int64_t>(f, g, p + "count");
        const auto tm = data_of<double>(f, g, p + "mean");
        const auto tv = data_of<double>(f, g, p + "variance");
        REQUIRE(th.size() == static_cast<std::size_t>(slots * nx * hist));
        for (int s = 0; s < slots; ++s)
            for (int i = 0; i < nx; ++i) {
                const int cell = (block * slots + s) * nx + i, at = s * nx + i;
                INFO("block " << block << " slot " << s << " x bin " << i);
                for (int k = 0; k < hist; ++k) CHECK(th[at * hist + k] == h[cell * hist + k]);
                CHECK(tn[at] == n[cell]);
                if (n[cell] == 0) {
                    CHECK(std::isnan(tm[at]));
                    continue;
                }
                const auto dn = static_cast<double>(n[cell]);
                // as for dense_bed_residence: 1e-13 s and 1e-12 s² bound both roundings
                CHECK(std::fabs(tm[at] - sum[cell] / dn) <= 1e-13);
                CHECK(std::fabs(tv[at] - (sum2[cell] / dn - sum[cell] * sum[cell] / (dn * dn))) <=
                      1e-12);
                ++checked;
            }
    }
    CHECK(checked > 20);
    const auto xc = data_of<double>(f, g, "x_center");
    REQUIRE(xc.size() == static_cast<std::size_t>(nx));
    CHECK(xc[0] == Approx(0.038 / 12).epsilon(1e-15));
    // the per-window counts add up to the totals
    const auto wc = data_of<std::int64_t>(f, g, "exit_count");
    const auto tc = data_of<std::int64_t>(f, g, "total_exit_count");
    REQUIRE(wc.size() == 4 * tc.size());
    for (std::size_t k = 0; k < tc.size(); ++k)
        CHECK(wc[k] + wc[k + tc.size()] + wc[k + 2 * tc.size()] + wc[k + 3 * tc.size()] == tc[k]);
}

TEST_CASE("residence tasks: partial accumulators merge bitwise in any order", "[unit]") {
    ExitKind kind;
    const AnalysisConfig c = residence_config();
    std::mt19937_64 rng(13);
    const auto exits = random_exits(rng, 300, 50, c.rtd_max_s);
    const std::vector<Exit> first(exits.begin(), exits.begin() + 130),
        second(exits.begin() + 130, exits.end());
    std::vector<Exit> reversed(exits.rbegin(), exits.rend());
    int tasks = 0;
    for (const auto& task : make_window_tasks(c)) {
        const std::size_t n = task->accumulator_size();
        std::vector<Exact> whole(n, 0), rev(n, 0), a(n, 0), b(n, 0);
        task->accumulate(exit_batch(exits, 10, 0), 0, whole);
        task->accumulate(exit_batch(reversed, 10, 0), 0, rev);
        task->accumulate(exit_batch(first, 10, 0), 0, a);
        task->accumulate(exit_batch(second, 10, 1), 0, b);
        std::vector<Exact> ab(n, 0), ba(n, 0);
        task->merge(ab, a);
        task->merge(ab, b);
        task->merge(ba, b);
        task->merge(ba, a);
        INFO(task->name());
        CHECK(ab == whole);
        CHECK(ba == whole);
        CHECK(rev == whole);
        CHECK(std::any_of(whole.begin(), whole.end(), [](Exact v) { return v != 0; }));
        ++tasks;
    }
    CHECK(tasks == 2);
    // and through the engine: two sources, the events split and delivered in reverse order
    AnalysisEngine one(c, MPI_COMM_SELF, 1, 0, 1, {});
    AnalysisEngine two(c, MPI_COMM_SELF, 2, 0, 1, {});
    run_engine(one, exits, 50, 1);
    run_engine(two, exits, 50, 2);
    std::string why;
    CHECK(same_bits(one.result_file(), two.result_file(), &why));
    INFO(why);
}

TEST_CASE("residence tasks: offered with their columns; bad inputs name the key", "[unit]") {
    {
        ExitKind kind;
        AnalysisConfig c;
        auto d = default_tasks(c); // no height: only the position task
        CHECK(std::find(d.begin(), d.end(), "exit_position_residence") != d.end());
        CHECK(std::find(d.begin(), d.end(), "dense_bed_residence") == d.end());
        c.tasks = {"dense_bed_residence"};
        CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.dense_bed_height_m") &&
                                           Catch::Contains("(0, inf)"));
        c.dense_bed_height_m = 0.08;
        d = default_tasks(c);
        CHECK(std::find(d.begin(), d.end(), "dense_bed_residence") != d.end());
        // dense_bed_escapes needs the sample columns and the time step
        CHECK(std::find(d.begin(), d.end(), "dense_bed_escapes") == d.end());
        c.tasks = {"dense_bed_escapes"};
        CHECK_THROWS_WITH(validate(c), Catch::Contains("birth_time and dense_bed_exit_time"));
        c.tasks = d;
        CHECK_NOTHROW(validate(c));
        for (double bad : {0.0, -0.1, std::numeric_limits<double>::infinity()}) {
            c.dense_bed_height_m = bad;
            CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.dense_bed_height_m = ") &&
                                               Catch::Contains("allowed (0, inf) m"));
        }
        c.dense_bed_height_m = 0.08;
        c.position_bins = 0;
        CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.position_bins = 0"));
        c.position_bins = 20;
        c.x_max = c.x_min;
        CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.x_max"));
        c.x_max = 1.0;
        c.feed_max = c.feed_min;
        CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.feed_max"));
        c.feed_max = 1.0;
        c.feed_axis = 3;
        CHECK_THROWS_WITH(validate(c), Catch::Contains("analysis.feed_axis = 3"));
        c.feed_axis = 2;
        // the fingerprint names the keys that fix the accumulators
        CHECK_THAT(fingerprint(c), Catch::Contains("dense_bed_height_m=0.08") &&
                                       Catch::Contains("position_bins=20"));
    }
    {
        ExitKind kind(/*dense=*/false); // the key set, but the scene lacks the field
        AnalysisConfig c;
        c.dense_bed_height_m = 0.08;
        const auto d = default_tasks(c);
        CHECK(std::find(d.begin(), d.end(), "dense_bed_residence") == d.end());
        c.tasks = {"dense_bed_residence"};
        CHECK_THROWS_WITH(validate(c), Catch::Contains("dense_bed_exit_time"));
    }
    {
        AnalysisConfig c; // no exit events at all
        c.dense_bed_height_m = 0.08;
        const auto d = default_tasks(c);
        CHECK(std::find(d.begin(), d.end(), "exit_position_residence") == d.end());
        c.tasks = {"exit_position_residence"};
        CHECK_THROWS_WITH(validate(c), Catch::Contains("feed_x"));
    }
}
