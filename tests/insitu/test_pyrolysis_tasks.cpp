// The pyrolysis tasks (insitu/pyrolysis_tasks.hpp) against a brute-force recomputation from the
// same hand-made records: residence_profile (reacting particles' means per age bin) and
// residence_time_distribution (exit events: histogram, mean, variance), their independence of
// how the records are split over sources and ordered, and when they are offered.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>

#include "base/error.hpp"
#include "insitu/analysis_config.hpp"
#include "insitu/analysis_engine.hpp"
#include "insitu/pyrolysis_tasks.hpp"
#include "insitu/record.hpp"
#include "insitu/window_tasks.hpp"

using namespace pyrobed;
using namespace pyrobed::insitu;

namespace {

/// The columns a reacting scene records (chemistry, feeding and heat fields), as the registry
/// gives them.
ParticleKindColumns reacting_columns() {
    ParticleKindColumns c;
    for (const std::string& n : residence_profile_columns())
        c.sample.push_back({n, FieldType::f64, 1, "-"});
    c.sample.push_back({"char_mass", FieldType::f64, 1, "kg"});
    return c;
}

using Vec3d = std::array<double, 3>;

struct KindsFor {
    explicit KindsFor(ParticleKindColumns c, bool exits = false) {
        configure_particle_kinds(std::move(c));
        configure_exit_kind(exits, {});
    }
    ~KindsFor() {
        configure_particle_kinds({});
        configure_exit_kind(false, {});
    }
    KindsFor(const KindsFor&) = delete;
    KindsFor& operator=(const KindsFor&) = delete;
};

/// One recorded particle: sand (m0 = 0) or cellulose with random state.
struct Grain {
    double birth, d, d0, m0, cellulose, active, temperature, z, vz;
    Vec3d drag; // drag_force (N), in scenes with a gas
    double
        rates[7]; // rate_primary, rate_tar, rate_char_gas, reaction_heat, q_conv, q_contact, q_pfp
};

std::vector<Grain> random_grains(std::mt19937_64& rng, double t, int n) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Grain> g;
    for (int i = 0; i < n; ++i) {
        Grain x{};
        const bool reacting = u(rng) < 0.6;
        x.d0 = 4e-4;
        x.d = reacting ? x.d0 * (0.3 + 0.7 * u(rng)) : 5.2e-4;
        x.m0 = reacting ? 2e-8 * (0.5 + u(rng)) : 0.0;
        x.birth = reacting ? t * u(rng) * 1.3 - 0.2 * t : 0.0; // some ages beyond age_max
        x.birth = std::min(x.birth, t);
        x.cellulose = reacting ? x.m0 * u(rng) * 0.5 : 0.0;
        x.active = reacting ? x.m0 * u(rng) * 0.3 : 0.0;
        x.temperature = 300 + 500 * u(rng);
        x.z = 1.2 * u(rng) - 0.1; // some below and above the bins [0, 1)
        x.vz = u(rng) - 0.5;
        // drag of a 0.5 mm grain: around its weight (1.7e-6 N), any sign, x and y too
        x.drag = {1e-6 * (u(rng) - 0.5), 1e-6 * (u(rng) - 0.5), 4e-6 * (u(rng) - 0.3)};
        for (double& r : x.rates) r = (u(rng) - 0.3) * 1e-4;
        x.rates[0] *= 1e-4, x.rates[1] *= 1e-4, x.rates[2] *= 1e-4; // kg/s
        g.push_back(x);
    }
    return g;
}

