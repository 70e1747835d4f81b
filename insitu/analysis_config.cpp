#include "insitu/analysis_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/config.hpp"
#include "base/error.hpp"
#include "insitu/residence_tasks.hpp"
#include "insitu/window_tasks.hpp"

namespace pyrobed::insitu {

namespace {

template <class T>
[[noreturn]] void bad(const std::string& key, const T& value, const std::string& why) {
    std::ostringstream os;
    os.precision(17);
    os << "analysis." << key << " = " << value << ": " << why;
    throw InputError(os.str());
}

template <class T> void in_range(const std::string& key, T value, T lo, T hi, const char* text) {
    if (!(value >= lo && value <= hi)) bad(key, value, std::string("allowed ") + text);
}

void finite(const std::string& key, double value) {
    if (!std::isfinite(value)) bad(key, value, "must be finite");
}

} // namespace

void validate(const AnalysisConfig& c) {
    constexpr std::int64_t big = std::int64_t{1} << 40;
    in_range<std::int64_t>("sample_every", c.sample_every, 1, big, "[1, 2^40]");
    in_range<std::int64_t>("window_steps", c.window_steps, 1, big, "[1, 2^40]");
    if (c.window_steps % c.sample_every != 0)
        bad("window_steps", c.window_steps,
            "must be a multiple of analysis.sample_every = " + std::to_string(c.sample_every));
    if (c.window_steps / c.sample_every > 1000000)
        bad("window_steps", c.window_steps,
            "more than 10^6 samples per window (window_steps / sample_every), allowed [1, 1e6]");
    for (const std::string& t : c.tasks)
        if (const std::string why = task_problem(t, c); !why.empty())
            bad("tasks", "\"" + t + "\"", why);
    if (c.gas.enabled)
        for (std::size_t a = 0; a < 3; ++a) {
            const std::string axis(1, "xyz"[a]);
            in_range("gas.cells." + axis, c.gas.cells[a], 1, 1 << 24, "[1, 2^24]");
            if (!(c.gas.hi[a] > c.gas.lo[a]) || !std::isfinite(c.gas.hi[a] - c.gas.lo[a]))
                bad("gas.hi." + axis, c.gas.hi[a], "must be finite and above gas.lo");
        }
    if (!(c.bed_surface_solid_fraction > 0.0 && c.bed_surface_solid_fraction < 1.0))
        bad("bed_surface_solid_fraction", c.bed_surface_solid_fraction, "allowed (0, 1)");
    in_range("material_count", c.material_count, 1, 4096, "[1, 4096]");
    in_range("height_bins", c.height_bins, 1, 1000000, "[1, 1e6]");
    finite("z_min", c.z_min);
    finite("z_max", c.z_max);
    if (!(c.z_max > c.z_min))
        bad("z_max", c.z_max,
            "must be greater than analysis.z_min = " + config::format_float(c.z_min) +
                ", allowed (z_min, inf)");
    if (!(c.cross_section_area > 0.0) || !std::isfinite(c.cross_section_area))
        bad("cross_section_area", c.cross_section_area, "allowed (0, inf) m^2");
    in_range("speed_bins", c.speed_bins, 1, 1000000, "[1, 1e6]");
    if (!(c.speed_max > 0.0) || !std::isfinite(c.speed_max))
        bad("speed_max", c.speed_max, "allowed (0, inf) m/s");
    in_range<std::int64_t>("vtk_every", c.vtk_every, 0, big, "[0, 2^40] (0 = never)");
    in_range("max_in_flight", c.max_in_flight, 1, 1024, "[1, 1024]");
    in_range("age_bins", c.age_bins, 1, 1000000, "[1, 1e6]");
    if (!(c.age_max_s > 0.0) || !std::isfinite(c.age_max_s))
        bad("age_max_s", c.age_max_s, "allowed (0, inf) s");
    in_range("rtd_bins", c.rtd_bins, 1, 1000000, "[1, 1e6]");
    if (!(c.rtd_max_s > 0.0) || !std::isfinite(c.rtd_max_s))
        bad("rtd_max_s", c.rtd_max_s, "allowed (0, inf) s");
    validate_residence_keys(c); // residence_tasks.cpp
}

std::string task_problem(const std::string& t, const AnalysisConfig& c) {
    const auto names = window_task_names();
    if (std::find(names.begin(), names.end(), t) == names.end()) {
        std::string allowed;
        for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
        return "unknown task" + config::did_you_mean(t, names) + "; allowed: " + allowed +
               ", or \"default\" for the scene's default set";
    }
    if ((t == "dense_bed_residence" || t == "dense_bed_escapes") && !c.dense_bed_height_m)
        return "needs analysis.dense_bed_height_m (m, allowed (0, inf)), the height of the dense "
               "bed's surface, which the case does not set";
    const auto gas_tasks = gas_task_names();
    if (!c.gas.enabled && std::find(gas_tasks.begin(), gas_tasks.end(), t) != gas_tasks.end())
        return "needs a gas phase (gas.model = \"isothermal\" or \"thermal\")";
    if (const auto missing = missing_sample_fields(t); !missing.empty()) {
        std::string fields;
        for (const auto& n : missing) fields += (fields.empty() ? "" : ", ") + n;
        return "needs the particle field(s) " + fields +
               " in the particle records, which this scene does not have (" +
               (t == "residence_profile"
                    ? std::string("reacting particles: [chemistry] model = \"pyrolysis\"")
                    : std::string("heat transfer: [heat] model = \"particles\"")) +
               ")";
    }
    return "";
}

std::vector<std::string> resolve_tasks(const std::vector<std::string>& requested,
                                       const std::vector<std::string>& where,
                                       const std::vector<std::string>& defaults,
                                       const AnalysisConfig& c) {
    if (requested.empty()) return defaults;
    std::vector<std::string> out;
    auto add = [&](const std::string& t) {
        if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
    };
    for (std::size_t i = 0; i < requested.size(); ++i) {
        const std::string& t = requested[i];
        if (t == "default") {
            for (const auto& d : defaults) add(d);
            continue;
        }
        if (const std::string why = task_problem(t, c); !why.empty())
            throw InputError((i < where.size() ? where[i] + ": " : std::string()) +
                             "analysis.tasks[" + std::to_string(i) + "] = \"" + t + "\": " + why);
        add(t);
    }
    return out;
}

std::string fingerprint(const AnalysisConfig& c) {
    std::ostringstream os;
    os.precision(17);
    os << "sample_every=" << c.sample_every << " window_steps=" << c.window_steps << " tasks=";
    for (const auto& t : c.tasks) os << t << ",";
    os << " material_count=" << c.material_count << " height_bins=" << c.height_bins
       << " z_min=" << c.z_min << " z_max=" << c.z_max
       << " cross_section_area=" << c.cross_section_area << " speed_bins=" << c.speed_bins
       << " speed_max=" << c.speed_max;
    if (c.gas.enabled) {
        os << " gas_cells=" << c.gas.cells[0] << "," << c.gas.cells[1] << "," << c.gas.cells[2]
           << " gas_lo=" << c.gas.lo[0] << "," << c.gas.lo[1] << "," << c.gas.lo[2]
           << " gas_hi=" << c.gas.hi[0] << "," << c.gas.hi[1] << "," << c.gas.hi[2]
           << " bed_surface_solid_fraction=" << c.bed_surface_solid_fraction;
    }
    // only with the tasks that read them (a state saved without these tasks keeps its print)
    auto has = [&](const char* t) {
        return std::find(c.tasks.begin(), c.tasks.end(), t) != c.tasks.end();
    };
    if (has("residence_profile")) os << " age_bins=" << c.age_bins << " age_max_s=" << c.age_max_s;
    if (has("residence_time_distribution"))
        os << " rtd_bins=" << c.rtd_bins << " rtd_max_s=" << c.rtd_max_s;
    os << residence_fingerprint(c); // residence_tasks.cpp
    return os.str();
}

std::vector<std::string> default_tasks(const AnalysisConfig& c) {
    std::vector<std::string> t = {"particle_count", "height_profile", "speed_histogram"};
    // reacting particles: their records carry the chemistry fields, and a gas has the species
    const bool reacting = missing_sample_fields("residence_profile").empty();
    if (c.gas.enabled)
        for (auto& g : gas_task_names())
            if (g != "tar_field" || reacting) t.push_back(g);
    for (auto& h : thermal_task_names())
        if (missing_sample_fields(h).empty()) t.push_back(h);
    if (reacting) {
        t.push_back("residence_profile");
        t.push_back("material_height_profile");
    }
    if (exit_kind_enabled()) { // scenes with feeders or removal
        t.push_back("exits");
        t.push_back("residence_time_distribution");
        for (auto& r : residence_default_tasks(c)) t.push_back(r); // residence_tasks.cpp
    }
    return t;
}

} // namespace pyrobed::insitu
