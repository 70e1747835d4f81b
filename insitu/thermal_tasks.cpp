#include "insitu/thermal_tasks.hpp"

#include <algorithm>
#include <cmath>

#include "insitu/task_output.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

std::string material_label(int m, int material_count) {
    return m < material_count ? "material " + std::to_string(m) : std::string("other materials");
}

/// count, mean, min, max of the four sample_stats cells at `a` (NaN for no samples).
struct Stats {
    std::int64_t count;
    double mean, min, max;
};
Stats stats_of(const Exact* a, int bits) {
    const std::int64_t n = to_i64(a[0]);
    if (n == 0) return {0, nan, nan, nan};
    return {n, dequantize(a[1], bits) / static_cast<double>(n), dequantize(a[2], bits),
            dequantize(a[3], bits)};
}

// (e) T_p against height per material: per (material, height bin) the sample statistics
// [count, ΣT, min T, max T] (F = 64), and one more "bin" per material over all heights.
class TemperatureProfile final : public WindowTask {
public:
    explicit TemperatureProfile(const AnalysisConfig& c)
        : m_materials(c.material_count)
        , m_bins(c.height_bins)
        , m_z_min(c.z_min)
        , m_z_max(c.z_max)
        , m_dz((c.z_max - c.z_min) / c.height_bins) {}

    std::string name() const override { return "temperature_profile"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override {
        return width() * groups() * sample_stats_cells;
    }

    int bin(double z) const { return height_bin(z, m_z_min, m_z_max, m_bins); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto x = b.column<double>(sample_field::x);
        auto mat = b.column<std::int32_t>(sample_field::material);
        auto temperature = b.column<double>(temperature_column);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::size_t m = material_slot(mat[i]);
            const Exact q = quantize(temperature[i], temperature_bits);
            sample_stats_add(&acc[cell(m, static_cast<std::size_t>(m_bins))], q);
            const int k = bin(x[3 * i + 2]);
            if (k >= 0) sample_stats_add(&acc[cell(m, static_cast<std::size_t>(k))], q);
        }
    }