RecordBatch sample_batch(std::int64_t step, double time, int source, const std::vector<Grain>& g) {
    RecordBatch b(KindId::particle_sample, step, time, source, g.size());
    const char* rate_names[7] = {"rate_primary",  "rate_tar",        "rate_char_gas",
                                 "reaction_heat", "heat_convection", "heat_contact",
                                 "heat_pfp"};
    for (std::size_t i = 0; i < g.size(); ++i) {
        b.column<std::uint64_t>(sample_field::id)[i] =
            1000 * static_cast<std::uint64_t>(source) + i;
        b.column<std::int32_t>(sample_field::material)[i] = g[i].m0 > 0 ? 1 : 0;
        b.column<double>(sample_field::diameter)[i] = g[i].d;
        b.column<double>(sample_field::x)[3 * i + 2] = g[i].z;
        b.column<double>(sample_field::v)[3 * i + 2] = g[i].vz;
        b.column<double>("birth_time")[i] = g[i].birth;
        b.column<double>("initial_wood_mass")[i] = g[i].m0;
        b.column<double>("initial_diameter")[i] = g[i].d0;
        b.column<double>("cellulose_mass")[i] = g[i].cellulose;
        b.column<double>("active_mass")[i] = g[i].active;
        b.column<double>("temperature")[i] = g[i].temperature;
        for (int q = 0; q < 7; ++q) b.column<double>(rate_names[q])[i] = g[i].rates[q];
        if (b.kind().find("drag_force") >= 0)
            for (std::size_t d = 0; d < 3; ++d)
                b.column<double>("drag_force")[3 * i + d] = g[i].drag[d];
    }
    return b;
}

AnalysisConfig profile_config() {
    AnalysisConfig c;
    c.sample_every = 10;
    c.window_steps = 30; // three sample steps per window
    c.material_count = 2;
    c.age_bins = 8;
    c.age_max_s = 0.16;
    c.tasks = {"residence_profile"};
    return c;
}

template <class T>
std::vector<T> data_of(const ResultFile& f, const char* group, const char* name) {
    const ResultGroup* g = f.find(group);
    REQUIRE(g != nullptr);
    const Dataset* d = g->find(name);
    REQUIRE(d != nullptr);
    return std::get<std::vector<T>>(d->data);
}

} // namespace

TEST_CASE("residence_profile: means per age bin equal a brute-force recomputation", "[unit]") {
    KindsFor kinds(reacting_columns());
    const AnalysisConfig c = profile_config();
    std::mt19937_64 rng(42);
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    // brute force: per window (and over all windows) and bin, the count and the double sums
    const int bins = c.age_bins + 1, nq = 11;
    const int n_windows = 3;
    std::vector<double> sums((n_windows + 1) * bins * nq, 0.0), scale(nq, 0.0);
    std::vector<std::int64_t> counts((n_windows + 1) * bins, 0);
    int reacting = 0, overflow = 0;
    for (std::int64_t step = 0; step < n_windows * c.window_steps; step += c.sample_every) {
        const double t = 1e-3 * static_cast<double>(step) + 0.1;
        const auto g = random_grains(rng, t, 40);
        engine.consume(sample_batch(step, t, 0, g));
        const auto w = static_cast<int>(step / c.window_steps);
        for (const Grain& x : g) {
            if (!(x.m0 > 0)) continue;
            ++reacting;
            const double age = t - x.birth;
            const int k =
                age < c.age_max_s ? static_cast<int>(age / c.age_max_s * c.age_bins) : c.age_bins;
            overflow += k == c.age_bins;
            const double v[nq] = {x.d,           x.d / x.d0, 1.0 - (x.cellulose + x.active) / x.m0,
                                  x.temperature, x.rates[0], x.rates[1],
                                  x.rates[2],    x.rates[3], x.rates[4],
                                  x.rates[5],    x.rates[6]};
            for (int wi : {w, n_windows}) {
                counts[wi * bins + k] += 1;
                for (int q = 0; q < nq; ++q) sums[(wi * bins + k) * nq + q] += v[q];
            }
            for (int q = 0; q < nq; ++q) scale[q] = std::max(scale[q], std::fabs(v[q]));
        }
    }
    engine.finish();
    REQUIRE(engine.history().size() == n_windows);
    REQUIRE(reacting > 100);
    REQUIRE(overflow > 0); // the overflow bin is exercised
    const ResultFile f = engine.result_file();
    const auto count = data_of<std::int64_t>(f, "residence_profile", "count");
    const auto total_count = data_of<std::int64_t>(f, "residence_profile", "total_count");
    REQUIRE(count.size() == static_cast<std::size_t>(n_windows * bins));
    for (int i = 0; i < n_windows * bins; ++i) CHECK(count[i] == counts[i]);
    for (int k = 0; k < bins; ++k) CHECK(total_count[k] == counts[n_windows * bins + k]);
    const char* names[nq] = {"diameter",        "d_over_d0",    "conversion",    "temperature",
                             "rate_primary",    "rate_tar",     "rate_char_gas", "reaction_heat",
                             "heat_convection", "heat_contact", "heat_pfp"};
    int checked = 0;
    for (int q = 0; q < nq; ++q) {
        const auto mean =
            data_of<double>(f, "residence_profile", (std::string("mean_") + names[q]).c_str());
        const auto total = data_of<double>(f, "residence_profile",
                                           (std::string("total_mean_") + names[q]).c_str());
        // The task's mean is that of the values quantized to 2^-F (each within half a step:
        // 2^-65 or 2^-97 absolute) then one division; the brute force sums doubles, < 100 terms
        // each rounded to an ulp of the running sum: 1e-13 of the largest value bounds both.
        for (int wi = 0; wi <= n_windows; ++wi)
            for (int k = 0; k < bins; ++k) {
                const std::int64_t n = counts[wi * bins + k];
                const double got = wi < n_windows ? mean[wi * bins + k] : total[k];
                if (n == 0) {
                    CHECK(std::isnan(got));
                    continue;
                }
                const double want = sums[(wi * bins + k) * nq + q] / static_cast<double>(n);
                INFO(names[q] << " window " << wi << " bin " << k);
                CHECK(std::fabs(got - want) <= 1e-13 * scale[q]);
                ++checked;
            }
    }
    CHECK(checked > 100);
    CHECK(data_of<double>(f, "residence_profile", "age_center")[0] == Approx(0.01));
}

