#include "monitor/dashboard.hpp"

#include "base/error.hpp"
#include "monitor/chain.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <sys/ioctl.h>
#include <thread>
#include <unistd.h>

namespace pyrobed::monitor {
namespace {

constexpr int max_profile_rows = 16;
constexpr double stale_after_s = 120.0;

std::string fmt(const char* format, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

std::string num(double v) {
    return std::isfinite(v) ? fmt("%.4g", v) : std::string("nan");
}

// Collects lines and cuts each to the frame width (the frame is ASCII: bytes are columns).
class Frame {
public:
    explicit Frame(int width)
        : m_width(static_cast<std::size_t>(width)) {}
    void line(std::string s) {
        if (s.size() > m_width) s.resize(m_width);
        m_text += s;
        m_text += '\n';
    }
    // `left` then `right` aligned to the right edge (at least two spaces between).
    void split(const std::string& left, const std::string& right) {
        const std::size_t gap =
            left.size() + right.size() + 2 <= m_width ? m_width - left.size() - right.size() : 2;
        line(left + std::string(gap, ' ') + right);
    }
    std::size_t width() const { return m_width; }
    std::string text() && { return std::move(m_text); }

private:
    std::size_t m_width;
    std::string m_text;
};

std::string bar(double fraction, std::size_t width, char fill) {
    fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
    const auto n = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(width)));
    return std::string(n, fill) + std::string(width - n, ' ');
}

// Averages consecutive points into at most `rows` groups (group sizes differ by at most one).
Profile coarsen(const Profile& p, int rows) {
    const std::size_t n = p.x.size();
    if (n <= static_cast<std::size_t>(rows)) return p;
    Profile out{p.x_label, p.y_label, {}, {}};
    for (int r = 0; r < rows; ++r) {
        const std::size_t lo = n * static_cast<std::size_t>(r) / static_cast<std::size_t>(rows);
        const std::size_t hi = n * static_cast<std::size_t>(r + 1) / static_cast<std::size_t>(rows);
        double sx = 0.0, sy = 0.0;
        for (std::size_t i = lo; i < hi; ++i) {
            sx += p.x[i];
            sy += p.y[i];
        }
        out.x.push_back(sx / static_cast<double>(hi - lo));
        out.y.push_back(sy / static_cast<double>(hi - lo));
    }
    return out;
}

void render_profile(Frame& f, const Profile& p) {
    if (p.x.size() != p.y.size()) {
        f.line("  (profile: " + std::to_string(p.x.size()) + " x but " +
               std::to_string(p.y.size()) + " y values)");
        return;
    }
    if (p.x.empty()) {
        f.line("  " + p.y_label + " vs " + p.x_label + ": no data yet");
        return;
    }
    const Profile c = coarsen(p, max_profile_rows);
    f.line("  " + p.y_label + " vs " + p.x_label +
           (c.x.size() < p.x.size()
                ? " (" + std::to_string(p.x.size()) + " points, averaged in groups)"
                : ""));
    // Bars start at min(0, y_min), so positive data reads as "proportional to y".
    double lo = 0.0, hi = 0.0;
    for (const double y : c.y)
        if (std::isfinite(y)) {
            lo = std::min(lo, y);
            hi = std::max(hi, y);
        }
    constexpr std::size_t label_w = 10, value_w = 10;
    const std::size_t bar_w =
        f.width() > label_w + value_w + 6 ? f.width() - label_w - value_w - 6 : 1;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        const double y = c.y[i];
        const double frac = hi > lo && std::isfinite(y) ? (y - lo) / (hi - lo) : 0.0;
        std::string x = num(c.x[i]);
        if (x.size() < label_w) x.insert(0, label_w - x.size(), ' ');
        f.line("  " + x + " |" + bar(frac, bar_w, '#') + " " + num(y));
    }
}

std::string counts(const ParticleCounts& p) {
    std::string s = std::to_string(p.total);
    if (!p.by_material.empty()) {
        s += " (";
        bool first = true;
        for (const auto& [name, n] : p.by_material) {
            s += (first ? "" : ", ") + name + " " + std::to_string(n);
            first = false;
        }
        s += ")";
    }
    return s;
}

