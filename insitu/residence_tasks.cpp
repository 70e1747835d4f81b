#include "insitu/residence_tasks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/error.hpp"
#include "insitu/task_output.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

/// Bin of x among `bins` equal bins of [lo, hi); outside: the nearest edge bin (a particle that
/// leaves through an open x face has its centre just past it).
std::size_t x_bin(double x, double lo, double hi, int bins) {
    const double u = (x - lo) / (hi - lo) * bins;
    if (!(u >= 0.0)) return 0;
    const auto k = u < bins ? static_cast<int>(u) : bins - 1;
    return static_cast<std::size_t>(k);
}

std::string material_label(std::size_t slot, std::size_t slots) {
    return slot + 1 == slots ? std::string("other") : std::to_string(slot);
}

// ------------------------------------------------------------------ dense_bed_residence

// Accumulator: per material slot (materials 0..M-1, then "other") [histogram: rtd_bins, then
// overflow >= rtd_max] [Σ t_d, Σ t_d²] [exited without crossing]; t_d = dense_bed_exit_time -
// birth_time; one set per window. Two tasks share it:
// - dense_bed_residence counts each particle at its exit event (the window of the exit);
// - dense_bed_escapes counts each particle at the first particle sample at or after its
//   crossing: the sample at time t_s counts the crossings in (t_s - Δ, t_s], Δ = sample_every
//   dt (a crossing time is the end time of a step, so half a step of margin on both ends makes
//   the test immune to the round-off of the accumulated times); its last cell stays zero.
class DenseBedResidence final : public WindowTask {
public:
    DenseBedResidence(const AnalysisConfig& c, bool at_samples)
        : m_materials(c.material_count)
        , m_bins(c.rtd_bins)
        , m_max(c.rtd_max_s)
        , m_height(c.dense_bed_height_m.value_or(nan))
        , m_at_samples(at_samples)
        , m_dt(c.dt_s)
        , m_interval(static_cast<double>(c.sample_every) * c.dt_s) {}