TEST_CASE("residence_profile: the result does not depend on how the records are split", "[unit]") {
    KindsFor kinds(reacting_columns());
    const AnalysisConfig c = profile_config();
    std::mt19937_64 rng(7);
    std::vector<std::vector<Grain>> steps;
    for (int s = 0; s < 3; ++s) steps.push_back(random_grains(rng, 0.2 + 0.01 * s, 30));
    AnalysisEngine one(c, MPI_COMM_SELF, 1, 0, 1, {});
    AnalysisEngine two(c, MPI_COMM_SELF, 2, 0, 1, {});
    for (int s = 0; s < 3; ++s) {
        const double t = 0.2 + 0.01 * s;
        one.consume(sample_batch(10 * s, t, 0, steps[s]));
        const std::vector<Grain> a(steps[s].begin(), steps[s].begin() + 11),
            b(steps[s].begin() + 11, steps[s].end());
        two.consume(sample_batch(10 * s, t, 1, b)); // the second source first
        two.consume(sample_batch(10 * s, t, 0, a));
    }
    one.finish();
    two.finish();
    std::string why;
    CHECK(same_bits(one.result_file(), two.result_file(), &why));
    INFO(why);
}

TEST_CASE("residence_time_distribution: histogram, mean and variance of exit events", "[unit]") {
    KindsFor kinds({}, true);
    AnalysisConfig c;
    c.sample_every = 10;
    c.window_steps = 20;
    c.material_count = 2;
    c.rtd_bins = 5;
    c.rtd_max_s = 5.0; // bins of 1 s
    c.tasks = {"residence_time_distribution"};
    AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
    // (step, material, residence time): material 1 gets 0.5, 1.5, 1.7, 4.2 and 6.0 s (overflow),
    // material 0 gets 2.5 s, material 9 ("other") 0.25 s; over two windows
    struct Exit {
        std::int64_t step;
        std::int32_t material;
        double rt;
    };
    // (an event belongs to the window of the next sample step: steps 0-10 to window 0)
    const std::vector<Exit> exits = {{0, 1, 0.5},  {5, 1, 1.5},  {7, 0, 2.5}, {10, 9, 0.25},
                                     {25, 1, 1.7}, {27, 1, 4.2}, {30, 1, 6.0}};
    for (const Exit& e : exits) {
        const double t = 10.0;
        RecordBatch b(KindId::exit_event, e.step, t, 0, 1);
        b.column<std::uint64_t>(exit_field::id)[0] = static_cast<std::uint64_t>(e.step);
        b.column<std::int32_t>(exit_field::material)[0] = e.material;
        b.column<double>(exit_field::time)[0] = t;
        b.column<double>(exit_field::birth_time)[0] = t - e.rt;
        engine.consume(b);
    }
    for (std::int64_t s = 0; s < 40; s += 10) // the sample steps of both windows
        engine.consume(RecordBatch(KindId::particle_sample, s, 1e-3 * s, 0, 0));
    engine.finish();
    const ResultFile f = engine.result_file();
    const auto total = data_of<std::int64_t>(f, "residence_time_distribution", "total_count");
    // [slot (0, 1, other), bin 0..4, overflow]
    const std::vector<std::int64_t> want = {0, 0, 1, 0, 0, 0, //
                                            1, 2, 0, 0, 1, 1, //
                                            1, 0, 0, 0, 0, 0};
    CHECK(total == want);
    CHECK(data_of<std::int64_t>(f, "residence_time_distribution", "total_exited") ==
          std::vector<std::int64_t>{1, 5, 1});
    const auto mean = data_of<double>(f, "residence_time_distribution", "total_mean");
    const auto var = data_of<double>(f, "residence_time_distribution", "total_variance");
    const double m1 = (0.5 + 1.5 + 1.7 + 4.2 + 6.0) / 5;
    const double v1 = (0.25 + 2.25 + 1.7 * 1.7 + 4.2 * 4.2 + 36.0) / 5 - m1 * m1;
    // times and squares quantized to 2^-64 s (t - birth exact to an ulp of 10 s): 1e-14 s
    CHECK(std::fabs(mean[1] - m1) <= 1e-14);
    CHECK(std::fabs(var[1] - v1) <= 1e-13);
    CHECK(mean[0] == Approx(2.5).epsilon(1e-15));
    CHECK(var[0] == Approx(0.0).margin(1e-14));
    // pdf = count / (n Δ): material 1, bin 1: 2 / (5 × 1 s)
    const auto pdf = data_of<double>(f, "residence_time_distribution", "total_pdf");
    CHECK(pdf[5 + 1] == Approx(0.4).epsilon(1e-15));
    // per window: window 0 has the first four events
    const auto count = data_of<std::int64_t>(f, "residence_time_distribution", "count");
    REQUIRE(count.size() == 2 * 3 * 6);
    CHECK(count[1 * 6 + 0] == 1);
    CHECK(count[2 * 6 + 0] == 1);
    CHECK(count[18 + 1 * 6 + 1] == 1); // window 1, material 1, bin 1: 1.7 s
}

