#include "insitu/window_tasks.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>

#include "base/error.hpp"
#include "insitu/exit_tasks.hpp"
#include "insitu/gas_tasks.hpp"
#include "insitu/pyrolysis_tasks.hpp"
#include "insitu/residence_tasks.hpp"
#include "insitu/task_output.hpp"
#include "insitu/thermal_tasks.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

// (a) Particle count per material at every sample step.
class ParticleCount final : public WindowTask {
public:
    explicit ParticleCount(const AnalysisConfig& c)
        : m_materials(c.material_count)
        , m_slots(c.window_steps / c.sample_every)
        , m_sample_every(c.sample_every) {}

    std::string name() const override { return "particle_count"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override {
        return static_cast<std::size_t>(m_slots) * width();
    }

    void accumulate(const RecordBatch& b, std::int64_t slot, std::span<Exact> acc) const override {
        std::vector<std::int64_t> n(width(), 0);
        for (std::int32_t m : b.column<std::int32_t>(sample_field::material))
            ++n[m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : width() - 1];
        for (std::size_t k = 0; k < width(); ++k)
            acc[static_cast<std::size_t>(slot) * width() + k] += n[k];
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"columns", std::string("count[:, m] for material m < material_count, "
                                               "then other materials")}},
                      {}};
        const std::uint64_t n = add_sample_datasets(g, windows);
        std::vector<std::int64_t> count, total;
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                std::int64_t sum = 0;
                for (std::size_t k = 0; k < width(); ++k) {
                    count.push_back(to_i64(w.acc[task][cell(w, s, k)]));
                    sum += count.back();
                }
                total.push_back(sum);
            }
        g.datasets.push_back(ints("count", {n, width()}, count));
        g.datasets.push_back(ints("total", {n}, total));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "step,time,window";
        for (int m = 0; m < m_materials; ++m) out += ",material_" + std::to_string(m);
        out += ",other,total\n";
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                out += std::to_string(s) + "," + fmt(t) + "," + std::to_string(w.index);
                std::int64_t sum = 0;
                for (std::size_t k = 0; k < width(); ++k) {
                    const auto c = to_i64(w.acc[task][cell(w, s, k)]);
                    sum += c;
                    out += "," + std::to_string(c);
                }
                out += "," + std::to_string(sum) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "time [s]", "particles", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        const Window& w = windows.back();
        for (const auto& [step, t] : w.samples) {
            std::int64_t sum = 0;
            for (std::size_t k = 0; k < width(); ++k) sum += to_i64(w.acc[task][cell(w, step, k)]);
            s.plot_x.push_back(t);
            s.plot_y.push_back(static_cast<double>(sum));
        }
        if (!s.plot_y.empty()) s.scalars.emplace_back("particles", fmt_short(s.plot_y.back()));
        return s;
    }

private:
    std::size_t width() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t cell(const Window& w, std::int64_t step, std::size_t k) const {
        return static_cast<std::size_t>((step - w.step_begin) / m_sample_every) * width() + k;
    }
    int m_materials;
    std::int64_t m_slots, m_sample_every;
};

// (b) Profiles against height: per bin, particle-samples, velocity sums (F = 64) and particle
// volume sums (F = 96), time-averaged over the window's samples.
class HeightProfile final : public WindowTask {
public:
    explicit HeightProfile(const AnalysisConfig& c)
        : m_bins(c.height_bins)
        , m_z_min(c.z_min)
        , m_z_max(c.z_max)
        , m_area(c.cross_section_area)
        , m_dz((c.z_max - c.z_min) / c.height_bins) {}

