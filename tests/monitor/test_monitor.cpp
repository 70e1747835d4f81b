// Live status: JSON round trip, atomic rewrites under a concurrent reader, the dashboard frame,
// and run_monitor on a run directory (once, and polling until the run finishes).
#include "monitor/dashboard.hpp"
#include "monitor/live_status.hpp"

#include "base/error.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using namespace pyrobed;
using namespace pyrobed::monitor;
namespace fs = std::filesystem;

namespace {

LiveStatus sample() {
    LiveStatus s;
    s.case_name = "demo";
    s.state = "running";
    s.step = 12000;
    s.time = 0.12;
    s.end_time = 0.5;
    s.wall_seconds = 754.0;
    s.particle_steps_per_s = 1.234e6;
    s.eta_seconds = 3723.0; // 1h 02m 03s
    s.particles = {13608, {{"biomass", 608}, {"sand", 13000}}};
    s.imbalance = 1.083;
    s.max_overlap_ratio = 0.0081;
    s.analysis_waits = 3;
    s.analysis_wait_seconds = 0.52;
    s.latest_checkpoint = {"checkpoints/ckpt_000000010000.h5", 10000};
    s.simulation_ranks = 2;
    s.analysis_ranks = 1;
    s.particle_temperature = {{"biomass", 6080, 351.25, 300.0, 412.5},
                              {"sand", 130000, 1043.0, 1011.0, 1073.0}};
    Profile rtd{"residence time [s]", "pdf [1/s]", {}, {}};
    for (int i = 0; i < 40; ++i) {
        rtd.x.push_back(0.05 * (i + 0.5));
        rtd.y.push_back(std::exp(-0.05 * (i + 0.5)));
    }
    s.tasks.push_back({"rtd", {{"mean residence", "1.23 s"}, {"exited", "42"}}, rtd});
    s.tasks.push_back({"yields", {{"tar", "0.61 kg/kg"}}, std::nullopt});
    s.tasks.push_back(
        {"height", {}, Profile{"z [m]", "solid fraction [-]", {0.0, 0.1, 0.2}, {0.55, 0.3, 0.0}}});
    return s;
}

fs::path fresh(const std::string& name) {
    const fs::path dir = fs::path("monitor_out") / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

} // namespace

TEST_CASE("live status JSON round trip", "[unit]") {
    const LiveStatus s = sample();
    const nlohmann::json j = s;
    CHECK(j.at("version") == status_format_version);
    CHECK(j.at("particles").at("by_material").at("sand") == 13000);
    CHECK(j.at("tasks").at(1).at("profile").is_null());
    CHECK(j.at("particle_temperature").at(1).at("max_k") == 1073.0);
    CHECK(j.get<LiveStatus>() == s);
    CHECK(parse_status(to_json_text(s), "x") == s);

    // Unknown ETA and checkpoint: null in JSON, and back.
    LiveStatus u = s;
    u.eta_seconds.reset();
    u.latest_checkpoint = {};
    const nlohmann::json ju = u;
    CHECK(ju.at("eta_seconds").is_null());
    CHECK(ju.at("latest_checkpoint").is_null());
    CHECK(ju.get<LiveStatus>() == u);

    // Non-finite values are valid JSON (null) and read back as NaN.
    u.imbalance = std::nan("");
    const LiveStatus back = parse_status(to_json_text(u), "x");
    CHECK(std::isnan(back.imbalance));

    // Old or minimal writers: only version and state are required.
    const LiveStatus minimal = parse_status(R"({"version": 1, "state": "finished"})", "m");
    CHECK(minimal.state == "finished");
    CHECK(minimal.step == 0);
    CHECK_FALSE(minimal.eta_seconds);

    CHECK(is_final_state("finished"));
    CHECK(is_final_state("stopped for checkpoint"));
    CHECK(is_final_state("failed: NaN in particle 12"));
    CHECK_FALSE(is_final_state("running"));
}

namespace {

/// A reacting run's status: the budget of its latest thermo line, RTD means and exits.
LiveStatus reacting_sample() {
    LiveStatus s = sample();
    Yields y;
    y.step = 11900;
    y.time = 0.119;
    y.yield_char = 0.02;
    y.yield_tar = 0.5;
    y.yield_gas = 0.08;
    y.unconverted = 0.4; // per kg converted: char 0.0333, tar 0.8333, gas 0.1333
    y.initial_solid_kg = 0.0;
    y.fed_kg = 2.5e-5;
    y.exited_kg = 1.25e-6;
    y.converted_kg = 1.5e-5;
    y.tar_out_kg = 4e-6;
    y.gas_out_kg = 6e-7;
    y.tar_out_kg_s = 3.125e-5;
    y.gas_out_kg_s = 5e-6;
    s.yields = y;
    s.residence = {{"biomass", 0.512}, {"sand", 1.25}};
    s.exited_particles = 1234;
    return s;
}

} // namespace

TEST_CASE("live status with yields, RTD means and exits: JSON round trip, older files", "[unit]") {
    const LiveStatus s = reacting_sample();
    const nlohmann::json j = s;
    CHECK(j.at("yields").at("yield_tar") == 0.5);
    CHECK(j.at("yields").at("converted_kg") == 1.5e-5);
    CHECK(j.at("yields").at("step") == 11900);
    CHECK(j.at("residence").at(1).at("material") == "sand");
    CHECK(j.at("residence").at(1).at("mean_s") == 1.25);
    CHECK(j.at("exited_particles") == 1234);
    CHECK(j.at("version") == 1); // new keys only: version 1 readers ignore them
    CHECK(j.get<LiveStatus>() == s);
    CHECK(parse_status(to_json_text(s), "x") == s);

    // no budget, no exits: null, and back; NaN fluxes (no line before) are null and read as NaN
    LiveStatus cold = sample();
    const nlohmann::json jc = cold;
    CHECK(jc.at("yields").is_null());
    CHECK(jc.at("exited_particles").is_null());
    CHECK(jc.at("residence").empty());
    CHECK(jc.get<LiveStatus>() == cold);
    LiveStatus first = s;
    first.yields->tar_out_kg_s = std::nan("");
    const nlohmann::json jf = first;
    CHECK(jf.at("yields").at("tar_out_kg_s").is_null());
    const LiveStatus back = parse_status(to_json_text(first), "x");
    REQUIRE(back.yields);
    CHECK(std::isnan(back.yields->tar_out_kg_s));
    CHECK(back.yields->yield_tar == 0.5);

    // a file of an older writer (version 1 without the new keys) reads with them empty
    nlohmann::json old = s;
    old.erase("yields");
    old.erase("residence");
    old.erase("exited_particles");
    const LiveStatus o = parse_status(old.dump(), "old");
    CHECK_FALSE(o.yields);
    CHECK(o.residence.empty());
    CHECK_FALSE(o.exited_particles);
    CHECK(o.particles == s.particles);
    // a yields object with only some keys: defaults for the rest
    const LiveStatus part = parse_status(
        R"({"version": 1, "state": "running", "yields": {"step": 7, "yield_tar": 0.25}})", "p");
    REQUIRE(part.yields);
    CHECK(part.yields->step == 7);
    CHECK(part.yields->yield_tar == 0.25);
    CHECK(part.yields->fed_kg == 0.0);
    CHECK_THROWS_WITH(parse_status(R"({"version": 1, "state": "running", "residence": [{}]})", "r"),
                      Catch::Contains("r: malformed live status"));
}

TEST_CASE("dashboard: yields per kg converted, RTD means, exits, particles per material",
          "[unit]") {
    const std::string frame = render_dashboard(reacting_sample(), 200, 3.0);
    INFO(frame);
    // yield / (1 - unconverted): 0.02 / 0.6, 0.5 / 0.6, 0.08 / 0.6 (%.4g)
    CHECK(contains(frame, "yields       char 0.03333  tar 0.8333  gas 0.1333 per kg converted; "
                          "converted 1.5e-05 of 2.5e-05 kg (fed 2.5e-05, exited 1.25e-06 kg); "
                          "out tar 3.125e-05, gas 5e-06 kg/s"));
    CHECK(contains(frame, "residence    RTD mean biomass 0.512 s, sand 1.25 s; 1234 exited"));
    CHECK(contains(frame, "particles    13608 (biomass 608, sand 13000)"));
    // the lines sit with the run's health, above the checkpoint and the task list
    CHECK(frame.find("yields       ") < frame.find("checkpoint   "));
    CHECK(frame.find("residence    ") < frame.find("-- rtd "));
    // nothing converted yet: no yields per kg converted; no closed window with exits yet
    LiveStatus early = reacting_sample();
    early.yields->unconverted = 1.0;
    early.residence.clear();
    const std::string e = render_dashboard(early, 200);
    CHECK(contains(e, "yields       char --  tar --  gas -- per kg converted"));
    CHECK(contains(e, "residence    RTD mean -- (no exit in a closed window yet); 1234 exited"));
    // a scene without a budget or exits has neither line
    const std::string cold = render_dashboard(sample(), 200);
    CHECK_FALSE(contains(cold, "yields       "));
    CHECK_FALSE(contains(cold, "residence    "));
    // narrow terminals cut the lines, never wrap them
    std::istringstream lines(render_dashboard(reacting_sample(), 60));
    std::string line;
    std::size_t longest = 0;
    while (std::getline(lines, line)) longest = std::max(longest, line.size());
    CHECK(longest <= 60);
}

TEST_CASE("malformed status files are errors naming the file", "[unit]") {
    const fs::path dir = fresh("malformed");
    const std::string path = (dir / "status.json").string();
    CHECK_FALSE(read_status(path)); // missing: no status yet
    CHECK_FALSE(read_status((dir / "nowhere" / "status.json").string()));

    const auto bad = [&](const std::string& text, const std::string& message) {
        std::ofstream(path) << text;
        CHECK_THROWS_AS(read_status(path), InputError);
        CHECK_THROWS_WITH(read_status(path), Catch::Contains(path + ": malformed live status") &&
                                                 Catch::Contains(message));
    };
    bad("", "parse error");
    bad("{\"version\": 1, \"state\": \"running\"", "parse error");
    bad("[1, 2]", "not a JSON object");
    bad(R"({"state": "running"})", "not a pyrobed status file");
    bad(R"({"version": 99, "state": "running"})", "newer than this pyrobed reads");
    bad(R"({"version": 1})", "state");
    bad(R"({"version": 1, "state": "running", "step": "many"})", "type_error");
    bad(R"({"version": 1, "state": "running", "tasks": [{"name": "rtd", "profile":
        {"x": [1, 2], "y": [1]}}]})",
        "task 'rtd': profile has 2 x and 1 y values");
}

