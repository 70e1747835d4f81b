// pyrobed: the command line (ARCHITECTURE.md §8).
//   pyrobed run CASE.toml [--out DIR] [--set key=value ...] [--analysis-ranks K] [--max-hours H]
//                         [--overwrite]
//   pyrobed resume RUN [--max-hours H] [--analysis-ranks K] [--set key=value ...]
//                      [--restart-analysis]
//   pyrobed check CASE.toml [--ranks P] [--set key=value ...]
//   pyrobed inspect FILE.h5
//   pyrobed export-vtk FILE.h5|RUN [--out DIR]
//   pyrobed monitor RUN [--once] [--refresh S]
//   pyrobed submit CASE.toml|RUN --ranks P --time HH:MM:SS [--analysis-ranks K] [--partition X]
//                  [--chain-max N] [--out RUN] [--set key=value ...] [--sweep key=v1,v2 ...]
//                  [--max-hours H] [--signal-margin S] [--launcher srun|mpirun] [--dry-run]
//   pyrobed schema            (prints docs/case-reference.md)
#include "app/exit_codes.hpp"
#include "app/submit.hpp"
#include "base/error.hpp"
#include "base/log.hpp"
#include "base/mpi_env.hpp"
#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"
#include "monitor/dashboard.hpp"
#include "service/run_service.hpp"
#include "service/vtk_output.hpp"
#include "simulation/case_check.hpp"
#include "simulation/case_schema.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <spawn.h>
#include <sys/wait.h>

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

/// Reads a text file on rank 0 and broadcasts it (ok = false if unreadable).
std::string read_text_collective(const std::string& path, bool& ok) {
    std::string text;
    int good = 1;
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        std::ifstream in(path);
        good = in ? 1 : 0;
        std::ostringstream os;
        os << in.rdbuf();
        text = os.str();
    }
    MPI_Bcast(&good, 1, MPI_INT, 0, MPI_COMM_WORLD);
    ok = good != 0;
    int len = static_cast<int>(text.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
    text.resize(static_cast<std::size_t>(len));
    MPI_Bcast(text.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
    return text;
}

struct RunRequest {
    std::string case_path, out_dir;
    std::vector<std::string> overrides;
    int analysis_ranks = 0;
    double max_hours = 0;
    bool resume = false;
    bool restart_analysis = false;
    bool overwrite = false; // run: delete an earlier run's outputs in out_dir first
};

/// A new run must not mix with an earlier run's checkpoints in the same directory (resume would
/// pick the newest of either, and rotation would delete the new ones): refuse, or with
/// --overwrite delete the earlier run's outputs (world rank 0; the others wait).
void claim_run_directory(const std::string& dir, bool overwrite) {
    std::vector<fs::path> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir + "/checkpoints", ec))
        if (e.path().extension() == ".h5") found.push_back(e.path());
    if (!found.empty() && !overwrite) {
        std::sort(found.begin(), found.end());
        throw InputError(dir + " holds the checkpoints of an earlier run (" +
                         std::to_string(found.size()) + " files, e.g. " +
                         found.back().filename().string() + "): 'pyrobed resume " + dir +
                         "' continues it, --out chooses another directory, --overwrite deletes "
                         "the earlier run's outputs and starts afresh");
    }
    if (overwrite && comm_rank(MPI_COMM_WORLD) == 0)
        for (const char* sub : {"checkpoints", "analysis", "vtk", "vtk_checkpoints", "live"})
            fs::remove_all(dir + "/" + sub);
    MPI_Barrier(MPI_COMM_WORLD);
}