TEST_CASE("pyrolysis tasks are offered when the records carry their fields", "[unit]") {
    {
        KindsFor plain({});
        AnalysisConfig c;
        const auto d = default_tasks(c);
        CHECK(std::find(d.begin(), d.end(), "residence_profile") == d.end());
        CHECK(std::find(d.begin(), d.end(), "residence_time_distribution") == d.end());
        c.tasks = {"residence_profile"};
        try {
            validate(c);
            FAIL("residence_profile accepted without the chemistry fields");
        } catch (const InputError& e) {
            CHECK_THAT(e.what(), Catch::Contains("birth_time") &&
                                     Catch::Contains("[chemistry] model = \"pyrolysis\""));
        }
        c.tasks = {"residence_profil"};
        CHECK_THROWS_WITH(validate(c), Catch::Contains("did you mean 'residence_profile'"));
    }
    KindsFor kinds(reacting_columns(), true);
    AnalysisConfig c;
    const auto d = default_tasks(c);
    CHECK(std::find(d.begin(), d.end(), "residence_profile") != d.end());
    CHECK(std::find(d.begin(), d.end(), "residence_time_distribution") != d.end());
    c.tasks = d;
    CHECK_NOTHROW(validate(c));
    c.age_max_s = 0.0;
    CHECK_THROWS_WITH(validate(c), Catch::Contains("age_max_s"));
    c.age_max_s = 4.0;
    c.rtd_bins = 0;
    CHECK_THROWS_WITH(validate(c), Catch::Contains("rtd_bins"));
}