    void merge(std::span<Exact> into, std::span<const Exact> from) const override {
        for (std::size_t a = 0; a < into.size(); a += sample_stats_cells)
            sample_stats_merge(&into[a], &from[a]);
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"z_min", m_z_min},
                       {"z_max", m_z_max},
                       {"temperature_resolution", std::ldexp(1.0, -temperature_bits)},
                       {"columns", std::string("[:, m, :] for material m < material_count, then "
                                               "other materials; *_all_heights: every particle, "
                                               "also outside [z_min, z_max)")}},
                      {}};
        const auto nb = static_cast<std::uint64_t>(m_bins);
        std::vector<double> centre, edges;
        for (int k = 0; k < m_bins; ++k) centre.push_back(m_z_min + (k + 0.5) * m_dz);
        for (int k = 0; k <= m_bins; ++k) edges.push_back(m_z_min + k * m_dz);
        g.datasets.push_back(reals("z_center", {nb}, centre, "m"));
        g.datasets.push_back(reals("z_edges", {nb + 1}, edges, "m"));
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count, count_all;
        std::vector<double> mean, min, max, mean_all, min_all, max_all;
        for (const Window& w : windows)
            for (std::size_t m = 0; m < width(); ++m) {
                for (std::size_t k = 0; k < groups(); ++k) {
                    const Stats s = stats_of(&w.acc[task][cell(m, k)], temperature_bits);
                    const bool all = k == static_cast<std::size_t>(m_bins);
                    (all ? count_all : count).push_back(s.count);
                    (all ? mean_all : mean).push_back(s.mean);
                    (all ? min_all : min).push_back(s.min);
                    (all ? max_all : max).push_back(s.max);
                }
            }
        const std::uint64_t nw = windows.size(), nm = width();
        g.datasets.push_back(ints("count", {nw, nm, nb}, count));
        g.datasets.push_back(reals("mean_temperature", {nw, nm, nb}, mean, "K"));
        g.datasets.push_back(reals("min_temperature", {nw, nm, nb}, min, "K"));
        g.datasets.push_back(reals("max_temperature", {nw, nm, nb}, max, "K"));
        g.datasets.push_back(ints("count_all_heights", {nw, nm}, count_all));
        g.datasets.push_back(reals("mean_temperature_all_heights", {nw, nm}, mean_all, "K"));
        g.datasets.push_back(reals("min_temperature_all_heights", {nw, nm}, min_all, "K"));
        g.datasets.push_back(reals("max_temperature_all_heights", {nw, nm}, max_all, "K"));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,material,bin,z_center,"
                          "count,mean_temperature_k,min_temperature_k,max_temperature_k\n";
        for (const Window& w : windows)
            for (std::size_t m = 0; m < width(); ++m)
                for (std::size_t k = 0; k < groups(); ++k) {
                    const Stats s = stats_of(&w.acc[task][cell(m, k)], temperature_bits);
                    const bool all = k == static_cast<std::size_t>(m_bins);
                    // bin -1: all heights
                    out += window_csv_prefix(w) + "," + std::to_string(m) + "," +
                           (all ? std::string("-1,nan")
                                : std::to_string(k) + "," +
                                      fmt(m_z_min + (static_cast<double>(k) + 0.5) * m_dz)) +
                           "," + std::to_string(s.count) + "," + fmt(s.mean) + "," + fmt(s.min) +
                           "," + fmt(s.max) + "\n";
                }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "z [m]", "mean T_p [K]", {}, {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        const Window& w = windows.back();
        for (std::size_t m = 0; m < width(); ++m) {
            const Stats a =
                stats_of(&w.acc[task][cell(m, static_cast<std::size_t>(m_bins))], temperature_bits);
            if (a.count == 0) continue;
            s.temperature.push_back({static_cast<int>(m), a.count, a.mean, a.min, a.max});
            s.scalars.emplace_back("T_p " + material_label(static_cast<int>(m), m_materials) +
                                       " [K]",
                                   "mean " + fmt_short(a.mean) + ", range " + fmt_short(a.min) +
                                       " - " + fmt_short(a.max));
        }
        // the profile of all materials together: the bins' statistics merged over materials
        for (int k = 0; k < m_bins; ++k) {
            Exact all[sample_stats_cells] = {0, 0, 0, 0};
            for (std::size_t m = 0; m < width(); ++m)
                sample_stats_merge(all, &w.acc[task][cell(m, static_cast<std::size_t>(k))]);
            s.plot_x.push_back(m_z_min + (k + 0.5) * m_dz);
            s.plot_y.push_back(stats_of(all, temperature_bits).mean);
        }
        return s;
    }

private:
    std::size_t width() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t groups() const { return static_cast<std::size_t>(m_bins) + 1; }
    std::size_t material_slot(std::int32_t m) const {
        return m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : width() - 1;
    }
    std::size_t cell(std::size_t material, std::size_t bin_or_all) const {
        return (material * groups() + bin_or_all) * sample_stats_cells;
    }
    int m_materials, m_bins;
    double m_z_min, m_z_max, m_dz;
};

// (f) Heat rates per material: [particle-samples, Σq_convection, Σq_contact, Σq_pfp] (F = 64).
class HeatRates final : public WindowTask {
public:
    explicit HeatRates(const AnalysisConfig& c)
        : m_materials(c.material_count) {}