int cmd_run(RunRequest q) {
    Comms comms = split_world(q.analysis_ranks);
    simulation::Case c;
    if (q.resume) {
        // the run directory's resolved case (edit it, or --set, to extend a run)
        const std::string path = q.out_dir + "/case.toml";
        bool ok = false;
        const std::string text = read_text_collective(path, ok);
        if (!ok) throw InputError(q.out_dir + ": not a run directory (cannot read " + path + ")");
        c = simulation::parse_case(text, path, q.overrides);
    } else {
        c = read_case_collective(q.case_path, q.overrides);
        if (q.out_dir.empty()) q.out_dir = "runs/" + fs::path(q.case_path).stem().string();
        claim_run_directory(q.out_dir, q.overwrite);
    }
    log::set_rank(comms.is_simulation() ? comms.sim_rank : comms.world_rank);
    if (comms.world_rank == 0) {
        fs::create_directories(q.out_dir);
        // atomically: a job killed here must leave a run that still resumes
        const std::string tmp = q.out_dir + "/case.toml.tmp";
        std::ofstream(tmp) << c.resolved_toml;
        fs::rename(tmp, q.out_dir + "/case.toml");
        if (!q.resume) std::ofstream(q.out_dir + "/log.txt", std::ios::trunc);
        log::open_file(q.out_dir + "/log.txt");
    }
    log::info(std::string("pyrobed " PYROBED_VERSION ": ") + (q.resume ? "resume " : "") + c.file +
              " on " + std::to_string(comms.world_size - comms.analysis_ranks) +
              " simulation rank(s), " + std::to_string(comms.analysis_ranks) + " analysis rank(s)");
    service::RunOptions o;
    o.run_dir = q.out_dir;
    o.max_hours = q.max_hours;
    o.resume = q.resume;
    o.restart_analysis = q.restart_analysis;
    // Errors that every simulation rank raises together (input, numerical, checkpoint) end the
    // job with one code on every rank: the analysis ranks, released by the run service, learn
    // it here. Anything else may be local to a rank and goes straight to MPI_Abort in main().
    int rc = app::exit_ok;
    std::exception_ptr failure;
    try {
        const auto end = service::run_case(c, comms, o);
        rc = end == service::RunEnd::finished ? app::exit_ok : app::exit_checkpointed;
    } catch (const InputError&) {
        failure = std::current_exception(), rc = app::exit_input_error;
    } catch (const NumericalError&) {
        failure = std::current_exception(), rc = app::exit_numerical;
    } catch (const checkpoint::CheckpointError&) {
        failure = std::current_exception(), rc = app::exit_checkpoint_failed;
    }
    MPI_Allreduce(MPI_IN_PLACE, &rc, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (failure) {
        log::close_file();
        free_comms(comms);
        std::rethrow_exception(failure);
    }
    if (rc != app::exit_ok && rc != app::exit_checkpointed) { // an analysis rank's view
        free_comms(comms);
        return rc;
    }
    if (rc == app::exit_checkpointed)
        log::info("stopped with a checkpoint: continue with 'pyrobed resume " + q.out_dir +
                  "' (exit code 5)");
    log::info("output: " + fs::absolute(q.out_dir).lexically_normal().string() +
              " (log.txt, case.toml, summary.json, checkpoints/, analysis/, vtk/, live/)");
    log::close_file();
    free_comms(comms);
    return rc;
}

/// The summary and checksum verification of `pyrobed inspect` (every rank makes the same
/// collective calls; rank 0 prints). Throws CheckpointError if the file does not open as a
/// checkpoint (truncated, not HDF5, not pyrobed's) or a read fails.
int inspect_checkpoint(const std::string& file) {
    const bool root = comm_rank(MPI_COMM_WORLD) == 0;
    checkpoint::Reader r(file, MPI_COMM_WORLD);
    const auto problems = r.verify();
    auto attr_i = [&](const char* n) {
        return r.has_attribute("/", n) ? std::to_string(r.attribute_int64("/", n)) : "-";
    };
    auto attr_s = [&](const char* n) {
        return r.has_attribute("/", n) ? r.attribute_string("/", n) : std::string("-");
    };
    std::ostringstream out;
    out << file << "\n";
    out << "  step            " << attr_i("step") << "\n";
    if (r.has_attribute("/", "time"))
        out << "  time            " << r.attribute_double("/", "time") << " s\n";
    out << "  particles       " << attr_i("particles_total") << "\n";
    out << "  written by      " << attr_i("sim_ranks") << " simulation rank(s)\n";
    out << "  code version    " << attr_s("code_version") << "\n";
    out << "  format version  " << attr_i("format_version") << "\n";
    out << "  sections        " << attr_s("sections") << "\n";
    out << "  datasets:\n";
    for (const auto& d : r.datasets())
        out << "    " << d << "  [" << r.global_rows(d) << " x " << r.components(d) << "]\n";
    // a damaged case text is one of the problems verify() found: skip it, report those
    const bool case_ok = std::none_of(problems.begin(), problems.end(), [](const std::string& p) {
        return p.find("'case/toml'") != std::string::npos;
    });
    if (r.exists("case/toml") && case_ok) {
        const std::string text = r.read_text("case/toml");
        out << "  case (" << text.size() << " bytes, first lines):\n";
        std::istringstream in(text);
        std::string line;
        for (int k = 0; k < 12 && std::getline(in, line); ++k) out << "    " << line << "\n";
    }
    if (problems.empty()) {
        out << "  checksums       OK (every dataset read and verified)\n";
    } else {
        out << "  checksums       FAILED:\n";
        for (const auto& p : problems) out << "    " << p << "\n";
    }
    if (root) std::cout << out.str() << std::flush;
    if (problems.empty()) return app::exit_ok;
    if (root)
        std::cerr << "damaged checkpoint: " << file << ": " << problems.size()
                  << " problem(s) found by the checksums (listed above); exit code 2\n";
    return app::exit_input_error;
}

/// `pyrobed inspect FILE` (docs/exit-codes.md): 0 = intact; 2 = the file is damaged, whichever
/// check finds it (truncated or not HDF5 when opened, a flipped bit in the checksums, not a
/// pyrobed checkpoint); 6 = the file cannot be opened for reading at all (permissions).
int cmd_inspect(const std::string& file) {
    int readable = std::ifstream(file, std::ios::binary).good() ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &readable, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (!readable)
        throw checkpoint::CheckpointError(file + ": cannot be opened for reading (permissions?)");
    try {
        return inspect_checkpoint(file);
    } catch (const checkpoint::CheckpointError& e) { // agreed on every rank by the Reader
        if (comm_rank(MPI_COMM_WORLD) == 0)
            std::cerr << "damaged checkpoint: " << file << ": " << e.what() << "; exit code 2\n";
        return app::exit_input_error;
    }
}

int cmd_export_vtk(const std::string& target, std::string out_dir) {
    std::vector<fs::path> files;
    if (fs::is_directory(target)) {
        for (const auto& f : checkpoint::list_checkpoints(fs::path(target) / "checkpoints"))
            files.insert(files.begin(), f.path); // oldest first
        if (files.empty())
            throw InputError(target + ": no checkpoints in " + target + "/checkpoints");
        if (out_dir.empty()) out_dir = target + "/vtk_checkpoints";
    } else {
        files.push_back(target);
        if (out_dir.empty()) {
            const fs::path dir = fs::path(target).parent_path();
            out_dir =
                ((dir.filename() == "checkpoints" ? dir.parent_path() : dir) / "vtk_checkpoints")
                    .string();
        }
    }
    for (const auto& f : files) {
        const auto pvtp = service::export_checkpoint_vtk(f.string(), out_dir, MPI_COMM_WORLD);
        log::info(f.string() + " -> " + pvtp);
    }
    log::info("series: " + out_dir + "/particles.pvd (open it in ParaView)");
    return app::exit_ok;
}

int cmd_check(const std::string& case_path, int ranks, const std::vector<std::string>& overrides) {
    const auto c = simulation::read_case(case_path, overrides);
    if (comm_rank(MPI_COMM_WORLD) != 0) return app::exit_ok;
    std::ostringstream out;
    const int status = simulation::check_case(c, ranks, out);
    // the analysis layer resolves analysis.tasks (an unknown name throws, with its position)
    const auto tasks = service::analysis_tasks(c);
    out << "\nanalysis tasks (analysis.tasks"
        << (c.analysis.tasks.empty() ? " = [], the defaults" : "") << "):";
    for (const auto& t : tasks) out << " " << t;
    out << "\n";
    std::cout << out.str();
    return status == 0 ? app::exit_ok : app::exit_input_error;
}

} // namespace