TEST_CASE("material_height_profile: solid fraction, v_z, rates and drag per height against brute "
          "force",
          "[unit]") {
    // with a gas the records carry drag_force (coupling::ParticleFields::drag, Vec3 N); without
    // one the drag sums stay 0
    for (const bool gas : {false, true}) {
        INFO("records with drag_force: " << gas);
        ParticleKindColumns cols = reacting_columns();
        if (gas) cols.sample.push_back({"drag_force", FieldType::f64, 3, "N"});
        KindsFor kinds(cols);
        AnalysisConfig c;
        c.sample_every = 10;
        c.window_steps = 20;
        c.material_count = 2;
        c.height_bins = 5;
        c.z_min = 0.0;
        c.z_max = 1.0;
        c.cross_section_area = 0.01;
        c.tasks = {"material_height_profile"};
        AnalysisEngine engine(c, MPI_COMM_SELF, 1, 0, 1, {});
        std::mt19937_64 rng(3);
        const int slots = 3, bins = 5, n_steps = 4;
        std::vector<double> vol(slots * bins), vz(slots * bins), rate_tar(slots * bins),
            drag_z(slots * bins);
        std::vector<std::int64_t> count(slots * bins);
        double vol_scale = 0, rate_scale = 0, drag_scale = 0;
        for (int s = 0; s < n_steps; ++s) {
            const auto g = random_grains(rng, 0.1, 50);
            engine.consume(sample_batch(10 * s, 0.1 + 1e-3 * s, 0, g));
            for (const Grain& x : g) {
                if (!(x.z >= 0.0 && x.z < 1.0)) continue;
                const int k = std::min(static_cast<int>(x.z * bins), bins - 1);
                const int m = x.m0 > 0 ? 1 : 0;
                const double v = M_PI / 6 * x.d * x.d * x.d;
                count[m * bins + k] += 1;
                vol[m * bins + k] += v;
                vz[m * bins + k] += x.vz;
                rate_tar[m * bins + k] += x.rates[1];
                drag_z[m * bins + k] += x.drag[2];
                vol_scale = std::max(vol_scale, v);
                rate_scale = std::max(rate_scale, std::fabs(x.rates[1]));
                drag_scale = std::max(drag_scale, std::fabs(x.drag[2]));
            }
        }
        engine.finish();
        const ResultFile f = engine.result_file();
        const auto n = data_of<std::int64_t>(f, "material_height_profile", "total_count");
        const auto frac = data_of<double>(f, "material_height_profile", "total_solid_fraction");
        const auto mvz = data_of<double>(f, "material_height_profile", "total_mean_vz");
        const auto rt = data_of<double>(f, "material_height_profile", "total_rate_tar");
        const auto fz = data_of<double>(f, "material_height_profile", "total_mean_drag_z");
        // per window too: the two windows' drag means, weighted by their counts, give the total
        const auto wn = data_of<std::int64_t>(f, "material_height_profile", "count");
        const auto wfz = data_of<double>(f, "material_height_profile", "mean_drag_z");
        REQUIRE(n.size() == static_cast<std::size_t>(slots * bins));
        REQUIRE(fz.size() == n.size());
        REQUIRE(wfz.size() == 2 * n.size());
        const double per = 1.0 / (n_steps * c.cross_section_area * 0.2); // per sample and m³
        int checked = 0, drag_checked = 0;
        for (int i = 0; i < slots * bins; ++i) {
            INFO("slot/bin " << i);
            CHECK(n[i] == count[i]);
            // quantized sums (2^-97 m³, 2^-65 m/s, 2^-97 kg/s per sample) against double sums
            // of < 100 terms: 1e-13 of the largest sample (times the same factor) bounds both
            CHECK(std::fabs(frac[i] - vol[i] * per) <= 1e-13 * vol_scale * per);
            CHECK(std::fabs(rt[i] - rate_tar[i] * per) <= 1e-13 * rate_scale * per);
            if (count[i] > 0) {
                const double cnt = static_cast<double>(count[i]);
                CHECK(std::fabs(mvz[i] - vz[i] / cnt) <= 1e-14);
                // drag: 2^-81 N per sample quantization (4e-25) and < 100 double additions of
                // terms below drag_scale (1e-16 each, relative): 1e-13 of the largest sample
                const double want = gas ? drag_z[i] / cnt : 0.0;
                CHECK(std::fabs(fz[i] - want) <= 1e-13 * drag_scale);
                if (gas && std::fabs(want) > 1e-3 * drag_scale) ++drag_checked;
                const auto w0 = static_cast<std::size_t>(i),
                           w1 = static_cast<std::size_t>(slots * bins + i);
                double recombined = 0.0;
                for (const std::size_t w : {w0, w1})
                    if (wn[w] > 0) recombined += wfz[w] * static_cast<double>(wn[w]);
                CHECK(std::fabs(recombined / cnt - want) <= 1e-13 * drag_scale);
                ++checked;
            } else {
                CHECK(std::isnan(mvz[i]));
                CHECK(std::isnan(fz[i]));
            }
        }
        CHECK(checked >= 8); // both materials, most bins
        if (gas) CHECK(drag_checked >= 8);
        CHECK(count[2 * bins] == 0); // no "other" material
        // the CSV carries the drag column
        const auto csv = make_material_height_profile(c)->csv(engine.history(), 0);
        CHECK(csv.substr(0, csv.find('\n')).ends_with(",mean_drag_z_n"));
    }
}

