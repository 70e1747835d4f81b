// MPI tests of in-situ analysis: synthetic particles streamed from the simulation ranks to K
// analysis ranks (K = 0: in-line) over several windows. The written results must be bitwise
// identical to a serial reference (the same tasks fed one batch per step on MPI_COMM_SELF, no
// transport) for every K that fits, counts exact, means equal to directly computed means to the
// quantization resolution; back-pressure waits without loss; collect_state/restore_state
// mid-window continues bitwise like an uninterrupted run, across different K.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <thread>

#include "base/mpi_env.hpp"
#include "insitu/analysis_link.hpp"
#include "insitu/analysis_server.hpp"
#include "insitu/result_file.hpp"

using namespace pyrobed;
using namespace pyrobed::insitu;

namespace {

// ---- synthetic particles: counter-based, a pure function of (id, step) ----------------------

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double unit(std::uint64_t id, std::int64_t step, int k) {
    return static_cast<double>(mix(id, static_cast<std::uint64_t>(step) * 8 + k) >> 11) * 0x1p-53;
}

constexpr double dt = 1e-3;
constexpr double area = 0.01; // 0.1 m x 0.1 m

struct Particle {
    std::uint64_t id;
    std::int32_t material;
    double d, x[3], v[3], omega[3];
};

Particle particle(std::uint64_t id, std::int64_t step) {
    Particle p{};
    p.id = id;
    p.material = static_cast<std::int32_t>(id % 3); // material_count = 2: material 2 is "other"
    p.d = 1e-3 * (1.0 + 0.5 * unit(id, step, 6));
    p.x[0] = 0.1 * unit(id, step, 0);
    p.x[1] = 0.1 * unit(id, step, 1);
    p.x[2] = -0.05 + 1.1 * unit(id, step, 2); // some below z_min = 0, some above z_max = 1
    for (int c = 0; c < 3; ++c) {
        p.v[c] = 2.0 * unit(id, step, 3 + c) - 1.0; // |v| up to sqrt(3) > speed_max: overflow
        p.omega[c] = 10.0 * p.v[c];
    }
    return p;
}

/// The owner changes every 7 steps (migration) and depends on the number of simulation ranks.
int owner(std::uint64_t id, std::int64_t step, int n_sim) {
    return static_cast<int>(mix(id, static_cast<std::uint64_t>(step / 7) + 12345) %
                            static_cast<std::uint64_t>(n_sim));
}

/// The rows of `rank` (all rows when n_sim = 1), in descending id order.
RecordBatch make_batch(KindId kind, std::uint64_t n, std::int64_t step, int rank, int n_sim) {
    std::vector<Particle> mine;
    for (std::uint64_t id = n; id >= 1; --id)
        if (owner(id, step, n_sim) == rank) mine.push_back(particle(id, step));
    RecordBatch b(kind, step, static_cast<double>(step) * dt, rank, mine.size());
    const bool snap = kind == KindId::particle_snapshot;
    auto ids = b.column<std::uint64_t>(0);
    auto mat = b.column<std::int32_t>(1);
    auto d = b.column<double>(2);
    auto x = b.column<double>(3);
    auto v = b.column<double>(4);
    for (std::size_t i = 0; i < mine.size(); ++i) {
        ids[i] = mine[i].id;
        mat[i] = mine[i].material;
        d[i] = mine[i].d;
        for (int c = 0; c < 3; ++c) {
            x[3 * i + c] = mine[i].x[c];
            v[3 * i + c] = mine[i].v[c];
        }
    }
    if (snap) {
        auto w = b.column<double>(snapshot_field::omega);
        for (std::size_t i = 0; i < mine.size(); ++i)
            for (int c = 0; c < 3; ++c) w[3 * i + c] = mine[i].omega[c];
    }
    return b;
}

// ---- a synthetic gas field on 4 x 3 x 5 cells over the box [0, 0.1]^2 x [0, 1] --------------

constexpr int gnx = 4, gny = 3, gnz = 5, gcells = gnx * gny * gnz;

double gas_eps(std::int64_t cell, std::int64_t step) {
    return 0.4 + 0.6 * unit(static_cast<std::uint64_t>(cell) + 100000, step, 7);
}
double gas_p(std::int64_t cell, std::int64_t step) {
    const auto k = cell / (gnx * gny);
    return 2000.0 * (1.0 - 0.2 * static_cast<double>(k)) +
           50.0 * unit(static_cast<std::uint64_t>(cell) + 200000, step, 5);
}

/// The cells of `rank` (cut planes move every 7 steps, like a rebalanced grid), descending.
RecordBatch make_gas_batch(std::int64_t step, int rank, int n_sim) {
    std::vector<std::int64_t> mine;
    for (std::int64_t c = gcells - 1; c >= 0; --c)
        if (owner(static_cast<std::uint64_t>(c) + 7777, step, n_sim) == rank) mine.push_back(c);
    RecordBatch b(KindId::gas_sample, step, static_cast<double>(step) * dt, rank, mine.size());
    for (std::size_t r = 0; r < mine.size(); ++r) {
        b.column<std::int64_t>(gas_sample_field::cell)[r] = mine[r];
        b.column<double>(gas_sample_field::eps_f)[r] = gas_eps(mine[r], step);
        b.column<double>(gas_sample_field::p)[r] = gas_p(mine[r], step);
    }
    return b;
}

AnalysisConfig test_config(const std::string& out) {
    AnalysisConfig c;
    c.sample_every = 5;
    c.window_steps = 20;
    c.material_count = 2;
    c.height_bins = 10;
    c.z_min = 0.0;
    c.z_max = 1.0;
    c.cross_section_area = area;
    c.speed_bins = 8;
    c.speed_max = 1.5;
    c.vtk_every = 20;
    c.gas.enabled = true;
    c.gas.cells = {gnx, gny, gnz};
    c.gas.lo = {0.0, 0.0, 0.0};
    c.gas.hi = {0.1, 0.1, 1.0};
    c.tasks = default_tasks(c);
    c.output_dir = out;
    return c;
}

int world_rank() {
    return comm_rank(MPI_COMM_WORLD);
}
int world_size() {
    return comm_size(MPI_COMM_WORLD);
}

std::string out_dir(const std::string& label) {
    return "insitu_out/np" + std::to_string(world_size()) + "_" + label;
}

// ---- one run: steps [first, last] on P - K simulation and K analysis ranks ------------------

struct Run {
    int analysis_ranks = 0;
    std::uint64_t particles = 300;
    std::int64_t first = 0, last = 119;
    std::int64_t collect_at = -1;                    // collect_state at this step (-1: never)
    const std::vector<std::byte>* restore = nullptr; // restore_state before the first step
    int max_in_flight = 4;
    double analysis_delay_s = 0.0; // a slow analysis task (sleeps per batch)
    std::int64_t status_every = 0;
    std::string label;
};

struct Outcome {
    ResultFile file;                    // world rank 0: analysis.h5 as written
    std::vector<std::byte> blob;        // world rank 0 (= simulation rank 0)
    SendStats sent;                     // summed over simulation ranks (on world rank 0)
    std::int64_t messages_received = 0; // summed over analysis ranks
    std::int64_t status_calls = 0;      // status hook calls over the world
    std::int64_t snapshot_rows = 0;     // rows of all snapshot pieces over the world
    std::int64_t snapshot_pieces = 0;
    bool snapshots_sorted = true; // on every rank
    bool summaries_ok = true;
};

Outcome run(const Run& r) {
    Comms comms = split_world(r.analysis_ranks);
    const AnalysisConfig config = [&] {
        AnalysisConfig c = test_config(out_dir(r.label));
        c.max_in_flight = r.max_in_flight;
        return c;
    }();
    if (world_rank() == 0) std::filesystem::remove_all(config.output_dir);
    const int n_pieces = r.analysis_ranks > 0 ? r.analysis_ranks : comms.sim_size;

    long status_calls = 0, rows = 0, pieces = 0;
    int sorted = 1, summaries_ok = 1;
    AnalysisHooks hooks;
    hooks.snapshot = [&](std::int64_t step, double time, int piece, int np, const RecordBatch& b) {
        ++pieces;
        rows += static_cast<long>(b.size());
        auto ids = b.column<std::uint64_t>(snapshot_field::id);
        for (std::size_t i = 1; i < ids.size(); ++i)
            if (ids[i - 1] >= ids[i]) sorted = 0;
        if (np != n_pieces || piece < 0 || piece >= np || step % config.vtk_every != 0 ||
            time != static_cast<double>(step) * dt)
            sorted = 0;
    };
    hooks.status = [&](const RecordBatch& st, const std::vector<TaskSummary>& tasks) {
        ++status_calls;
        if (tasks.size() != 6 || tasks[0].name != "particle_count" || st.size() != 1 ||
            tasks[1].plot_x.size() != (tasks[1].plot_y.size()))
            summaries_ok = 0;
    };
    if (r.analysis_delay_s > 0)
        hooks.on_batch = [&](const RecordBatch&) {
            std::this_thread::sleep_for(std::chrono::duration<double>(r.analysis_delay_s));
        };

    Outcome out;
    SendStats mine;
    std::int64_t received = 0; // messages
    if (comms.is_simulation()) {
        auto link = make_analysis_link(comms, config, hooks);
        if (r.restore != nullptr) link->restore_state(*r.restore);
        for (std::int64_t s = r.first; s <= r.last; ++s) {
            if (link->due(KindId::particle_sample, s))
                link->send(make_batch(KindId::particle_sample, r.particles, s, comms.sim_rank,
                                      comms.sim_size));
            if (link->due(KindId::gas_sample, s))
                link->send(make_gas_batch(s, comms.sim_rank, comms.sim_size));
            if (link->due(KindId::particle_snapshot, s))
                link->send(make_batch(KindId::particle_snapshot, r.particles, s, comms.sim_rank,
                                      comms.sim_size));
            if (comms.sim_rank == 0 && r.status_every > 0 && s % r.status_every == 0) {
                RecordBatch st(KindId::status, s, static_cast<double>(s) * dt, 0, 1);
                st.column<std::int64_t>(status_field::step)[0] = s;
                st.column<std::int64_t>(status_field::particles)[0] =
                    static_cast<std::int64_t>(r.particles);
                link->send(st);
            }
            if (s == r.collect_at) out.blob = link->collect_state(s);
        }
        link->finish();
        mine = link->stats();
    } else {
        AnalysisServer server(comms, config, hooks);
        server.run();
        received = server.stats().messages;
    }
    MPI_Barrier(MPI_COMM_WORLD);
    if (world_rank() == 0) out.file = read_result_file(config.output_dir + "/analysis.h5");

    std::int64_t local[] = {mine.waits, mine.messages, received, status_calls, rows, pieces};
    std::int64_t sum[6];
    MPI_Allreduce(local, sum, 6, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    out.sent.waits = sum[0];
    out.sent.messages = sum[1];
    out.messages_received = sum[2];
    out.status_calls = sum[3];
    out.snapshot_rows = sum[4];
    out.snapshot_pieces = sum[5];
    int flags[] = {sorted, summaries_ok}, all[2];
    MPI_Allreduce(flags, all, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    out.snapshots_sorted = all[0] == 1;
    out.summaries_ok = all[1] == 1;
    free_comms(comms);
    return out;
}

// ---- the serial reference: the same tasks, one batch of all particles per step ---------------

struct Reference {
    ResultFile file;
    std::vector<std::byte> blob_at; // gather_state() after step `collect_at`
};

Reference reference(std::uint64_t n, std::int64_t last, std::int64_t collect_at) {
    AnalysisEngine engine(test_config(""), MPI_COMM_SELF, 1, 0, 1, {});
    Reference ref;
    for (std::int64_t s = 0; s <= last; ++s) {
        if (s % 5 == 0) {
            engine.consume(make_batch(KindId::particle_sample, n, s, 0, 1));
            engine.consume(make_gas_batch(s, 0, 1));
        }
        if (s == collect_at) ref.blob_at = engine.gather_state();
    }
    engine.finish();
    ref.file = engine.result_file();
    return ref;
}

template <class T> const std::vector<T>& values(const ResultFile& f, const char* g, const char* d) {
    const ResultGroup* grp = f.find(g);
    REQUIRE(grp != nullptr);
    const Dataset* ds = grp->find(d);
    REQUIRE(ds != nullptr);
    return std::get<std::vector<T>>(ds->data);
}

/// Counts, means and fractions computed directly from the formula (long double sums).
void check_against_direct(const ResultFile& f, std::uint64_t n, std::int64_t last) {
    const auto& step = values<std::int64_t>(f, "particle_count", "step");
    const auto& count = values<std::int64_t>(f, "particle_count", "count");
    REQUIRE(static_cast<std::int64_t>(step.size()) == last / 5 + 1);
    const std::int64_t per_mat[3] = {static_cast<std::int64_t>(n / 3),
                                     static_cast<std::int64_t>((n + 2) / 3),
                                     static_cast<std::int64_t>((n + 1) / 3)};
    for (std::size_t i = 0; i < step.size(); ++i) {
        CHECK(step[i] == static_cast<std::int64_t>(5 * i));
        for (int m = 0; m < 3; ++m) CHECK(count[3 * i + static_cast<std::size_t>(m)] == per_mat[m]);
    }

    const auto& nsamp = values<std::int64_t>(f, "height_profile", "n_samples");
    const auto& pcount = values<std::int64_t>(f, "height_profile", "count");
    const auto& vel = values<double>(f, "height_profile", "velocity");
    const auto& frac = values<double>(f, "height_profile", "solid_fraction");
    const auto& hcount = values<std::int64_t>(f, "speed_histogram", "count");
    const auto& overflow = values<std::int64_t>(f, "speed_histogram", "overflow");
    const std::size_t windows = nsamp.size();
    REQUIRE(windows == static_cast<std::size_t>(last / 20 + 1));
    // Quantization: each sample is rounded to 2^-64 m/s (error <= 2^-65), so a mean is within
    // 2^-65 of the exact mean of the doubles; int128 -> double, the scaling and the division add
    // at most ~2 ulp of |v| <= 1.
    const double v_tol = 0x1p-64 + 4 * std::numeric_limits<double>::epsilon();
    double worst_v = 0.0;
    for (std::size_t w = 0; w < windows; ++w) {
        long double sum_v[10][3] = {}, sum_vol[10] = {};
        std::int64_t cnt[10] = {}, hist[9] = {};
        std::int64_t samples = 0;
        for (std::int64_t s = static_cast<std::int64_t>(w) * 20;
             s < static_cast<std::int64_t>(w + 1) * 20 && s <= last; s += 5, ++samples)
            for (std::uint64_t id = 1; id <= n; ++id) {
                const Particle p = particle(id, s);
                const double speed = std::sqrt(p.v[0] * p.v[0] + p.v[1] * p.v[1] + p.v[2] * p.v[2]);
                ++hist[speed < 1.5 ? std::min(static_cast<int>(speed / 1.5 * 8), 7) : 8];
                if (!(p.x[2] >= 0.0 && p.x[2] < 1.0)) continue;
                const int b = std::min(static_cast<int>(p.x[2] * 10), 9);
                ++cnt[b];
                for (int c = 0; c < 3; ++c) sum_v[b][c] += p.v[c];
                sum_vol[b] += std::numbers::pi / 6.0 * p.d * p.d * p.d;
            }
        CHECK(nsamp[w] == samples);
        for (int k = 0; k < 8; ++k) CHECK(hcount[w * 8 + static_cast<std::size_t>(k)] == hist[k]);
        CHECK(overflow[w] == hist[8]);
        for (int b = 0; b < 10; ++b) {
            const std::size_t at = w * 10 + static_cast<std::size_t>(b);
            CHECK(pcount[at] == cnt[b]);
            for (int c = 0; c < 3; ++c) {
                const double direct = static_cast<double>(sum_v[b][c] / cnt[b]);
                const double err = std::fabs(vel[3 * at + static_cast<std::size_t>(c)] - direct);
                worst_v = std::max(worst_v, err);
                CHECK(err <= v_tol);
            }
            const double direct_frac = static_cast<double>(sum_vol[b] / (samples * area * 0.1L));
            CHECK(frac[at] == Approx(direct_frac).epsilon(1e-12));
        }
    }
    INFO("largest velocity-mean deviation " << worst_v);
    CHECK(worst_v <= v_tol);

    // gas tasks against the formulas, with long double sums over the cells. Quantization at
    // 2^-64 (p < 2^12 Pa, ε_f <= 1) makes every layer or time mean exact to ~1e-15 relative.
    const auto& gstep = values<std::int64_t>(f, "bed_pressure_drop", "step");
    const auto& drop = values<double>(f, "bed_pressure_drop", "pressure_drop");
    const auto& centroid = values<double>(f, "bed_height", "centroid_height");
    const auto& profile = values<double>(f, "bed_height", "solid_fraction");
    REQUIRE(gstep.size() == step.size());
    for (std::size_t i = 0; i < gstep.size(); ++i) {
        const std::int64_t s = gstep[i];
        long double bottom = 0, top = 0, phi[gnz] = {};
        for (std::int64_t c = 0; c < gcells; ++c) {
            const auto k = c / (gnx * gny);
            if (k == 0) bottom += gas_p(c, s);
            if (k == gnz - 1) top += gas_p(c, s);
            phi[k] += 1.0L - gas_eps(c, s);
        }
        CHECK(drop[i] == Approx(static_cast<double>((bottom - top) / (gnx * gny))).epsilon(1e-13));
        long double mass = 0, moment = 0;
        for (int k = 0; k < gnz; ++k) {
            CHECK(profile[i * gnz + static_cast<std::size_t>(k)] ==
                  Approx(static_cast<double>(phi[k] / (gnx * gny))).epsilon(1e-13));
            mass += phi[k];
            moment += phi[k] * (k + 0.5L) * 0.2L;
        }
        CHECK(centroid[i] == Approx(static_cast<double>(2 * moment / mass)).epsilon(1e-13));
    }
    const auto& mean = values<double>(f, "gas_fraction_field", "eps_f_mean");
    REQUIRE(mean.size() == windows * gcells);
    for (std::size_t w = 0; w < windows; ++w)
        for (std::int64_t c = 0; c < gcells; ++c) {
            long double sum = 0;
            for (std::int64_t s = static_cast<std::int64_t>(w) * 20;
                 s < static_cast<std::int64_t>(w + 1) * 20 && s <= last; s += 5)
                sum += gas_eps(c, s);
            CHECK(mean[w * gcells + static_cast<std::size_t>(c)] ==
                  Approx(static_cast<double>(sum / nsamp[w])).epsilon(1e-14));
        }
}

std::vector<int> ks() {
    std::vector<int> k;
    for (int K : {0, 1, 2})
        if (K < world_size()) k.push_back(K);
    return k;
}

} // namespace

TEST_CASE("in-situ results are bitwise independent of P and K and match the serial reference",
          "[mpi]") {
    const std::uint64_t n = 300;
    const std::int64_t last = 129; // 6 full windows and a partial one (steps 120-129)
    const std::int64_t collect_at = 47;
    Reference ref;
    if (world_rank() == 0) {
        ref = reference(n, last, collect_at);
        check_against_direct(ref.file, n, last);
    }
    for (int K : ks()) {
        SECTION("K = " + std::to_string(K)) {
            Run r;
            r.analysis_ranks = K;
            r.particles = n;
            r.last = last;
            r.collect_at = collect_at; // must not disturb the statistics
            r.status_every = 20;
            r.label = "det_K" + std::to_string(K);
            const Outcome o = run(r);
            if (world_rank() == 0) {
                std::string why;
                CHECK(same_bits(o.file, ref.file, &why));
                INFO(why);
                CHECK(why.empty());
                CHECK(o.blob == ref.blob_at); // the state blob is P- and K-independent too
                check_against_direct(o.file, n, last);
            }
            const int pieces = K > 0 ? K : world_size();
            CHECK(o.snapshot_pieces == 7 * pieces); // steps 0, 20, ..., 120
            CHECK(o.snapshot_rows == 7 * static_cast<std::int64_t>(n));
            CHECK(o.snapshots_sorted);
            CHECK(o.status_calls == 7);
            CHECK(o.summaries_ok);
            if (K > 0) CHECK(o.messages_received == o.sent.messages);
        }
    }
}

TEST_CASE("back-pressure: with one batch in flight and a slow analysis, senders wait and "
          "nothing is lost",
          "[mpi][ranks2]") {
    // needs an analysis rank: tagged [ranks2], which CMake runs only at 2-4 ranks
    REQUIRE(world_size() >= 2);
    Run r;
    r.analysis_ranks = 1;
    r.particles = 6000; // ~100 kB per rank and batch: above the eager limit
    r.last = 99;
    r.max_in_flight = 1;
    r.analysis_delay_s = 0.004;
    r.label = "backpressure";
    const Outcome o = run(r);
    CHECK(o.sent.waits > 0);
    CHECK(o.messages_received == o.sent.messages);
    if (world_rank() == 0) {
        const auto& total = values<std::int64_t>(o.file, "particle_count", "total");
        REQUIRE(total.size() == 20);
        for (std::int64_t t : total) CHECK(t == 6000);
    }
}

TEST_CASE("collect_state mid-window, restore on another K, continue: bitwise the same as an "
          "uninterrupted run",
          "[mpi][ranks2]") {
    // The two halves run on different K at every rank count (tagged [ranks2]: 2-4 ranks, since
    // one rank allows only K = 0): K 1 -> 0 at 2 ranks, 1 -> 2 at 3 and 4 ranks.
    REQUIRE(world_size() >= 2);
    const std::uint64_t n = 200;
    const std::int64_t last = 99, stop = 47; // window 2 is [40, 60): samples 40, 45 before stop
    const int k_max = world_size() - 1;
    const int k_first = 1, k_second = k_max >= 2 ? 2 : 0;
    REQUIRE(k_first != k_second);
    Run whole;
    whole.particles = n;
    whole.last = last;
    whole.analysis_ranks = 0;
    whole.label = "whole";
    const Outcome uninterrupted = run(whole);

    Run first = whole;
    first.analysis_ranks = k_first;
    first.last = stop;
    first.collect_at = stop;
    first.label = "first_half";
    const Outcome a = run(first);
    std::vector<std::byte> blob = a.blob; // world rank 0 = simulation rank 0 holds it
    if (world_rank() == 0) REQUIRE_FALSE(blob.empty());

    Run second = whole;
    second.analysis_ranks = k_second;
    second.first = stop + 1;
    second.restore = &blob;
    second.label = "second_half";
    const Outcome b = run(second);
    if (world_rank() == 0) {
        std::string why;
        CHECK(same_bits(b.file, uninterrupted.file, &why));
        INFO(why);
        CHECK(why.empty());
        // the first half's own file ends with the partial window 2 (2 samples, incomplete)
        const auto& ns = values<std::int64_t>(a.file, "height_profile", "n_samples");
        const auto& complete = values<std::int64_t>(a.file, "height_profile", "complete");
        REQUIRE(ns.size() == 3);
        CHECK(ns[2] == 2);
        CHECK(complete[2] == 0);
    }

    SECTION("a blob from another configuration is refused") {
        if (world_rank() == 0) {
            AnalysisConfig other = test_config("");
            other.height_bins = 11;
            AnalysisEngine e(other, MPI_COMM_SELF, 1, 0, 1, {});
            CHECK_THROWS_WITH(e.restore(blob), Catch::Contains("another analysis configuration"));
        }
    }
}