    std::string name() const override { return "height_profile"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override {
        return static_cast<std::size_t>(m_bins) * cells;
    }

    int bin(double z) const { return height_bin(z, m_z_min, m_z_max, m_bins); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto x = b.column<double>(sample_field::x);
        auto v = b.column<double>(sample_field::v);
        auto d = b.column<double>(sample_field::diameter);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const int k = bin(x[3 * i + 2]);
            if (k < 0) continue;
            Exact* a = &acc[static_cast<std::size_t>(k) * cells];
            a[0] += 1;
            for (int c = 0; c < 3; ++c) a[1 + c] += quantize(v[3 * i + c], velocity_bits);
            a[4] += quantize(std::numbers::pi / 6.0 * d[i] * d[i] * d[i], volume_bits);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"z_min", m_z_min},
                       {"z_max", m_z_max},
                       {"cross_section_area", m_area},
                       {"velocity_resolution", std::ldexp(1.0, -velocity_bits)},
                       {"volume_resolution", std::ldexp(1.0, -volume_bits)}},
                      {}};
        const auto nb = static_cast<std::uint64_t>(m_bins);
        std::vector<double> centre, edges;
        for (int k = 0; k < m_bins; ++k) centre.push_back(m_z_min + (k + 0.5) * m_dz);
        for (int k = 0; k <= m_bins; ++k) edges.push_back(m_z_min + k * m_dz);
        g.datasets.push_back(reals("z_center", {nb}, centre, "m"));
        g.datasets.push_back(reals("z_edges", {nb + 1}, edges, "m"));
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count;
        std::vector<double> mean_count, velocity, fraction;
        for (const Window& w : windows)
            for (int k = 0; k < m_bins; ++k) {
                const Row r = row(w, task, k);
                count.push_back(r.count);
                mean_count.push_back(r.mean_count);
                velocity.insert(velocity.end(), r.v, r.v + 3);
                fraction.push_back(r.solid_fraction);
            }
        const std::uint64_t nw = windows.size();
        g.datasets.push_back(ints("count", {nw, nb}, count));
        g.datasets.push_back(reals("mean_count", {nw, nb}, mean_count));
        g.datasets.push_back(reals("velocity", {nw, nb, 3}, velocity, "m/s"));
        g.datasets.push_back(reals("solid_fraction", {nw, nb}, fraction));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,bin,z_center,count,"
                          "mean_count,vx,vy,vz,solid_fraction\n";
        for (const Window& w : windows)
            for (int k = 0; k < m_bins; ++k) {
                const Row r = row(w, task, k);
                out += window_csv_prefix(w) + "," + std::to_string(k) + "," +
                       fmt(m_z_min + (k + 0.5) * m_dz) + "," + std::to_string(r.count) + "," +
                       fmt(r.mean_count) + "," + fmt(r.v[0]) + "," + fmt(r.v[1]) + "," +
                       fmt(r.v[2]) + "," + fmt(r.solid_fraction) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "z [m]", "solid fraction", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        double top = nan, peak = 0.0;
        for (int k = 0; k < m_bins; ++k) {
            const Row r = row(windows.back(), task, k);
            s.plot_x.push_back(m_z_min + (k + 0.5) * m_dz);
            s.plot_y.push_back(r.solid_fraction);
            if (r.count > 0) top = m_z_min + (k + 1) * m_dz;
            peak = std::max(peak, r.solid_fraction);
        }
        s.scalars.emplace_back("max solid fraction", fmt_short(peak));
        s.scalars.emplace_back("highest occupied bin top [m]", fmt_short(top));
        return s;
    }

private:
    static constexpr std::size_t cells = 5; // count, sum vx, sum vy, sum vz, sum volume

    struct Row {
        std::int64_t count;
        double mean_count, v[3], solid_fraction;
    };

    Row row(const Window& w, std::size_t task, int k) const {
        const Exact* a = &w.acc[task][static_cast<std::size_t>(k) * cells];
        Row r{};
        r.count = to_i64(a[0]);
        const auto n = static_cast<double>(w.samples.size());
        r.mean_count = n > 0 ? static_cast<double>(r.count) / n : nan;
        for (int c = 0; c < 3; ++c)
            r.v[c] = r.count > 0
                         ? dequantize(a[1 + c], velocity_bits) / static_cast<double>(r.count)
                         : nan;
        r.solid_fraction = n > 0 ? dequantize(a[4], volume_bits) / (n * m_area * m_dz) : nan;
        return r;
    }

    int m_bins;
    double m_z_min, m_z_max, m_area, m_dz;
};

// (c) Histogram of particle speeds |v| on [0, speed_max), plus an overflow count.
class SpeedHistogram final : public WindowTask {
public:
    explicit SpeedHistogram(const AnalysisConfig& c)
        : m_bins(c.speed_bins)
        , m_max(c.speed_max) {}