/// `pyrobed report RUN`: tools/report.py through /usr/bin/python3 (the Debian interpreter with
/// h5py and matplotlib; PYROBED_PYTHON overrides it, PYROBED_TOOLS_DIR the script's directory).
int cmd_report(const std::string& run_dir, const std::string& out_dir, int pattern,
               const std::string& since) {
    if (comm_rank(MPI_COMM_WORLD) != 0) return app::exit_ok;
    const char* py_env = std::getenv("PYROBED_PYTHON");
    const char* tools_env = std::getenv("PYROBED_TOOLS_DIR");
    const std::string python = py_env ? py_env : "/usr/bin/python3";
    const std::string script =
        std::string(tools_env ? tools_env : PYROBED_TOOLS_DIR) + "/report.py";
    if (!std::filesystem::exists(script))
        throw InputError("pyrobed report: " + script +
                         " not found (set PYROBED_TOOLS_DIR to the repository's tools/)");
    std::vector<std::string> args{python, script, run_dir};
    if (!out_dir.empty()) args.insert(args.end(), {"--out", out_dir});
    if (pattern > 0) args.insert(args.end(), {"--pattern", std::to_string(pattern)});
    if (!since.empty()) args.insert(args.end(), {"--since", since});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
        throw InputError("pyrobed report: cannot start " + python +
                         " (install python3-h5py python3-matplotlib, or set PYROBED_PYTHON)");
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? app::exit_ok : app::exit_input_error;
}