    std::string name() const override { return "heat_rates"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override { return width() * cells; }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto mat = b.column<std::int32_t>(sample_field::material);
        const std::span<const double> q[3] = {b.column<double>(heat_convection_column),
                                              b.column<double>(heat_contact_column),
                                              b.column<double>(heat_pfp_column)};
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::int32_t m = mat[i];
            Exact* a =
                &acc[(m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : width() - 1) *
                     cells];
            a[0] += 1;
            for (std::size_t k = 0; k < 3; ++k) a[1 + k] += quantize(q[k][i], heat_rate_bits);
        }
    }

    /// One material's window: sums (W, over the particle-samples), means per sample step (W)
    /// and shares of the net heat Q = Σq_convection + Σq_contact + Σq_pfp (NaN if Q = 0).
    struct Row {
        std::int64_t count;
        double sum[3], mean[3], share_convection, share_conduction, share_contact, share_pfp;
    };
    Row row(const Window& w, std::size_t task, std::size_t m) const {
        const Exact* a = &w.acc[task][m * cells];
        Row r{};
        r.count = to_i64(a[0]);
        const auto n = static_cast<double>(w.samples.size());
        for (std::size_t k = 0; k < 3; ++k) {
            r.sum[k] = dequantize(a[1 + k], heat_rate_bits);
            r.mean[k] = n > 0 ? r.sum[k] / n : nan;
        }
        // ratios of the exact integers (the scale 2^-F cancels): one rounding each
        const Exact total = a[1] + a[2] + a[3];
        const auto share = [&](Exact part) {
            // + 0.0: a zero share of a negative total reads 0, not -0
            return total != 0 ? static_cast<double>(part) / static_cast<double>(total) + 0.0 : nan;
        };
        r.share_convection = share(a[1]);
        r.share_conduction = share(a[2] + a[3]);
        r.share_contact = share(a[2]);
        r.share_pfp = share(a[3]);
        return r;
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"heat_rate_resolution", std::ldexp(1.0, -heat_rate_bits)},
                       {"columns", std::string("[:, m] for material m < material_count, then "
                                               "other materials; share_* of the net heat "
                                               "sum_convection + sum_contact + sum_pfp")}},
                      {}};
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count;
        std::vector<double> sum[3], mean[3], conv, cond, contact, pfp;
        for (const Window& w : windows)
            for (std::size_t m = 0; m < width(); ++m) {
                const Row r = row(w, task, m);
                count.push_back(r.count);
                for (std::size_t k = 0; k < 3; ++k) {
                    sum[k].push_back(r.sum[k]);
                    mean[k].push_back(r.mean[k]);
                }
                conv.push_back(r.share_convection);
                cond.push_back(r.share_conduction);
                contact.push_back(r.share_contact);
                pfp.push_back(r.share_pfp);
            }
        const std::vector<std::uint64_t> dims{windows.size(), width()};
        g.datasets.push_back(ints("count", dims, count));
        for (std::size_t k = 0; k < 3; ++k) {
            g.datasets.push_back(reals("sum_" + std::string(mechanism[k]), dims, sum[k], "W"));
            g.datasets.push_back(reals("mean_" + std::string(mechanism[k]), dims, mean[k], "W"));
        }
        g.datasets.push_back(reals("share_convection", dims, conv));
        g.datasets.push_back(reals("share_conduction", dims, cond));
        g.datasets.push_back(reals("share_contact", dims, contact));
        g.datasets.push_back(reals("share_pfp", dims, pfp));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out =
            "window,step_begin,step_end,n_samples,complete,material,count,sum_convection_w,"
            "sum_contact_w,sum_pfp_w,mean_convection_w,mean_contact_w,mean_pfp_w,"
            "share_convection,share_conduction,share_contact,share_pfp\n";
        for (const Window& w : windows)
            for (std::size_t m = 0; m < width(); ++m) {
                const Row r = row(w, task, m);
                out +=
                    window_csv_prefix(w) + "," + std::to_string(m) + "," + std::to_string(r.count);
                for (double v : r.sum) out += "," + fmt(v);
                for (double v : r.mean) out += "," + fmt(v);
                out += "," + fmt(r.share_convection) + "," + fmt(r.share_conduction) + "," +
                       fmt(r.share_contact) + "," + fmt(r.share_pfp) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "", "", {}, {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        for (std::size_t m = 0; m < width(); ++m) {
            const Row r = row(windows.back(), task, m);
            if (r.count == 0) continue;
            const std::string who = material_label(static_cast<int>(m), m_materials);
            s.scalars.emplace_back(who + " heat rate [W]",
                                   fmt_short(r.mean[0] + r.mean[1] + r.mean[2]));
            s.scalars.emplace_back(who + " shares", "conduction " +
                                                        fmt_short(100 * r.share_conduction) +
                                                        " %, convection " +
                                                        fmt_short(100 * r.share_convection) + " %");
        }
        return s;
    }

private:
    static constexpr std::size_t cells = 4; // particle-samples, Σq_convection, Σq_contact, Σq_pfp
    static constexpr const char* mechanism[3] = {"convection", "contact", "pfp"};
    std::size_t width() const { return static_cast<std::size_t>(m_materials) + 1; }
    int m_materials;
};

} // namespace

std::unique_ptr<WindowTask> make_temperature_profile(const AnalysisConfig& c) {
    return std::make_unique<TemperatureProfile>(c);
}

std::unique_ptr<WindowTask> make_heat_rates(const AnalysisConfig& c) {
    return std::make_unique<HeatRates>(c);
}

} // namespace pyrobed::insitu