TEST_CASE("atomic status writes: a concurrent reader always sees a whole file", "[unit]") {
    const fs::path dir = fresh("atomic");
    const std::string path = (dir / "live" / "status.json").string(); // parent created
    write_status_atomic(path, sample());
    CHECK(read_status(path) == sample());
    CHECK_FALSE(fs::exists(path + ".tmp"));

    // The writer alternates a small and a large (~100 kB) status; the step says which, and
    // the reader checks the rest of the file agrees with it (step 12000: the first file).
    std::atomic<bool> stop{false};
    std::atomic<int> writes{0};
    std::thread writer([&] {
        LiveStatus s = sample();
        for (int i = 0; !stop; ++i) {
            s.step = i;
            s.tasks[0].profile->x.assign(i % 2 ? 4000 : 3, 0.125 * i);
            s.tasks[0].profile->y = s.tasks[0].profile->x;
            write_status_atomic(path, s);
            ++writes;
        }
    });
    int reads = 0, mismatches = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
    while (std::chrono::steady_clock::now() < until || writes < 20) {
        const auto s = read_status(path); // throws on a torn file
        REQUIRE(s);
        const auto& x = s->tasks.at(0).profile->x;
        if (s->step != 12000 && (x.size() != (s->step % 2 ? 4000u : 3u) || x[0] != 0.125 * s->step))
            ++mismatches;
        ++reads;
    }
    stop = true;
    writer.join();
    CHECK(mismatches == 0);
    CHECK(reads > 20);
    CHECK(writes >= 20);
}

