#include "insitu/pyrolysis_tasks.hpp"

#include <cmath>
#include <numbers>

#include "insitu/task_output.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

/// A per-particle quantity of residence_profile: its name in the results (and the sample column
/// it comes from, except the first three, which are derived), unit and fixed-point bits.
struct Quantity {
    const char* name;
    const char* unit;
    int bits;
};
// F = 96 for the small ones (m, kg/s: resolution 1.3e-29, a sample below 2^30), F = 64 for the
// rest (resolution 5.4e-20, a sample below 2^62)
constexpr Quantity quantities[] = {
    {"diameter", "m", 96},         {"d_over_d0", "-", 64},       {"conversion", "-", 64},
    {"temperature", "K", 64},      {"rate_primary", "kg/s", 96}, {"rate_tar", "kg/s", 96},
    {"rate_char_gas", "kg/s", 96}, {"reaction_heat", "W", 64},   {"heat_convection", "W", 64},
    {"heat_contact", "W", 64},     {"heat_pfp", "W", 64},
};
constexpr std::size_t n_quantities = std::size(quantities);

// Accumulator of residence_profile: per age bin (age_bins, then the overflow bin ≥ age_max)
// [count, Σ quantity...]; one set per window.
class ResidenceProfile final : public WindowTask {
public:
    explicit ResidenceProfile(const AnalysisConfig& c)
        : m_bins(c.age_bins)
        , m_max(c.age_max_s) {}

    std::string name() const override { return "residence_profile"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override { return stride * bins(); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto d = b.column<double>(sample_field::diameter);
        const auto birth = b.column<double>("birth_time");
        const auto m0 = b.column<double>("initial_wood_mass");
        const auto d0 = b.column<double>("initial_diameter");
        const auto cellulose = b.column<double>("cellulose_mass");
        const auto active = b.column<double>("active_mass");
        const auto temperature = b.column<double>("temperature");
        const std::span<const double> direct[] = {
            b.column<double>("rate_primary"),    b.column<double>("rate_tar"),
            b.column<double>("rate_char_gas"),   b.column<double>("reaction_heat"),
            b.column<double>("heat_convection"), b.column<double>("heat_contact"),
            b.column<double>("heat_pfp")};
        for (std::size_t i = 0; i < b.size(); ++i) {
            if (!(m0[i] > 0.0)) continue; // not a reacting particle
            Exact* a = &acc[stride * value_bin(b.time() - birth[i], m_max, m_bins)];
            const double v[4] = {d[i], d[i] / d0[i], 1.0 - (cellulose[i] + active[i]) / m0[i],
                                 temperature[i]};
            a[0] += 1;
            for (std::size_t q = 0; q < 4; ++q) a[1 + q] += quantize(v[q], quantities[q].bits);
            for (std::size_t q = 4; q < n_quantities; ++q)
                a[1 + q] += quantize(direct[q - 4][i], quantities[q].bits);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"age_max", m_max},
                       {"age_bins", std::int64_t{m_bins}},
                       {"columns", std::string("[:, k]: age bin k on [0, age_max), then the "
                                               "overflow bin (age >= age_max); per window, and "
                                               "total_* over all windows")}},
                      {}};
        add_window_datasets(g, windows);
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        std::vector<double> centre;
        for (int k = 0; k < m_bins; ++k) centre.push_back((k + 0.5) * m_max / m_bins);
        centre.push_back(nan);
        g.datasets.push_back(reals("age_center", {bins()}, centre, "s"));
        const std::vector<std::uint64_t> dims{windows.size(), bins()};
        for (std::size_t q = 0; q <= n_quantities; ++q) {
            std::vector<std::int64_t> counts;
            std::vector<double> means;
            for (const Window& w : windows)
                for (std::size_t k = 0; k < bins(); ++k)
                    q == 0 ? counts.push_back(to_i64(w.acc[task][stride * k]))
                           : means.push_back(mean(&w.acc[task][stride * k], q));
            std::vector<std::int64_t> tcounts;
            std::vector<double> tmeans;
            for (std::size_t k = 0; k < bins(); ++k)
                q == 0 ? tcounts.push_back(to_i64(total[stride * k]))
                       : tmeans.push_back(mean(&total[stride * k], q));
            if (q == 0) {
                g.datasets.push_back(ints("count", dims, counts));
                g.datasets.push_back(ints("total_count", {bins()}, tcounts));
            } else {
                const Quantity& qq = quantities[q - 1];
                g.datasets.push_back(reals(std::string("mean_") + qq.name, dims, means, qq.unit));
                g.datasets.push_back(
                    reals(std::string("total_mean_") + qq.name, {bins()}, tmeans, qq.unit));
            }
        }
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,bin,age_lo_s,age_hi_s,"
                          "count";
        for (const Quantity& q : quantities)
            out += std::string(",mean_") + q.name + "_" + unit_suffix(q.unit);
        out += "\n";
        auto rows = [&](const std::string& prefix, const Exact* a) {
            for (std::size_t k = 0; k < bins(); ++k) {
                const bool over = k == static_cast<std::size_t>(m_bins);
                out +=
                    prefix + "," + std::to_string(k) + "," +
                    fmt(static_cast<double>(k) * m_max / m_bins) + "," +
                    (over ? std::string("inf") : fmt(static_cast<double>(k + 1) * m_max / m_bins)) +
                    "," + std::to_string(to_i64(a[stride * k]));
                for (std::size_t q = 1; q <= n_quantities; ++q)
                    out += "," + fmt(mean(&a[stride * k], q));
                out += "\n";
            }
        };
        for (const Window& w : windows) rows(window_csv_prefix(w), w.acc[task].data());
        // the totals over all windows: window "all"
        if (!windows.empty()) {
            const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
            rows(totals_csv_prefix(windows), total.data());
        }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s;
        s.name = name();
        if (windows.empty()) return s;
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        std::int64_t n = 0;
        for (std::size_t k = 0; k < bins(); ++k) n += to_i64(total[stride * k]);
        s.scalars.emplace_back("biomass samples", std::to_string(n));
        // the youngest age bin whose mean conversion reaches 99 %
        for (int k = 0; k < m_bins; ++k) {
            const Exact* a = &total[stride * static_cast<std::size_t>(k)];
            if (to_i64(a[0]) > 0 && mean(a, 3) >= 0.99) {
                s.scalars.emplace_back("converted (99 %) at age (s)",
                                       fmt_short((k + 0.5) * m_max / m_bins));
                break;
            }
        }
        s.plot_x_label = "age (s)";
        s.plot_y_label = "conversion";
        for (int k = 0; k < m_bins; ++k) {
            const Exact* a = &total[stride * static_cast<std::size_t>(k)];
            if (to_i64(a[0]) == 0) continue;
            s.plot_x.push_back((k + 0.5) * m_max / m_bins);
            s.plot_y.push_back(mean(a, 3));
        }
        return s;
    }

