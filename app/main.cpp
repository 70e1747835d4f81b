// pyrobed: the command line (ARCHITECTURE.md §8).
//   pyrobed run CASE.toml [--out DIR] [--set key=value ...] [--analysis-ranks K]
//   pyrobed check CASE.toml [--ranks P] [--set key=value ...]
//   pyrobed schema            (prints docs/case-reference.md)
#include "app/exit_codes.hpp"
#include "base/error.hpp"
#include "base/log.hpp"
#include "base/mpi_env.hpp"
#include "simulation/case_check.hpp"
#include "simulation/case_schema.hpp"
#include "simulation/simulation.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace fs = std::filesystem;
using namespace pyrobed;

namespace {

/// Every rank parses the same text (read by rank 0, broadcast), so all ranks fail the same way.
simulation::Case read_case_collective(const std::string& path,
                                      const std::vector<std::string>& overrides) {
    std::string text;
    int ok = 1;
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        std::ifstream in(path);
        if (!in) ok = 0;
        std::ostringstream os;
        os << in.rdbuf();
        text = os.str();
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ok) throw InputError(path + ": cannot read the case file");
    int len = static_cast<int>(text.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
    text.resize(static_cast<std::size_t>(len));
    MPI_Bcast(text.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
    return simulation::parse_case(text, path, overrides);
}

int cmd_run(const std::string& case_path, std::string out_dir,
            const std::vector<std::string>& overrides, int analysis_ranks) {
    Comms comms = split_world(analysis_ranks);
    const auto c = read_case_collective(case_path, overrides);
    if (out_dir.empty()) out_dir = "runs/" + fs::path(case_path).stem().string();
    int rc = app::exit_ok;
    if (comms.is_simulation()) {
        log::set_rank(comms.sim_rank);
        if (comms.sim_rank == 0) {
            fs::create_directories(out_dir);
            std::ofstream(out_dir + "/case.toml") << c.resolved_toml;
            std::ofstream(out_dir + "/log.txt", std::ios::trunc);
            log::open_file(out_dir + "/log.txt");
        }
        log::info("pyrobed " PYROBED_VERSION ": " + c.file + " on " +
                  std::to_string(comms.sim_size) + " simulation rank(s), " +
                  std::to_string(comms.analysis_ranks) + " analysis rank(s)");
        simulation::Simulation sim(c, comms.sim);
        sim.setup();
        const auto& dims = sim.decomposition().dims();
        log::info("particles " + std::to_string(sim.global_particles()) + ", blocks " +
                  std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                  std::to_string(dims[2]));
        for (const auto& ct : sim.collision_times())
            log::info("collision time " + ct.pair + ": t_c = " + std::to_string(ct.tc_s) +
                      " s, t_c/dt = " + std::to_string(ct.ratio));
        sim.run(c.time.steps - sim.step_count());
        const double loop = sim.loop_seconds();
        const auto np = sim.global_particles();
        const double pps = static_cast<double>(np) * static_cast<double>(c.time.steps) / loop;
        const std::string table = sim.timing_report(loop);
        char line[256];
        std::snprintf(line, sizeof line,
                      "loop time %.4g s on %d rank(s) for %lld steps with %lld particles: "
                      "%.4g particle-steps/s, %.4g per core",
                      loop, comms.sim_size, static_cast<long long>(c.time.steps),
                      static_cast<long long>(np), pps, pps / comms.sim_size);
        log::info(line);
        log::info("\n" + table);
        if (comms.sim_rank == 0) {
            std::ofstream js(out_dir + "/summary.json");
            js << "{\"case\": \"" << c.file << "\", \"ranks\": " << comms.sim_size
               << ", \"steps\": " << c.time.steps << ", \"particles\": " << np
               << ", \"loop_seconds\": " << loop << ", \"pps\": " << pps
               << ", \"rebuilds\": " << sim.rebuilds() << "}\n";
        }
        log::info("output: " + fs::absolute(out_dir).lexically_normal().string() +
                  " (log.txt, case.toml, summary.json)");
        log::close_file();
    }
    free_comms(comms);
    return rc;
}

int cmd_check(const std::string& case_path, int ranks, const std::vector<std::string>& overrides) {
    const auto c = simulation::read_case(case_path, overrides);
    if (comm_rank(MPI_COMM_WORLD) != 0) return app::exit_ok;
    std::ostringstream out;
    const int status = simulation::check_case(c, ranks, out);
    std::cout << out.str();
    return status == 0 ? app::exit_ok : app::exit_input_error;
}

} // namespace

int main(int argc, char** argv) {
    MpiSession mpi(&argc, &argv);
    CLI::App cli{"pyrobed: CFD-DEM for reactive dense gas-solid flows (DEM core).\n"
                 "Run under MPI as: mpirun -np P pyrobed run CASE.toml"};
    cli.require_subcommand(1);
    cli.set_version_flag("--version", PYROBED_VERSION);

    std::string case_path, out_dir;
    std::vector<std::string> overrides;
    int analysis_ranks = 0, ranks = 1;

    auto* run = cli.add_subcommand("run", "run a case");
    run->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    run->add_option("--out", out_dir, "run directory (default runs/<case name>)");
    run->add_option("--set", overrides, "override a case key, e.g. --set time.steps=100")
        ->take_all();
    run->add_option("--analysis-ranks", analysis_ranks,
                    "ranks reserved for in-situ analysis (default 0; they idle until the run "
                    "service lands)")
        ->check(CLI::NonNegativeNumber);

    auto* check = cli.add_subcommand("check", "validate a case and print what it would do");
    check->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    check->add_option("--ranks", ranks, "simulation ranks to plan the decomposition for")
        ->check(CLI::PositiveNumber);
    check->add_option("--set", overrides, "override a case key")->take_all();

    auto* schema = cli.add_subcommand("schema", "print the case-file reference (Markdown)");

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = comm_rank(MPI_COMM_WORLD) == 0 ? cli.exit(e) : (e.get_exit_code() ? 1 : 0);
        return rc == 0 ? 0 : app::exit_usage;
    }

    const bool root = comm_rank(MPI_COMM_WORLD) == 0;
    try {
        if (*run) return cmd_run(case_path, out_dir, overrides, analysis_ranks);
        if (*check) return cmd_check(case_path, ranks, overrides);
        if (*schema) {
            if (root) std::cout << simulation::case_reference_markdown();
            return app::exit_ok;
        }
    } catch (const InputError& e) {
        if (root) std::cerr << "error: " << e.what() << "\n";
        return app::exit_input_error;
    } catch (const NumericalError& e) {
        if (root) std::cerr << "numerical failure: " << e.what() << "\n";
        return app::exit_numerical;
    } catch (const std::exception& e) {
        std::cerr << "internal error on rank " << comm_rank(MPI_COMM_WORLD) << ": " << e.what()
                  << "\n";
        MPI_Abort(MPI_COMM_WORLD, app::exit_internal);
    }
    return app::exit_ok;
}