    std::string name() const override {
        return m_at_samples ? "dense_bed_escapes" : "dense_bed_residence";
    }
    KindId consumes() const override {
        return m_at_samples ? KindId::particle_sample : KindId::exit_event;
    }
    std::size_t accumulator_size() const override { return slots() * stride(); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto mat =
            b.column<std::int32_t>(m_at_samples ? sample_field::material : exit_field::material);
        const auto birth = m_at_samples ? b.column<double>("birth_time")
                                        : b.column<double>(exit_field::birth_time);
        const auto left = b.column<double>(dense_bed_exit_column);
        // dense_bed_escapes: the crossings since the previous sample step
        const double since = b.time() - m_interval + 0.5 * m_dt, until = b.time() + 0.5 * m_dt;
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::int32_t m = mat[i];
            const std::size_t s =
                m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : slots() - 1;
            Exact* a = &acc[s * stride()];
            if (m_at_samples) {
                if (!(left[i] >= 0.0 && left[i] > since && left[i] <= until)) continue;
            } else if (!(left[i] >= 0.0)) { // -1: never rose above the height
                a[hist() + 2] += 1;
                continue;
            }
            const double t = left[i] - birth[i];
            add_to_histogram(a, hist(), t, m_max, m_bins);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"dense_bed_height", m_height},
                       {"rtd_max", m_max},
                       {"rtd_bins", std::int64_t{m_bins}},
                       {"counted", std::string(m_at_samples ? "at the first particle sample at "
                                                              "or after the crossing"
                                                            : "at the exit event")},
                       {"columns", std::string("[w, m, k]: window w, material m < material_count "
                                               "then other, bin k of dense_bed_exit_time - "
                                               "birth_time on [0, rtd_max) then the overflow "
                                               "bin; total_*: over all windows")}},
                      {}};
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count, crossed, never;
        std::vector<double> mean;
        for (const Window& w : windows)
            for (std::size_t s = 0; s < slots(); ++s) {
                const Exact* a = &w.acc[task][s * stride()];
                for (std::size_t k = 0; k < hist(); ++k) count.push_back(to_i64(a[k]));
                const Moments mo = histogram_moments(a, hist());
                crossed.push_back(mo.n);
                mean.push_back(mo.mean);
                never.push_back(to_i64(a[hist() + 2]));
            }
        const std::vector<std::uint64_t> ws{windows.size(), slots()};
        g.datasets.push_back(ints("count", {windows.size(), slots(), hist()}, count));
        g.datasets.push_back(ints("crossed", ws, crossed));
        if (!m_at_samples) g.datasets.push_back(ints("never_crossed", ws, never));
        g.datasets.push_back(reals("mean", ws, mean, "s"));
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        std::vector<std::int64_t> tcount, tcrossed, tnever;
        std::vector<double> pdf, tmean, tvar;
        const double width = m_max / m_bins;
        for (std::size_t s = 0; s < slots(); ++s) {
            const Exact* a = &total[s * stride()];
            const Moments mo = histogram_moments(a, hist());
            tcrossed.push_back(mo.n);
            tnever.push_back(to_i64(a[hist() + 2]));
            tmean.push_back(mo.mean);
            tvar.push_back(mo.variance);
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
        g.datasets.push_back(ints("total_crossed", {slots()}, tcrossed));
        if (!m_at_samples) g.datasets.push_back(ints("total_never_crossed", {slots()}, tnever));
        g.datasets.push_back(reals("total_mean", {slots()}, tmean, "s"));
        g.datasets.push_back(reals("total_variance", {slots()}, tvar, "s^2"));
        return g;
    }

    /// Per window and over all windows ("all"): per material the crossed count, the exited
    /// ones that never crossed, mean and variance (the histogram: analysis.h5).
    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = std::string("window,step_begin,step_end,n_samples,complete,material,"
                                      "crossed,") +
                          (m_at_samples ? "" : "never_crossed,") + "mean_s,variance_s2\n";
        auto rows = [&](const std::string& prefix, const Exact* acc) {
            for (std::size_t s = 0; s < slots(); ++s) {
                const Exact* a = &acc[s * stride()];
                const Moments mo = histogram_moments(a, hist());
                out += prefix + "," + material_label(s, slots()) + "," + std::to_string(mo.n) +
                       "," + (m_at_samples ? "" : std::to_string(to_i64(a[hist() + 2])) + ",") +
                       fmt(mo.mean) + "," + fmt(mo.variance) + "\n";
            }
        };
        for (const Window& w : windows) rows(window_csv_prefix(w), w.acc[task].data());
        if (!windows.empty()) {
            const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
            rows(totals_csv_prefix(windows), total.data());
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
            s.scalars.emplace_back(std::string(m_at_samples ? "dense-bed escapes"
                                                            : "dense-bed "
                                                              "residence") +
                                       " mean, material " + std::to_string(m) + " (s)",
                                   fmt_short(mo.mean));
        }
        return s;
    }

private:
    std::size_t slots() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t hist() const { return static_cast<std::size_t>(m_bins) + 1; }
    std::size_t stride() const { return hist() + 3; }
    int m_materials, m_bins;
    double m_max, m_height;
    bool m_at_samples;
    double m_dt, m_interval;
};

// ------------------------------------------------------------------ exit_position_residence

// Accumulator: per material slot, two blocks (0: against the exit x, 1: against the feed x) of
// position_bins x bins, each [histogram: position_rt_bins, then overflow >= rtd_max] [Σ rt,
// Σ rt²]; then one cell: exited particles without a feed position (feed_x NaN: particles
// of a checkpoint that predates the field). rt = time - birth_time at exit; one set per window.
class ExitPositionResidence final : public WindowTask {
public:
    explicit ExitPositionResidence(const AnalysisConfig& c)
        : m_materials(c.material_count)
        , m_xbins(c.position_bins)
        , m_tbins(c.position_rt_bins)
        , m_max(c.rtd_max_s)
        , m_xlo(c.x_min)
        , m_xhi(c.x_max)
        , m_feed_axis(c.feed_axis)
        , m_flo(c.feed_min)
        , m_fhi(c.feed_max) {}