private:
    static constexpr std::size_t stride = 1 + n_quantities;
    std::size_t bins() const { return static_cast<std::size_t>(m_bins) + 1; }
    /// Mean of quantity q (1-based in the accumulator) of one bin; NaN for an empty bin.
    static double mean(const Exact* a, std::size_t q) {
        const std::int64_t n = to_i64(a[0]);
        return n > 0 ? dequantize(a[q], quantities[q - 1].bits) / static_cast<double>(n) : nan;
    }
    static std::string unit_suffix(const char* unit) {
        const std::string u = unit;
        if (u == "-") return "1";
        if (u == "kg/s") return "kg_s";
        return u == "K" ? "k" : (u == "W" ? "w" : u);
    }
    int m_bins;
    double m_max;
};

// Accumulator of residence_time_distribution: per material slot (materials 0..M-1, then
// "other") the histogram [rtd_bins, then overflow ≥ rtd_max] and [Σ rt, Σ rt²]; per window.
class ResidenceTimeDistribution final : public WindowTask {
public:
    explicit ResidenceTimeDistribution(const AnalysisConfig& c)
        : m_materials(c.material_count)
        , m_bins(c.rtd_bins)
        , m_max(c.rtd_max_s) {}

    std::string name() const override { return "residence_time_distribution"; }
    KindId consumes() const override { return KindId::exit_event; }
    std::size_t accumulator_size() const override { return slots() * stride(); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto mat = b.column<std::int32_t>(exit_field::material);
        const auto time = b.column<double>(exit_field::time);
        const auto birth = b.column<double>(exit_field::birth_time);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::int32_t m = mat[i];
            const std::size_t s =
                m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : slots() - 1;
            const double rt = time[i] - birth[i];
            Exact* a = &acc[s * stride()];
            add_to_histogram(a, hist(), rt, m_max, m_bins);
        }
    }

    /// count, mean, variance (population) and pdf of one slot of an accumulator.
    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"rtd_max", m_max},
                       {"rtd_bins", std::int64_t{m_bins}},
                       {"columns", std::string("[w, m, k]: window w, material m < material_count "
                                               "then other, bin k on [0, rtd_max) then the "
                                               "overflow bin; total_*: over all windows")}},
                      {}};
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count;
        for (const Window& w : windows)
            for (std::size_t s = 0; s < slots(); ++s)
                for (std::size_t k = 0; k < hist(); ++k)
                    count.push_back(to_i64(w.acc[task][s * stride() + k]));
        g.datasets.push_back(ints("count", {windows.size(), slots(), hist()}, count));
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        std::vector<std::int64_t> tcount, tn;
        std::vector<double> pdf, mean, variance;
        const double width = m_max / m_bins;
        for (std::size_t s = 0; s < slots(); ++s) {
            const Exact* a = &total[s * stride()];
            const Moments mo = histogram_moments(a, hist());
            tn.push_back(mo.n);
            mean.push_back(mo.mean);
            variance.push_back(mo.variance);
            for (std::size_t k = 0; k < hist(); ++k) {
                tcount.push_back(to_i64(a[k]));
                if (k < static_cast<std::size_t>(m_bins))
                    pdf.push_back(mo.n > 0 ? static_cast<double>(to_i64(a[k])) /
                                                 (static_cast<double>(mo.n) * width)
                                           : nan);
            }
        }
        g.datasets.push_back(ints("total_count", {slots(), hist()}, tcount));
        g.datasets.push_back(
            reals("total_pdf", {slots(), static_cast<std::uint64_t>(m_bins)}, pdf, "1/s"));
        g.datasets.push_back(ints("total_exited", {slots()}, tn));
        g.datasets.push_back(reals("total_mean", {slots()}, mean, "s"));
        g.datasets.push_back(reals("total_variance", {slots()}, variance, "s^2"));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        // the distribution over all windows (per window: analysis.h5)
        std::string out = "material,bin,rt_lo_s,rt_hi_s,count,pdf_1_s,exited,mean_s,variance_s2\n";
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        const double width = m_max / m_bins;
        for (std::size_t s = 0; s < slots(); ++s) {
            const Exact* a = &total[s * stride()];
            const Moments mo = histogram_moments(a, hist());
            for (std::size_t k = 0; k < hist(); ++k) {
                const bool over = k == static_cast<std::size_t>(m_bins);
                const std::int64_t c = to_i64(a[k]);
                out += (s + 1 == slots() ? std::string("other") : std::to_string(s)) + "," +
                       std::to_string(k) + "," + fmt(static_cast<double>(k) * width) + "," +
                       (over ? std::string("inf") : fmt(static_cast<double>(k + 1) * width)) + "," +
                       std::to_string(c) + "," +
                       fmt(over || mo.n == 0
                               ? nan
                               : static_cast<double>(c) / (static_cast<double>(mo.n) * width)) +
                       "," + std::to_string(mo.n) + "," + fmt(mo.mean) + "," + fmt(mo.variance) +
                       "\n";
            }
        }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s;
        s.name = name();
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        for (std::size_t m = 0; m + 1 < slots(); ++m) {
            const Moments mo = histogram_moments(&total[m * stride()], hist());
            if (mo.n == 0) continue;
            s.scalars.emplace_back("RTD mean, material " + std::to_string(m) + " (s)",
                                   fmt_short(mo.mean));
            s.residence.push_back({static_cast<int>(m), mo.n, mo.mean});
        }
        return s;
    }