TEST_CASE("dashboard frame of a known status", "[unit]") {
    const std::string frame = render_dashboard(sample(), 100, 3.0);
    INFO(frame);
    CHECK(contains(frame, "pyrobed  demo"));
    CHECK(contains(frame, "running"));
    CHECK(contains(frame, "step 12000   t = 0.12 / 0.5 s   wall 12m 34s   updated 3s ago"));
    CHECK(contains(frame, "]   24.0 %  ETA 1h 02m"));
    CHECK(contains(frame, "1.234e+06 particle-steps/s   on 2 simulation + 1 analysis rank(s)"));
    CHECK(contains(frame, "particles    13608 (biomass 608, sand 13000)"));
    CHECK(contains(frame, "imbalance 1.083"));
    CHECK(contains(frame, "max 0.810 % of diameter"));
    CHECK(contains(frame, "3 waits, 0.52 s waiting"));
    CHECK(contains(frame, "checkpoints/ckpt_000000010000.h5 (step 10000)"));
    CHECK(contains(frame, "T_p          biomass 351.2 K (300 - 412.5), sand 1043 K (1011 - 1073)"));
    LiveStatus cold = sample();
    cold.particle_temperature.clear();
    CHECK_FALSE(contains(render_dashboard(cold, 100, 3.0), "T_p"));
    CHECK(contains(frame, "-- rtd ---"));
    CHECK(contains(frame, "  mean residence   1.23 s"));
    CHECK(contains(frame, "pdf [1/s] vs residence time [s] (40 points, averaged in groups)"));
    CHECK(contains(frame, "tar   0.61 kg/kg"));

    std::istringstream lines(frame);
    std::string line;
    int bar_rows = 0, height_rows = 0;
    std::size_t longest = 0;
    while (std::getline(lines, line)) {
        longest = std::max(longest, line.size());
        if (contains(line, " |")) ++bar_rows;
        // The height profile: the largest value fills the bar, zero leaves it empty.
        if (contains(line, " |") && line.ends_with(" 0.55")) {
            CHECK(line.find(std::string(50, '#')) != std::string::npos);
            ++height_rows;
        }
        if (contains(line, "      0.2 |")) CHECK(line.find('#') == std::string::npos);
    }
    CHECK(longest <= 100);
    CHECK(bar_rows == 16 + 3); // the 40-point RTD in 16 groups, the 3-point height profile
    CHECK(height_rows == 1);

    // The progress bar is 24 % full.
    const auto open = frame.find('[');
    const auto close = frame.find(']', open);
    const std::string inside = frame.substr(open + 1, close - open - 1);
    const auto filled = std::count(inside.begin(), inside.end(), '#');
    CHECK(std::abs(static_cast<double>(filled) / static_cast<double>(inside.size()) - 0.24) < 0.02);

    LiveStatus done = sample();
    done.state = "finished";
    done.time = 0.5;
    const std::string end = render_dashboard(done, 60);
    CHECK(contains(end, "100.0 %  done"));
    LiveStatus stale = sample();
    stale.eta_seconds.reset();
    const std::string old = render_dashboard(stale, 200, 600.0);
    CHECK(contains(old, "ETA --"));
    CHECK(contains(old, "updated 10m 00s ago (STALE"));
    CHECK(render_dashboard(sample(), 10).find("\n========================================\n") !=
          std::string::npos); // clamped to 40 columns

    CHECK(format_duration(45.2) == "45s");
    CHECK(format_duration(125) == "2m 05s");
    CHECK(format_duration(3723) == "1h 02m");
    CHECK(format_duration(3 * 86400 + 4 * 3600 + 5) == "3d 04h");
    CHECK(format_duration(-1) == "--");
}