    std::string name() const override { return "exit_position_residence"; }
    KindId consumes() const override { return KindId::exit_event; }
    std::size_t accumulator_size() const override { return slots() * slot_size(); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto mat = b.column<std::int32_t>(exit_field::material);
        const auto time = b.column<double>(exit_field::time);
        const auto birth = b.column<double>(exit_field::birth_time);
        const auto x = b.column<double>(exit_field::x);
        const auto feed = b.column<double>(feed_column(m_feed_axis));
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::int32_t m = mat[i];
            const std::size_t s =
                m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : slots() - 1;
            Exact* a = &acc[s * slot_size()];
            const double rt = time[i] - birth[i];
            const Exact q = quantize(rt, residence_bits), q2 = quantize(rt * rt, residence_bits);
            auto add = [&](int block, double position) {
                Exact* c = cell(a, block,
                                block == 0 ? x_bin(position, m_xlo, m_xhi, m_xbins)
                                           : x_bin(position, m_flo, m_fhi, m_xbins));
                c[value_bin(rt, m_max, m_tbins)] += 1;
                c[hist() + 0] += q;
                c[hist() + 1] += q2;
            };
            add(0, x[3 * i]);
            if (std::isnan(feed[i]))
                a[2 * block_size()] += 1;
            else
                add(1, feed[i]);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{
            name(),
            {{"material_count", std::int64_t{m_materials}},
             {"position_bins", std::int64_t{m_xbins}},
             {"position_rt_bins", std::int64_t{m_tbins}},
             {"x_min", m_xlo},
             {"x_max", m_xhi},
             {"feed_axis", std::string(1, "xyz"[m_feed_axis])},
             {"feed_min", m_flo},
             {"feed_max", m_fhi},
             {"rtd_max", m_max},
             {"columns", std::string("exit_* against the x of the centre at exit, feed_* "
                                     "against its feed_axis coordinate at insertion; [w, m, "
                                     "i(, k)]: window w, material m < material_count then "
                                     "other, position bin i on [x_min, x_max) (feed: "
                                     "[feed_min, feed_max); outside: the edge bins), "
                                     "residence bin "
                                     "k on [0, rtd_max) then the overflow bin; total_*: over "
                                     "all windows")}},
            {}};
        add_window_datasets(g, windows);
        std::vector<double> xc, tc;
        for (int i = 0; i < m_xbins; ++i)
            xc.push_back(m_xlo + (i + 0.5) * (m_xhi - m_xlo) / m_xbins);
        for (int k = 0; k < m_tbins; ++k) tc.push_back((k + 0.5) * m_max / m_tbins);
        g.datasets.push_back(reals("x_center", {xc.size()}, xc, "m"));
        std::vector<double> fc;
        for (int i = 0; i < m_xbins; ++i)
            fc.push_back(m_flo + (i + 0.5) * (m_fhi - m_flo) / m_xbins);
        g.datasets.push_back(reals("feed_center", {fc.size()}, fc, "m"));
        g.datasets.push_back(reals("rt_center", {tc.size()}, tc, "s"));
        const auto nx = static_cast<std::uint64_t>(m_xbins);
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        for (int block = 0; block < 2; ++block) {
            const std::string p = block == 0 ? "exit_" : "feed_";
            std::vector<std::int64_t> count, hist_w;
            std::vector<double> mean;
            for (const Window& w : windows)
                for (std::size_t s = 0; s < slots(); ++s)
                    for (std::size_t i = 0; i < nx; ++i) {
                        const Exact* c = cell(&w.acc[task][s * slot_size()], block, i);
                        const Moments mo = histogram_moments(c, hist());
                        count.push_back(mo.n);
                        mean.push_back(mo.mean);
                        for (std::size_t k = 0; k < hist(); ++k) hist_w.push_back(to_i64(c[k]));
                    }
            g.datasets.push_back(ints(p + "count", {windows.size(), slots(), nx}, count));
            g.datasets.push_back(reals(p + "mean", {windows.size(), slots(), nx}, mean, "s"));
            g.datasets.push_back(
                ints(p + "histogram", {windows.size(), slots(), nx, hist()}, hist_w));
            std::vector<std::int64_t> tcount, thist;
            std::vector<double> tmean, tvar;
            for (std::size_t s = 0; s < slots(); ++s)
                for (std::size_t i = 0; i < nx; ++i) {
                    const Exact* c = cell(&total[s * slot_size()], block, i);
                    const Moments mo = histogram_moments(c, hist());
                    tcount.push_back(mo.n);
                    tmean.push_back(mo.mean);
                    tvar.push_back(mo.variance);
                    for (std::size_t k = 0; k < hist(); ++k) thist.push_back(to_i64(c[k]));
                }
            g.datasets.push_back(ints("total_" + p + "count", {slots(), nx}, tcount));
            g.datasets.push_back(reals("total_" + p + "mean", {slots(), nx}, tmean, "s"));
            g.datasets.push_back(reals("total_" + p + "variance", {slots(), nx}, tvar, "s^2"));
            g.datasets.push_back(ints("total_" + p + "histogram", {slots(), nx, hist()}, thist));
        }
        std::vector<std::int64_t> unfed;
        for (std::size_t s = 0; s < slots(); ++s)
            unfed.push_back(to_i64(total[s * slot_size() + 2 * block_size()]));
        g.datasets.push_back(ints("total_no_feed_position", {slots()}, unfed));
        return g;
    }