private:
    std::size_t slots() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t hist() const { return static_cast<std::size_t>(m_bins) + 1; }
    std::size_t stride() const { return hist() + 2; }
    int m_materials, m_bins;
    double m_max;
};

// Accumulator of material_height_profile: per material slot (0..M-1, then "other") and height
// bin [count, Σ π d³/6 (F = 96), Σ v_z (F = 64), Σ rate_primary, Σ rate_tar, Σ rate_char_gas
// (F = 96; 0 without chemistry), Σ f_d,z (the drag_force column's z component, F = 80; 0 without
// a gas)]; one set per window.
class MaterialHeightProfile final : public WindowTask {
public:
    explicit MaterialHeightProfile(const AnalysisConfig& c)
        : m_materials(c.material_count)
        , m_bins(c.height_bins)
        , m_z_min(c.z_min)
        , m_z_max(c.z_max)
        , m_area(c.cross_section_area) {}

    std::string name() const override { return "material_height_profile"; }
    KindId consumes() const override { return KindId::particle_sample; }
    std::size_t accumulator_size() const override { return cells() * stride; }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto mat = b.column<std::int32_t>(sample_field::material);
        const auto d = b.column<double>(sample_field::diameter);
        const auto x = b.column<double>(sample_field::x);
        const auto v = b.column<double>(sample_field::v);
        const char* rate_names[3] = {"rate_primary", "rate_tar", "rate_char_gas"};
        std::span<const double> rates[3];
        const bool reacting = b.kind().find("rate_tar") >= 0;
        if (reacting)
            for (int q = 0; q < 3; ++q) rates[q] = b.column<double>(rate_names[q]);
        // the drag the coupling applied in the sample's step (coupling::ParticleFields::drag)
        const bool drag = b.kind().find(drag_column) >= 0;
        const std::span<const double> f_d = drag ? b.column<double>(drag_column) : v;
        for (std::size_t i = 0; i < b.size(); ++i) {
            const int k = height_bin(x[3 * i + 2], m_z_min, m_z_max, m_bins);
            if (k < 0) continue;
            const std::int32_t m = mat[i];
            const std::size_t slot =
                m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : slots() - 1;
            Exact* a =
                &acc[(slot * static_cast<std::size_t>(m_bins) + static_cast<std::size_t>(k)) *
                     stride];
            a[0] += 1;
            a[1] += quantize(std::numbers::pi / 6.0 * d[i] * d[i] * d[i], volume_bits);
            a[2] += quantize(v[3 * i + 2], velocity_bits);
            if (reacting)
                for (int q = 0; q < 3; ++q) a[3 + q] += quantize(rates[q][i], rate_bits);
            if (drag) a[6] += quantize(f_d[3 * i + 2], drag_bits);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"z_min", m_z_min},
                       {"z_max", m_z_max},
                       {"cross_section_area", m_area},
                       {"material_count", std::int64_t{m_materials}},
                       {"columns", std::string("[w, m, k]: window, material m < material_count "
                                               "then other, height bin k; total_*: over all "
                                               "windows")}},
                      {}};
        add_window_datasets(g, windows);
        std::vector<double> z;
        for (int k = 0; k < m_bins; ++k) z.push_back(m_z_min + (k + 0.5) * dz());
        g.datasets.push_back(reals("z_center", {static_cast<std::uint64_t>(m_bins)}, z, "m"));
        const auto [total, total_samples] = sum_windows(windows, task, accumulator_size());
        auto add = [&](const std::string& prefix, std::vector<std::uint64_t> dims,
                       const std::vector<std::span<const Exact>>& accs,
                       const std::vector<std::size_t>& samples) {
            std::vector<std::int64_t> count;
            std::vector<double> frac, vz, r[3], fz;
            for (std::size_t w = 0; w < accs.size(); ++w)
                for (std::size_t c = 0; c < cells(); ++c) {
                    const Exact* a = &accs[w][c * stride];
                    const std::int64_t n = to_i64(a[0]);
                    // per sample step and unit volume of the bin
                    const double per = samples[w] > 0
                                           ? 1.0 / (static_cast<double>(samples[w]) * m_area * dz())
                                           : nan;
                    count.push_back(n);
                    frac.push_back(dequantize(a[1], volume_bits) * per);
                    vz.push_back(n > 0 ? dequantize(a[2], velocity_bits) / static_cast<double>(n)
                                       : nan);
                    for (int q = 0; q < 3; ++q)
                        r[q].push_back(dequantize(a[3 + q], rate_bits) * per);
                    fz.push_back(n > 0 ? dequantize(a[6], drag_bits) / static_cast<double>(n)
                                       : nan);
                }
            g.datasets.push_back(ints(prefix + "count", dims, count));
            g.datasets.push_back(reals(prefix + "solid_fraction", dims, frac));
            g.datasets.push_back(reals(prefix + "mean_vz", dims, vz, "m/s"));
            g.datasets.push_back(reals(prefix + "rate_primary", dims, r[0], "kg/m^3/s"));
            g.datasets.push_back(reals(prefix + "rate_tar", dims, r[1], "kg/m^3/s"));
            g.datasets.push_back(reals(prefix + "rate_char_gas", dims, r[2], "kg/m^3/s"));
            g.datasets.push_back(reals(prefix + "mean_drag_z", dims, fz, "N"));
        };
        std::vector<std::span<const Exact>> accs;
        std::vector<std::size_t> samples;
        for (const Window& w : windows) {
            accs.emplace_back(w.acc[task]);
            samples.push_back(w.samples.size());
        }
        const auto nb = static_cast<std::uint64_t>(m_bins);
        add("", {windows.size(), slots(), nb}, accs, samples);
        add("total_", {slots(), nb}, {std::span<const Exact>(total)}, {total_samples});
        return g;
    }

    /// The profiles over all windows (per window: analysis.h5).
    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "material,bin,z_center_m,count,solid_fraction_1,mean_vz_m_s,"
                          "rate_primary_kg_m3_s,rate_tar_kg_m3_s,rate_char_gas_kg_m3_s,"
                          "mean_drag_z_n\n";
        const auto [total, n_samples] = sum_windows(windows, task, accumulator_size());
        const double per =
            n_samples > 0 ? 1.0 / (static_cast<double>(n_samples) * m_area * dz()) : nan;
        for (std::size_t m = 0; m < slots(); ++m)
            for (int k = 0; k < m_bins; ++k) {
                const Exact* a =
                    &total[(m * static_cast<std::size_t>(m_bins) + static_cast<std::size_t>(k)) *
                           stride];
                const std::int64_t n = to_i64(a[0]);
                out += (m + 1 == slots() ? std::string("other") : std::to_string(m)) + "," +
                       std::to_string(k) + "," + fmt(m_z_min + (k + 0.5) * dz()) + "," +
                       std::to_string(n) + "," + fmt(dequantize(a[1], volume_bits) * per) + "," +
                       fmt(n > 0 ? dequantize(a[2], velocity_bits) / static_cast<double>(n) : nan);
                for (int q = 0; q < 3; ++q) out += "," + fmt(dequantize(a[3 + q], rate_bits) * per);
                out += "," +
                       fmt(n > 0 ? dequantize(a[6], drag_bits) / static_cast<double>(n) : nan) +
                       "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window>, std::size_t) const override {
        TaskSummary s;
        s.name = name();
        return s;
    }

