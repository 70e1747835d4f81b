#include "monitor/live_status.hpp"

#include "base/error.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace pyrobed::monitor {
namespace {

using nlohmann::json;

json number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

// Reads j[key] into v if present; null reads as NaN for doubles.
void read(const json& j, const char* key, double& v) {
    const auto it = j.find(key);
    if (it == j.end()) return;
    v = it->is_null() ? std::numeric_limits<double>::quiet_NaN() : it->get<double>();
}
template <class T> void read(const json& j, const char* key, T& v) {
    if (const auto it = j.find(key); it != j.end()) it->get_to(v);
}

json profile_json(const Profile& p) {
    json x = json::array(), y = json::array();
    for (const double v : p.x) x.push_back(number(v));
    for (const double v : p.y) y.push_back(number(v));
    return {{"x_label", p.x_label}, {"y_label", p.y_label}, {"x", x}, {"y", y}};
}

std::vector<double> doubles(const json& a, const char* what) {
    if (!a.is_array()) throw std::invalid_argument(std::string(what) + " is not an array");
    std::vector<double> out;
    out.reserve(a.size());
    for (const json& v : a)
        out.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    return out;
}

Profile profile_from(const json& j, const std::string& task) {
    Profile p;
    read(j, "x_label", p.x_label);
    read(j, "y_label", p.y_label);
    p.x = doubles(j.at("x"), "profile x");
    p.y = doubles(j.at("y"), "profile y");
    if (p.x.size() != p.y.size())
        throw std::invalid_argument("task '" + task + "': profile has " +
                                    std::to_string(p.x.size()) + " x and " +
                                    std::to_string(p.y.size()) + " y values");
    return p;
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
    throw std::runtime_error(what + " " + path + ": " + std::strerror(err));
}

} // namespace

bool is_final_state(std::string_view state) {
    return state == "finished" || state.starts_with("stopped") || state.starts_with("failed");
}

void to_json(nlohmann::json& j, const LiveStatus& s) {
    json temperature = json::array();
    for (const MaterialTemperature& t : s.particle_temperature)
        temperature.push_back({{"material", t.material},
                               {"samples", t.samples},
                               {"mean_k", number(t.mean)},
                               {"min_k", number(t.min)},
                               {"max_k", number(t.max)}});
    json yields(nullptr);
    if (const auto& y = s.yields)
        yields = {{"step", y->step},
                  {"time", number(y->time)},
                  {"yield_char", number(y->yield_char)},
                  {"yield_tar", number(y->yield_tar)},
                  {"yield_gas", number(y->yield_gas)},
                  {"unconverted", number(y->unconverted)},
                  {"initial_solid_kg", number(y->initial_solid_kg)},
                  {"fed_kg", number(y->fed_kg)},
                  {"exited_kg", number(y->exited_kg)},
                  {"converted_kg", number(y->converted_kg)},
                  {"tar_out_kg", number(y->tar_out_kg)},
                  {"gas_out_kg", number(y->gas_out_kg)},
                  {"tar_out_kg_s", number(y->tar_out_kg_s)},
                  {"gas_out_kg_s", number(y->gas_out_kg_s)}};
    json residence = json::array();
    for (const MaterialResidence& r : s.residence)
        residence.push_back({{"material", r.material}, {"mean_s", number(r.mean_s)}});
    json tasks = json::array();
    for (const TaskSummary& t : s.tasks) {
        json scalars = json::array();
        for (const auto& [name, value] : t.scalars)
            scalars.push_back({{"name", name}, {"value", value}});
        json task = {{"name", t.name}, {"scalars", scalars}};
        task["profile"] = t.profile ? profile_json(*t.profile) : json(nullptr);
        tasks.push_back(std::move(task));
    }
    j = json{
        {"format", "pyrobed live status"},
        {"version", status_format_version},
        {"case_name", s.case_name},
        {"state", s.state},
        {"step", s.step},
        {"time", number(s.time)},
        {"end_time", number(s.end_time)},
        {"wall_seconds", number(s.wall_seconds)},
        {"particle_steps_per_s", number(s.particle_steps_per_s)},
        {"eta_seconds", s.eta_seconds ? number(*s.eta_seconds) : json(nullptr)},
        {"particles", {{"total", s.particles.total}, {"by_material", s.particles.by_material}}},
        {"imbalance", number(s.imbalance)},
        {"max_overlap_ratio", number(s.max_overlap_ratio)},
        {"analysis_waits", s.analysis_waits},
        {"analysis_wait_seconds", number(s.analysis_wait_seconds)},
        {"latest_checkpoint",
         s.latest_checkpoint.path.empty()
             ? json(nullptr)
             : json{{"path", s.latest_checkpoint.path}, {"step", s.latest_checkpoint.step}}},
        {"simulation_ranks", s.simulation_ranks},
        {"analysis_ranks", s.analysis_ranks},
        {"particle_temperature", temperature},
        {"yields", yields},
        {"residence", residence},
        {"exited_particles", s.exited_particles ? json(*s.exited_particles) : json(nullptr)},
        {"tasks", tasks}};
}