    /// The totals over all windows, one row per material, position (exit, feed) and x bin:
    /// count, mean, variance, then the residence histogram n_rt_0 .. n_rt_{K-1}, n_rt_over.
    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "material,position,bin,lo_m,hi_m,count,mean_s,variance_s2";
        for (int k = 0; k < m_tbins; ++k) out += ",n_rt_" + std::to_string(k);
        out += ",n_rt_over\n";
        const std::vector<Exact> total = sum_windows(windows, task, accumulator_size()).acc;
        const std::string feed = std::string("feed_") + "xyz"[m_feed_axis];
        for (std::size_t s = 0; s < slots(); ++s)
            for (int block = 0; block < 2; ++block)
                for (std::size_t i = 0; i < static_cast<std::size_t>(m_xbins); ++i) {
                    const Exact* c = cell(&total[s * slot_size()], block, i);
                    const Moments mo = histogram_moments(c, hist());
                    const double lo = block == 0 ? m_xlo : m_flo, hi = block == 0 ? m_xhi : m_fhi;
                    const double d = (hi - lo) / m_xbins;
                    out += material_label(s, slots()) + "," + (block == 0 ? "exit_x" : feed) + "," +
                           std::to_string(i) + "," + fmt(lo + static_cast<double>(i) * d) + "," +
                           fmt(lo + static_cast<double>(i + 1) * d) + "," + std::to_string(mo.n) +
                           "," + fmt(mo.mean) + "," + fmt(mo.variance);
                    for (std::size_t k = 0; k < hist(); ++k)
                        out += "," + std::to_string(to_i64(c[k]));
                    out += "\n";
                }
        return out;
    }

    TaskSummary summary(std::span<const Window>, std::size_t) const override {
        TaskSummary s;
        s.name = name();
        return s;
    }

private:
    std::size_t slots() const { return static_cast<std::size_t>(m_materials) + 1; }
    std::size_t hist() const { return static_cast<std::size_t>(m_tbins) + 1; }
    std::size_t stride() const { return hist() + 2; }
    std::size_t block_size() const { return static_cast<std::size_t>(m_xbins) * stride(); }
    std::size_t slot_size() const { return 2 * block_size() + 1; }
    Exact* cell(Exact* slot, int block, std::size_t i) const {
        return slot + static_cast<std::size_t>(block) * block_size() + i * stride();
    }
    const Exact* cell(const Exact* slot, int block, std::size_t i) const {
        return slot + static_cast<std::size_t>(block) * block_size() + i * stride();
    }
    int m_materials, m_xbins, m_tbins;
    double m_max, m_xlo, m_xhi;
    int m_feed_axis;
    double m_flo, m_fhi;
};

bool has_task(const AnalysisConfig& c, const char* t) {
    return std::find(c.tasks.begin(), c.tasks.end(), t) != c.tasks.end();
}

bool exit_has(const char* column) {
    return exit_kind_enabled() && record_kind(KindId::exit_event).find(column) >= 0;
}

bool sample_has(const char* column) {
    return record_kind(KindId::particle_sample).find(column) >= 0 &&
           record_kind(KindId::particle_sample).find("birth_time") >= 0;
}

} // namespace

std::unique_ptr<WindowTask> make_dense_bed_residence(const AnalysisConfig& c) {
    return std::make_unique<DenseBedResidence>(c, false);
}

std::unique_ptr<WindowTask> make_dense_bed_escapes(const AnalysisConfig& c) {
    return std::make_unique<DenseBedResidence>(c, true);
}

std::unique_ptr<WindowTask> make_exit_position_residence(const AnalysisConfig& c) {
    return std::make_unique<ExitPositionResidence>(c);
}

std::vector<std::string> residence_default_tasks(const AnalysisConfig& c) {
    std::vector<std::string> t;
    if (c.dense_bed_height_m && exit_has(dense_bed_exit_column)) {
        t.emplace_back("dense_bed_residence");
        if (c.dt_s > 0 && sample_has(dense_bed_exit_column)) t.emplace_back("dense_bed_escapes");
    }
    if (c.feed_axis >= 0 && c.feed_axis < 3 && exit_has(feed_column(c.feed_axis)))
        t.emplace_back("exit_position_residence");
    return t;
}