// e.g. "char 0.152  tar 0.702  gas 0.146 per kg converted; converted 1.23e-05 of 2.1e-05 kg
// (fed 2e-05, exited 1e-06 kg); out tar 3.1e-06, gas 6e-07 kg/s"
std::string yields_line(const Yields& y) {
    const double conv = 1.0 - y.unconverted;
    const auto per = [&](double v) { return conv > 0.0 ? num(v / conv) : std::string("--"); };
    std::string s = "char " + per(y.yield_char) + "  tar " + per(y.yield_tar) + "  gas " +
                    per(y.yield_gas) + " per kg converted; converted " + num(y.converted_kg) +
                    " of " + num(y.initial_solid_kg + y.fed_kg) + " kg (fed " + num(y.fed_kg) +
                    ", exited " + num(y.exited_kg) + " kg)";
    if (std::isfinite(y.tar_out_kg_s) && std::isfinite(y.gas_out_kg_s))
        s += "; out tar " + num(y.tar_out_kg_s) + ", gas " + num(y.gas_out_kg_s) + " kg/s";
    return s;
}

// e.g. "RTD mean biomass 0.512 s, sand 1.2 s; 1234 exited"
std::string residence_line(const LiveStatus& st) {
    std::string s;
    for (const MaterialResidence& r : st.residence)
        s += (s.empty() ? "RTD mean " : ", ") + r.material + " " + num(r.mean_s) + " s";
    if (s.empty()) s = "RTD mean -- (no exit in a closed window yet)";
    if (st.exited_particles) s += "; " + std::to_string(*st.exited_particles) + " exited";
    return s;
}

} // namespace

std::string format_duration(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0.0) return "--";
    const auto s = static_cast<long long>(std::llround(seconds));
    char buf[64];
    if (s < 60)
        std::snprintf(buf, sizeof buf, "%llds", s);
    else if (s < 3600)
        std::snprintf(buf, sizeof buf, "%lldm %02llds", s / 60, s % 60);
    else if (s < 86400)
        std::snprintf(buf, sizeof buf, "%lldh %02lldm", s / 3600, s % 3600 / 60);
    else
        std::snprintf(buf, sizeof buf, "%lldd %02lldh", s / 86400, s % 86400 / 3600);
    return buf;
}

std::string render_dashboard(const LiveStatus& s, int width, std::optional<double> age_seconds) {
    Frame f(std::clamp(width, 40, 400));
    const std::string rule(f.width(), '=');
    f.line(rule);
    f.split("pyrobed  " + (s.case_name.empty() ? std::string("(unnamed case)") : s.case_name),
            s.state);
    std::string when = "step " + std::to_string(s.step) + "   t = " + num(s.time) + " / " +
                       num(s.end_time) + " s   wall " + format_duration(s.wall_seconds);
    if (age_seconds) {
        when += "   updated " + format_duration(*age_seconds) + " ago";
        if (*age_seconds > stale_after_s && !is_final_state(s.state))
            when += " (STALE: is the job still running?)";
    }
    f.line(when);
    f.line(rule);

    // Progress by simulated time, the quantity end_time is stated in.
    const double fraction =
        s.end_time > 0.0 ? std::clamp(s.time / s.end_time, 0.0, 1.0) : (s.state == "finished");
    const std::string eta = s.state == "finished" ? "done"
                            : s.eta_seconds       ? "ETA " + format_duration(*s.eta_seconds)
                                                  : "ETA --";
    const std::string pct = fmt("%5.1f %%", 100.0 * fraction);
    const std::string tail = "  " + pct + "  " + eta;
    const std::size_t bar_w = f.width() > tail.size() + 12 ? f.width() - tail.size() - 2 : 10;
    f.line("[" + bar(fraction, bar_w, '#') + "]" + tail);
    f.line("");

    f.line("speed        " + fmt("%.3e", s.particle_steps_per_s) + " particle-steps/s" +
           (s.simulation_ranks > 0
                ? "   on " + std::to_string(s.simulation_ranks) + " simulation + " +
                      std::to_string(s.analysis_ranks) + " analysis rank(s)"
                : ""));
    f.line("particles    " + counts(s.particles));
    f.line("balance      imbalance " + fmt("%.3f", s.imbalance) + " (max/mean cost)");
    f.line("overlap      max " + fmt("%.3f", 100.0 * s.max_overlap_ratio) + " % of diameter");
    f.line("analysis     " + std::to_string(s.analysis_waits) + " waits, " +
           fmt("%.2f", s.analysis_wait_seconds) + " s waiting");
    if (!s.particle_temperature.empty()) {
        // e.g. "T_p          sand 612.4 K (300 - 900), biomass 350.2 K (300 - 410)"
        std::string t;
        for (const MaterialTemperature& m : s.particle_temperature)
            t += (t.empty() ? "" : ", ") + m.material + " " + num(m.mean) + " K (" + num(m.min) +
                 " - " + num(m.max) + ")";
        f.line("T_p          " + t + "   mean (range)");
    }
    if (s.yields) f.line("yields       " + yields_line(*s.yields));
    if (!s.residence.empty() || s.exited_particles) f.line("residence    " + residence_line(s));
    f.line("checkpoint   " + (s.latest_checkpoint.path.empty()
                                  ? std::string("none yet")
                                  : s.latest_checkpoint.path + " (step " +
                                        std::to_string(s.latest_checkpoint.step) + ")"));

    for (const TaskSummary& t : s.tasks) {
        f.line("");
        const std::string head = "-- " + t.name + " ";
        f.line(head + std::string(f.width() > head.size() ? f.width() - head.size() : 0, '-'));
        std::size_t key_w = 0;
        for (const auto& kv : t.scalars) key_w = std::max(key_w, kv.first.size());
        for (const auto& [key, value] : t.scalars)
            f.line("  " + key + std::string(key_w - key.size() + 3, ' ') + value);
        if (t.profile) render_profile(f, *t.profile);
    }
    f.line(rule);
    return std::move(f).text();
}