void from_json(const nlohmann::json& j, LiveStatus& s) {
    if (!j.is_object()) throw std::invalid_argument("the top level is not a JSON object");
    const auto version = j.find("version");
    if (version == j.end() || !version->is_number_integer())
        throw std::invalid_argument("no integer \"version\": not a pyrobed status file");
    if (version->get<int>() > status_format_version)
        throw std::invalid_argument("version " + std::to_string(version->get<int>()) +
                                    " is newer than this pyrobed reads (" +
                                    std::to_string(status_format_version) + ")");
    s = LiveStatus{};
    j.at("state").get_to(s.state);
    read(j, "case_name", s.case_name);
    read(j, "step", s.step);
    read(j, "time", s.time);
    read(j, "end_time", s.end_time);
    read(j, "wall_seconds", s.wall_seconds);
    read(j, "particle_steps_per_s", s.particle_steps_per_s);
    if (const auto it = j.find("eta_seconds"); it != j.end() && !it->is_null())
        s.eta_seconds = it->get<double>();
    if (const auto it = j.find("particles"); it != j.end()) {
        read(*it, "total", s.particles.total);
        read(*it, "by_material", s.particles.by_material);
    }
    read(j, "imbalance", s.imbalance);
    read(j, "max_overlap_ratio", s.max_overlap_ratio);
    read(j, "analysis_waits", s.analysis_waits);
    read(j, "analysis_wait_seconds", s.analysis_wait_seconds);
    if (const auto it = j.find("latest_checkpoint"); it != j.end() && !it->is_null()) {
        it->at("path").get_to(s.latest_checkpoint.path);
        read(*it, "step", s.latest_checkpoint.step);
    }
    read(j, "simulation_ranks", s.simulation_ranks);
    read(j, "analysis_ranks", s.analysis_ranks);
    if (const auto it = j.find("particle_temperature"); it != j.end())
        for (const json& t : *it) {
            MaterialTemperature m;
            t.at("material").get_to(m.material);
            read(t, "samples", m.samples);
            read(t, "mean_k", m.mean);
            read(t, "min_k", m.min);
            read(t, "max_k", m.max);
            s.particle_temperature.push_back(std::move(m));
        }
    if (const auto it = j.find("yields"); it != j.end() && !it->is_null()) {
        Yields y;
        read(*it, "step", y.step);
        read(*it, "time", y.time);
        read(*it, "yield_char", y.yield_char);
        read(*it, "yield_tar", y.yield_tar);
        read(*it, "yield_gas", y.yield_gas);
        read(*it, "unconverted", y.unconverted);
        read(*it, "initial_solid_kg", y.initial_solid_kg);
        read(*it, "fed_kg", y.fed_kg);
        read(*it, "exited_kg", y.exited_kg);
        read(*it, "converted_kg", y.converted_kg);
        read(*it, "tar_out_kg", y.tar_out_kg);
        read(*it, "gas_out_kg", y.gas_out_kg);
        read(*it, "tar_out_kg_s", y.tar_out_kg_s);
        read(*it, "gas_out_kg_s", y.gas_out_kg_s);
        s.yields = y;
    }
    if (const auto it = j.find("residence"); it != j.end())
        for (const json& r : *it) {
            MaterialResidence m;
            r.at("material").get_to(m.material);
            read(r, "mean_s", m.mean_s);
            s.residence.push_back(std::move(m));
        }
    if (const auto it = j.find("exited_particles"); it != j.end() && !it->is_null())
        s.exited_particles = it->get<std::int64_t>();
    if (const auto it = j.find("tasks"); it != j.end()) {
        for (const json& t : *it) {
            TaskSummary task;
            t.at("name").get_to(task.name);
            if (const auto sc = t.find("scalars"); sc != t.end())
                for (const json& kv : *sc)
                    task.scalars.emplace_back(kv.at("name").get<std::string>(),
                                              kv.at("value").get<std::string>());
            if (const auto p = t.find("profile"); p != t.end() && !p->is_null())
                task.profile = profile_from(*p, task.name);
            s.tasks.push_back(std::move(task));
        }
    }
}

std::string to_json_text(const LiveStatus& s) {
    return json(s).dump(2) + "\n";
}

LiveStatus parse_status(const std::string& text, const std::string& name) {
    try {
        return json::parse(text).get<LiveStatus>();
    } catch (const std::exception& e) {
        // nlohmann's messages start with "[json.exception.type_error.302] ..." : keep them, they
        // name the JSON position or the offending type.
        throw InputError(name + ": malformed live status: " + e.what());
    }
}

void write_status_atomic(const std::string& path, const LiveStatus& status) {
    const std::string text = to_json_text(status);
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(parent, ec);
        if (ec && !std::filesystem::is_directory(parent))
            throw std::runtime_error("cannot create directory " + parent.string() + ": " +
                                     ec.message());
    }
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot open", tmp, errno);
    for (std::size_t done = 0; done < text.size();) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            fail("cannot write", tmp, err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        fail("cannot fsync", tmp, err);
    }
    if (::close(fd) != 0) fail("cannot close", tmp, errno);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        fail("cannot rename " + tmp + " to", path, errno);
}

std::optional<LiveStatus> read_status(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (!std::filesystem::exists(path)) return std::nullopt;
        throw InputError("cannot read the live status " + path);
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_status(text.str(), path);
}

} // namespace pyrobed::monitor