TEST_CASE("run_monitor --once on a run directory", "[unit]") {
    const fs::path run = fresh("run_once");
    std::ostringstream none;
    CHECK(run_monitor(run.string(), true, 2.0, none) == 1);
    CHECK(none.str() == "no status yet: " + status_path(run.string()) + "\n");
    std::ostringstream missing;
    CHECK(run_monitor((run / "typo").string(), true, 2.0, missing) == 1);
    CHECK(contains(missing.str(), "does not exist"));

    write_status_atomic(status_path(run.string()), sample());
    std::ostringstream out;
    CHECK(run_monitor(run.string(), true, 2.0, out) == 0);
    CHECK(contains(out.str(), "24.0 %  ETA 1h 02m"));
    CHECK(contains(out.str(), "updated 0s ago"));
    CHECK_FALSE(contains(out.str(), "\x1b[2J")); // a single frame is not a screen refresh

    std::ofstream(status_path(run.string())) << "{";
    std::ostringstream bad;
    CHECK_THROWS_AS(run_monitor(run.string(), true, 2.0, bad), InputError);
    CHECK_THROWS_AS(run_monitor(run.string(), true, 0.0, bad), InputError);
}

TEST_CASE("run_monitor polls until the run finishes", "[unit]") {
    const fs::path run = fresh("run_loop");
    const std::string path = status_path(run.string());
    std::thread job([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100)); // monitor waits for the file
        LiveStatus s = sample();
        for (int i = 0; i < 3; ++i) {
            s.step += 100;
            write_status_atomic(path, s);
            std::this_thread::sleep_for(std::chrono::milliseconds(60));
        }
        s.state = "stopped for checkpoint";
        write_status_atomic(path, s);
    });
    std::ostringstream out;
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_monitor(run.string(), false, 0.02, out);
    job.join();
    CHECK(rc == 0);
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
    const std::string text = out.str();
    CHECK(contains(text, "\x1b[2J\x1b[H"));
    CHECK(contains(text, "waiting for " + path));
    CHECK(contains(text, "step 12100"));
    // The last frame shows the final state.
    const std::string last = text.substr(text.rfind("\x1b[2J"));
    CHECK(contains(last, "stopped for checkpoint"));
    CHECK(contains(last, "step 12300"));
}