    std::string name() const override { return "speed_histogram"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override { return static_cast<std::size_t>(m_bins) + 1; }

    /// The bin of a speed; m_bins for speeds >= speed_max (and NaN).
    int bin(double speed) const {
        if (!(speed < m_max)) return m_bins;
        return std::min(static_cast<int>(speed / m_max * m_bins), m_bins - 1);
    }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto v = b.column<double>(sample_field::v);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const double s = std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                       v[3 * i + 2] * v[3 * i + 2]);
            acc[static_cast<std::size_t>(bin(s))] += 1;
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(), {{"speed_max", m_max}}, {}};
        const auto nb = static_cast<std::uint64_t>(m_bins);
        std::vector<double> edges;
        for (int k = 0; k <= m_bins; ++k) edges.push_back(m_max * k / m_bins);
        g.datasets.push_back(reals("speed_edges", {nb + 1}, edges, "m/s"));
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count, overflow;
        std::vector<double> pdf;
        for (const Window& w : windows) {
            const auto p = probability_density(w, task);
            for (int k = 0; k < m_bins; ++k)
                count.push_back(to_i64(w.acc[task][static_cast<std::size_t>(k)]));
            overflow.push_back(to_i64(w.acc[task][nb]));
            pdf.insert(pdf.end(), p.begin(), p.end());
        }
        const std::uint64_t nw = windows.size();
        g.datasets.push_back(ints("count", {nw, nb}, count));
        g.datasets.push_back(ints("overflow", {nw}, overflow));
        g.datasets.push_back(reals("pdf", {nw, nb}, pdf, "s/m"));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,bin,speed_low,speed_high,"
                          "count,pdf,overflow\n";
        for (const Window& w : windows) {
            const auto p = probability_density(w, task);
            const auto overflow = to_i64(w.acc[task][static_cast<std::size_t>(m_bins)]);
            for (int k = 0; k < m_bins; ++k)
                out += window_csv_prefix(w) + "," + std::to_string(k) + "," +
                       fmt(m_max * k / m_bins) + "," + fmt(m_max * (k + 1) / m_bins) + "," +
                       std::to_string(to_i64(w.acc[task][static_cast<std::size_t>(k)])) + "," +
                       fmt(p[static_cast<std::size_t>(k)]) + "," + std::to_string(overflow) + "\n";
        }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "|v| [m/s]", "pdf [s/m]", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        const auto p = probability_density(windows.back(), task);
        for (int k = 0; k < m_bins; ++k) {
            s.plot_x.push_back(m_max * (k + 0.5) / m_bins);
            s.plot_y.push_back(p[static_cast<std::size_t>(k)]);
        }
        s.scalars.emplace_back(
            "overflow",
            std::to_string(to_i64(windows.back().acc[task][static_cast<std::size_t>(m_bins)])));
        return s;
    }

private:
    /// count / (all samples incl. overflow x bin width); NaN when the window has no samples.
    std::vector<double> probability_density(const Window& w, std::size_t task) const {
        Exact total = 0;
        for (Exact c : w.acc[task]) total += c;
        const double width = m_max / m_bins;
        std::vector<double> p;
        for (int k = 0; k < m_bins; ++k)
            p.push_back(total > 0 ? static_cast<double>(w.acc[task][static_cast<std::size_t>(k)]) /
                                        (static_cast<double>(total) * width)
                                  : nan);
        return p;
    }

    int m_bins;
    double m_max;
};

struct Entry {
    const char* name;
    std::function<std::unique_ptr<WindowTask>(const AnalysisConfig&)> make;
};

// The registry: one line per task, keyed by the name used in the case file.
const std::vector<Entry>& registry() {
    static const std::vector<Entry> r = {
        {"particle_count", [](const auto& c) { return std::make_unique<ParticleCount>(c); }},
        {"height_profile", [](const auto& c) { return std::make_unique<HeightProfile>(c); }},
        {"speed_histogram", [](const auto& c) { return std::make_unique<SpeedHistogram>(c); }},
        {"bed_pressure_drop", make_bed_pressure_drop},
        {"bed_height", make_bed_height},
        {"gas_fraction_field", make_gas_fraction_field},
        {"temperature_profile", make_temperature_profile},
        {"heat_rates", make_heat_rates},
        {"exits", make_exits_task},
        {"residence_profile", make_residence_profile},
        {"residence_time_distribution", make_residence_time_distribution},
        {"material_height_profile", make_material_height_profile},
        {"tar_field", make_tar_field},
        {"dense_bed_residence", make_dense_bed_residence},
        {"dense_bed_escapes", make_dense_bed_escapes},
        {"exit_position_residence", make_exit_position_residence},
    };
    return r;
}

} // namespace

std::vector<std::string> window_task_names() {
    std::vector<std::string> names;
    for (const Entry& e : registry()) names.emplace_back(e.name);
    return names;
}

std::vector<std::string> gas_task_names() {
    return {"bed_pressure_drop", "bed_height", "gas_fraction_field", "tar_field"};
}

std::vector<std::string> thermal_task_names() {
    return {"temperature_profile", "heat_rates"};
}

std::vector<std::string> missing_sample_fields(const std::string& task) {
    std::vector<std::string> needed;
    if (task == "temperature_profile") needed = {temperature_column};
    if (task == "heat_rates")
        needed = {heat_convection_column, heat_contact_column, heat_pfp_column};
    if (task == "residence_profile") needed = residence_profile_columns();
    std::vector<std::string> missing;
    const RecordKind& kind = record_kind(KindId::particle_sample);
    for (const auto& f : needed)
        if (kind.find(f) < 0) missing.push_back(f);
    return missing;
}

bool samples_gas(const AnalysisConfig& c) {
    for (const auto& t : make_window_tasks(c))
        if (t->consumes() == KindId::gas_sample) return true;
    return false;
}

std::vector<std::unique_ptr<WindowTask>> make_window_tasks(const AnalysisConfig& c) {
    std::vector<std::unique_ptr<WindowTask>> tasks;
    for (const Entry& e : registry())
        if (std::find(c.tasks.begin(), c.tasks.end(), e.name) != c.tasks.end())
            tasks.push_back(e.make(c));
    return tasks;
}

} // namespace pyrobed::insitu