TEST_CASE("tar_field: time-averaged Y_tar and cracking per cell against brute force", "[unit]") {
    KindsFor kinds(reacting_columns());
    AnalysisConfig c;
    c.sample_every = 10;
    c.window_steps = 20;
    c.gas.enabled = true;
    c.gas.cells = {3, 2, 4};
    c.tasks = {"tar_field"};
    AnalysisEngine engine(c, MPI_COMM_SELF, 2, 0, 1, {});
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int cells = 24, n_steps = 6;
    std::vector<double> sy(cells), sr(cells);
    for (int s = 0; s < n_steps; ++s) {
        // two sources own the cells 0-9 and 10-23, delivered in either order
        std::vector<RecordBatch> parts;
        for (int src = 0; src < 2; ++src) {
            const int lo = src == 0 ? 0 : 10, hi = src == 0 ? 10 : cells;
            RecordBatch g(KindId::gas_sample, 10 * s, 1e-3 * s, src,
                          static_cast<std::size_t>(hi - lo));
            for (int q = lo; q < hi; ++q) {
                const auto r = static_cast<std::size_t>(q - lo);
                const double y = 0.1 * u(rng), k = 5.0 * u(rng);
                g.column<std::int64_t>(gas_sample_field::cell)[r] = q;
                g.column<double>(gas_sample_field::Y_tar)[r] = y;
                g.column<double>(gas_sample_field::tar_cracking)[r] = k;
                sy[q] += y;
                sr[q] += k;
            }
            parts.push_back(std::move(g));
        }
        for (int src = 0; src < 2; ++src) // every source also sends its (empty) particle sample
            engine.consume(RecordBatch(KindId::particle_sample, 10 * s, 1e-3 * s, src, 0));
        engine.consume(parts[(s + 1) % 2]);
        engine.consume(parts[s % 2]);
    }
    engine.finish();
    const ResultFile f = engine.result_file();
    const auto y = data_of<double>(f, "tar_field", "total_y_tar_mean");
    const auto k = data_of<double>(f, "tar_field", "total_tar_cracking_mean");
    REQUIRE(y.size() == static_cast<std::size_t>(cells));
    for (int q = 0; q < cells; ++q) {
        INFO("cell " << q);
        CHECK(std::fabs(y[q] - sy[q] / n_steps) <= 1e-16); // 2^-65 quantization, 6 samples
        CHECK(std::fabs(k[q] - sr[q] / n_steps) <= 1e-14);
    }
    CHECK(data_of<double>(f, "tar_field", "y_tar_mean").size() == 3u * cells);
}