void validate_residence_keys(const AnalysisConfig& c) {
    auto bad = [](const std::string& key, const std::string& value, const std::string& why) {
        throw InputError("analysis." + key + " = " + value + ": " + why);
    };
    auto num = [](double v) {
        std::ostringstream os;
        os.precision(17);
        os << v;
        return os.str();
    };
    if (c.dense_bed_height_m &&
        !(*c.dense_bed_height_m > 0.0 && std::isfinite(*c.dense_bed_height_m)))
        bad("dense_bed_height_m", num(*c.dense_bed_height_m), "allowed (0, inf) m");
    if (has_task(c, "dense_bed_residence")) {
        if (!c.dense_bed_height_m)
            throw InputError("analysis.tasks = \"dense_bed_residence\": needs "
                             "analysis.dense_bed_height_m (m, allowed (0, inf)), the height of "
                             "the dense bed's surface, which the case does not set");
        if (!exit_has(dense_bed_exit_column))
            bad("tasks", "\"dense_bed_residence\"",
                "needs the exit events' column dense_bed_exit_time, which this scene does not "
                "have (a scene with [[feeders]] or removal, and analysis.dense_bed_height_m)");
    }
    if (has_task(c, "dense_bed_escapes")) {
        if (!c.dense_bed_height_m)
            throw InputError("analysis.tasks = \"dense_bed_escapes\": needs "
                             "analysis.dense_bed_height_m (m, allowed (0, inf)), the height of "
                             "the dense bed's surface, which the case does not set");
        if (!sample_has(dense_bed_exit_column))
            bad("tasks", "\"dense_bed_escapes\"",
                "needs the particle records' columns birth_time and dense_bed_exit_time, which "
                "this scene does not have (a scene with [[feeders]] or removal, and "
                "analysis.dense_bed_height_m)");
        if (!(c.dt_s > 0.0 && std::isfinite(c.dt_s)))
            bad("dt_s", num(c.dt_s),
                "dense_bed_escapes needs the DEM time step (the run service sets it), allowed "
                "(0, inf) s");
    }
    if (has_task(c, "exit_position_residence")) {
        if (!(c.feed_axis >= 0 && c.feed_axis < 3))
            bad("feed_axis", std::to_string(c.feed_axis), "allowed 0, 1, 2 (x, y, z)");
        if (!exit_has(feed_column(c.feed_axis)))
            bad("tasks", "\"exit_position_residence\"",
                std::string("needs the exit events' column ") + feed_column(c.feed_axis) +
                    ", which this scene does not have (a scene with [[feeders]] or removal)");
        if (!(c.feed_max > c.feed_min) || !std::isfinite(c.feed_max - c.feed_min))
            bad("feed_max", num(c.feed_max),
                "must be finite and above feed_min = " + num(c.feed_min));
        if (!(c.position_bins >= 1 && c.position_bins <= 100000))
            bad("position_bins", std::to_string(c.position_bins), "allowed [1, 100000]");
        if (!(c.position_rt_bins >= 1 && c.position_rt_bins <= 100000))
            bad("position_rt_bins", std::to_string(c.position_rt_bins), "allowed [1, 100000]");
        if (!(c.x_max > c.x_min) || !std::isfinite(c.x_max - c.x_min))
            bad("x_max", num(c.x_max), "must be finite and above x_min = " + num(c.x_min));
    }
}

std::string residence_fingerprint(const AnalysisConfig& c) {
    std::ostringstream os;
    os.precision(17);
    const bool escapes = has_task(c, "dense_bed_escapes");
    const bool dense = has_task(c, "dense_bed_residence") || escapes;
    const bool position = has_task(c, "exit_position_residence");
    if (dense) os << " dense_bed_height_m=" << c.dense_bed_height_m.value_or(0.0);
    if (escapes) os << " dt_s=" << c.dt_s;
    if (dense || position) os << " rtd_bins=" << c.rtd_bins << " rtd_max_s=" << c.rtd_max_s;
    if (position)
        os << " position_bins=" << c.position_bins << " position_rt_bins=" << c.position_rt_bins
           << " x_min=" << c.x_min << " x_max=" << c.x_max << " feed_axis=" << c.feed_axis
           << " feed_min=" << c.feed_min << " feed_max=" << c.feed_max;
    return os.str();
}

} // namespace pyrobed::insitu