int main(int argc, char** argv) {
    app::remember_environment(); // before MPI_Init adds its own (for sbatch in `submit`)
    MpiSession mpi(&argc, &argv);
    CLI::App cli{"pyrobed: CFD-DEM for reactive dense gas-solid flows.\n"
                 "Run under MPI as: mpirun -np P pyrobed run CASE.toml"};
    cli.require_subcommand(1);
    cli.set_version_flag("--version", PYROBED_VERSION);

    std::string case_path, out_dir, target;
    std::vector<std::string> overrides;
    int analysis_ranks = 0, ranks = 1;
    double max_hours = 0, refresh = 2;
    bool once = false, restart_analysis = false, overwrite = false;

    auto* run = cli.add_subcommand("run", "run a case");
    run->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    run->add_option("--out", out_dir, "run directory (default runs/<case name>)");
    run->add_flag("--overwrite", overwrite,
                  "the run directory may hold an earlier run: delete its checkpoints, analysis, "
                  "VTK and live status first (without it such a directory is refused)");
    run->add_option("--set", overrides, "override a case key, e.g. --set time.steps=100")
        ->take_all();
    run->add_option("--analysis-ranks", analysis_ranks,
                    "ranks (the last K of the job) reserved for in-situ analysis, VTK and live "
                    "status; 0 runs them in-line on the simulation ranks (default)")
        ->check(CLI::NonNegativeNumber);
    run->add_option("--max-hours", max_hours,
                    "wall-clock limit: at 0.99 x H write a checkpoint and exit with code 5")
        ->check(CLI::NonNegativeNumber);

    auto* resume = cli.add_subcommand(
        "resume", "continue a run from its newest checkpoint that verifies (any rank count)");
    resume->add_option("run_dir", out_dir, "run directory")
        ->required()
        ->check(CLI::ExistingDirectory);
    resume->add_option("--max-hours", max_hours, "wall-clock limit, as for run")
        ->check(CLI::NonNegativeNumber);
    resume->add_option("--analysis-ranks", analysis_ranks, "as for run")
        ->check(CLI::NonNegativeNumber);
    resume
        ->add_option("--set", overrides,
                     "override a key of RUN/case.toml, e.g. --set time.steps=200000 to extend")
        ->take_all();
    resume->add_flag("--restart-analysis", restart_analysis,
                     "drop the checkpoint's analysis state and start the in-situ analysis afresh "
                     "at the resume step (needed after changing [analysis] keys or updating to a "
                     "build with other tasks); the old results move to RUN/analysis.until_<step>/ "
                     "(never overwritten)");

    auto* check = cli.add_subcommand("check", "validate a case and print what it would do");
    check->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    check->add_option("--ranks", ranks, "simulation ranks to plan the decomposition for")
        ->check(CLI::PositiveNumber);
    check->add_option("--set", overrides, "override a case key")->take_all();

    auto* inspect = cli.add_subcommand(
        "inspect", "summary and checksum verification of a checkpoint (exit 2 if damaged: "
                   "truncated, a flipped bit, not a checkpoint)");
    inspect->add_option("file", target, "checkpoint file (.h5)")
        ->required()
        ->check(CLI::ExistingFile);

    auto* export_vtk =
        cli.add_subcommand("export-vtk", "VTK particle files (.pvtp/.vtp + .pvd) from a "
                                         "checkpoint or every checkpoint of a run");
    export_vtk->add_option("source", target, "checkpoint file or run directory")
        ->required()
        ->check(CLI::ExistingPath);
    export_vtk->add_option("--out", out_dir, "output directory (default RUN/vtk_checkpoints)");

    auto* monitor_cmd =
        cli.add_subcommand("monitor", "live dashboard of a running job (RUN/live/status.json)");
    monitor_cmd->add_option("run_dir", out_dir, "run directory")->required();
    monitor_cmd->add_flag("--once", once, "print one frame and exit");
    monitor_cmd->add_option("--refresh", refresh, "seconds between frames")
        ->check(CLI::PositiveNumber);

    auto* schema = cli.add_subcommand("schema", "print the case-file reference (Markdown)");

    int report_pattern = 0;
    auto* report = cli.add_subcommand(
        "report", "the paper's figures and tables of a reactive run as PNG and CSV, with the "
                  "paper's values beside (RUN/report/; works on a run that is still going)");
    report->add_option("run_dir", out_dir, "run directory")
        ->required()
        ->check(CLI::ExistingDirectory);
    report->add_option("--out", target, "output directory (default RUN/report)");
    std::string report_since;
    report
        ->add_option("--since", report_since,
                     "statistics of the analysis windows that begin at or after T (s) only, e.g. "
                     "once the feed has run long enough for steady yields (default: all)")
        ->check(CLI::NonNegativeNumber);
    report
        ->add_option("--pattern", report_pattern,
                     "the paper's shrinkage pattern to compare with (default: the case's)")
        ->check(CLI::Range(1, 4));
    app::SubmitRequest submit_q;
    auto* submit = cli.add_subcommand(
        "submit", "run a case as a Slurm job chain: each job stops with a checkpoint before its "
                  "time limit and submits the next one, which resumes (docs/cluster.md); run "
                  "it on the login node, without mpirun");
    submit
        ->add_option("case", submit_q.target,
                     "case file (TOML), or an existing run directory to continue in a new chain")
        ->required()
        ->check(CLI::ExistingPath);
    submit->add_option("--ranks", submit_q.ranks, "simulation ranks P")
        ->required()
        ->check(CLI::PositiveNumber);
    submit
        ->add_option("--analysis-ranks", submit_q.analysis_ranks,
                     "analysis ranks K (each job asks for P + K tasks)")
        ->check(CLI::NonNegativeNumber);
    submit
        ->add_option("--time", submit_q.time_limit,
                     "time limit of each job, HH:MM:SS or D-HH:MM:SS (sbatch --time)")
        ->required();
    submit->add_option("--partition", submit_q.partition, "Slurm partition (default: the site's)");
    submit
        ->add_option("--chain-max", submit_q.chain_max,
                     "at most N jobs in the chain, the first included (default 20)")
        ->check(CLI::PositiveNumber);
    submit->add_option("--out", submit_q.out_dir,
                       "run directory (default runs/<case name>); with --sweep the parent of one "
                       "directory per point");
    submit->add_option("--set", submit_q.overrides, "override a case key, as for run")->take_all();
    submit
        ->add_option("--sweep", submit_q.sweeps,
                     "key=v1,v2,... (repeatable): a job array over the Cartesian product, one run "
                     "directory per point named by its values, e.g. RUN/gas.inlet_velocity_m_s=0.2")
        ->take_all();
    submit
        ->add_option("--max-hours", submit_q.max_hours,
                     "--max-hours H for every job: stop with a checkpoint at 0.99 x H (besides "
                     "the signal before the time limit)")
        ->check(CLI::NonNegativeNumber);
    submit
        ->add_option("--signal-margin", submit_q.signal_margin_s,
                     "seconds before the time limit that Slurm signals the job to stop (default: "
                     "2 x the newest checkpoint's write time + 60 s, or 120 s without one)")
        ->check(CLI::PositiveNumber);
    submit->add_option("--launcher", submit_q.launcher, "srun (default) or mpirun")
        ->check(CLI::IsMember({"srun", "mpirun"}));
    submit->add_flag("--dry-run", submit_q.dry_run,
                     "write the run directories and RUN/job.sbatch and print the script; do not "
                     "submit");

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = comm_rank(MPI_COMM_WORLD) == 0 ? cli.exit(e) : (e.get_exit_code() ? 1 : 0);
        return rc == 0 ? 0 : app::exit_usage;
    }

    const bool root = comm_rank(MPI_COMM_WORLD) == 0;
    try {
        if (*run || *resume) {
            RunRequest q;
            q.case_path = case_path;
            q.out_dir = out_dir;
            q.overrides = overrides;
            q.analysis_ranks = analysis_ranks;
            q.max_hours = max_hours;
            q.resume = resume->parsed();
            q.restart_analysis = restart_analysis;
            q.overwrite = overwrite;
            return cmd_run(q);
        }
        if (*submit) return root ? app::cmd_submit(submit_q) : app::exit_ok;
        if (*inspect) return cmd_inspect(target);
        if (*export_vtk) return cmd_export_vtk(target, out_dir);
        if (*monitor_cmd) return root ? monitor::run_monitor(out_dir, once, refresh, std::cout) : 0;
        if (*check) return cmd_check(case_path, ranks, overrides);
        if (*report) return cmd_report(out_dir, target, report_pattern, report_since);
        if (*schema) {
            if (root) std::cout << simulation::case_reference_markdown();
            return app::exit_ok;
        }
    } catch (const InputError& e) {
        if (root) std::cerr << "error: " << e.what() << "\n";
        return app::exit_input_error;
    } catch (const checkpoint::CheckpointError& e) {
        if (root) std::cerr << "checkpoint error: " << e.what() << "\n";
        return app::exit_checkpoint_failed;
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