std::string status_path(const std::string& run_dir) {
    return (std::filesystem::path(run_dir) / "live" / "status.json").string();
}

int terminal_width() {
    winsize ws{};
    if (::isatty(STDOUT_FILENO) && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0)
        return ws.ws_col;
    if (const char* c = std::getenv("COLUMNS")) {
        const int n = std::atoi(c);
        if (n > 0) return n;
    }
    return 100;
}

namespace {

std::optional<double> age_of(const std::string& path) {
    std::error_code ec;
    const auto t = std::filesystem::last_write_time(path, ec);
    if (ec) return std::nullopt;
    const auto age = std::filesystem::file_time_type::clock::now() - t;
    return std::max(0.0, std::chrono::duration<double>(age).count());
}

std::string no_status(const std::string& run_dir, const std::string& path) {
    return std::filesystem::is_directory(run_dir)
               ? path
               : path + " (run directory " + run_dir + " does not exist)";
}

} // namespace

int run_monitor(const std::string& run_dir, bool once, double refresh_seconds, std::ostream& out) {
    if (!(refresh_seconds > 0.0) || !std::isfinite(refresh_seconds))
        throw InputError("monitor: --refresh must be a positive number of seconds, not " +
                         num(refresh_seconds));
    const std::string path = status_path(run_dir);
    // a run under a Slurm job chain (pyrobed submit): the chain's jobs below the dashboard
    const auto chain_text = [&]() -> std::string {
        const auto chain = read_chain(chain_path(run_dir));
        return chain ? render_chain(*chain, squeue_state) : std::string();
    };
    const auto chain_final = [&]() {
        const auto chain = read_chain(chain_path(run_dir));
        return !chain || (chain->state != "queued" && chain->state != "running" &&
                          chain->state != "resubmitted");
    };
    if (once) {
        const auto status = read_status(path);
        if (!status) {
            out << "no status yet: " << no_status(run_dir, path) << "\n" << chain_text();
            return 1;
        }
        out << render_dashboard(*status, terminal_width(), age_of(path)) << chain_text();
        return 0;
    }
    const auto pause = std::chrono::duration<double>(refresh_seconds);
    for (;;) {
        std::string frame;
        bool final = false;
        try {
            if (const auto status = read_status(path)) {
                frame = render_dashboard(*status, terminal_width(), age_of(path));
                final = is_final_state(status->state) && chain_final();
            } else {
                frame = "waiting for " + no_status(run_dir, path) + " ...\n";
            }
            frame += chain_text();
        } catch (const InputError& e) {
            // Writers replace the file atomically, so this is not a half-written file; show it
            // and keep polling: the next status may be fine.
            frame = std::string("cannot show the status: ") + e.what() + "\n";
        }
        out << "\x1b[2J\x1b[H" << frame << std::flush; // clear screen, cursor home
        if (final) return 0;
        std::this_thread::sleep_for(pause);
    }
}

} // namespace pyrobed::monitor