private:
    static constexpr std::size_t stride = 7;
    // drag F = 80: resolution 2^-80 N (8.3e-25; a 0.1 mm grain's weight is 1e-8 N), one sample
    // |f_d,z| < 2^46 N, a sum < 2^47 N
    static constexpr int volume_bits = 96, velocity_bits = 64, rate_bits = 96, drag_bits = 80;
    static constexpr const char* drag_column = "drag_force";
    std::size_t slots() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t cells() const { return slots() * static_cast<std::size_t>(m_bins); }
    double dz() const { return (m_z_max - m_z_min) / m_bins; }
    int m_materials, m_bins;
    double m_z_min, m_z_max, m_area;
};

} // namespace

std::unique_ptr<WindowTask> make_material_height_profile(const AnalysisConfig& c) {
    return std::make_unique<MaterialHeightProfile>(c);
}

std::unique_ptr<WindowTask> make_residence_profile(const AnalysisConfig& c) {
    return std::make_unique<ResidenceProfile>(c);
}

std::unique_ptr<WindowTask> make_residence_time_distribution(const AnalysisConfig& c) {
    return std::make_unique<ResidenceTimeDistribution>(c);
}

std::vector<std::string> residence_profile_columns() {
    return {"birth_time",    "initial_wood_mass", "initial_diameter", "cellulose_mass",
            "active_mass",   "temperature",       "rate_primary",     "rate_tar",
            "rate_char_gas", "reaction_heat",     "heat_convection",  "heat_contact",
            "heat_pfp"};
}

} // namespace pyrobed::insitu
