#pragma once
// Shared helpers of the windowed tasks' output (window_tasks.cpp, gas_tasks.cpp): number
// formatting, dataset constructors and the per-window bookkeeping columns.
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "insitu/result_file.hpp"
#include "insitu/window.hpp"

namespace pyrobed::insitu::task_output {

inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// The bin of height z among `bins` equal bins of [z_min, z_max), or -1 outside (the profiles
/// against height).
inline int height_bin(double z, double z_min, double z_max, int bins) {
    if (!(z >= z_min && z < z_max)) return -1;
    const int b = static_cast<int>((z - z_min) / (z_max - z_min) * bins);
    return b < bins - 1 ? b : bins - 1;
}

inline std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
}

inline std::string fmt_short(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.6g", v);
    return buf;
}

inline std::int64_t to_i64(Exact v) {
    PYROBED_VERIFY(v >= std::numeric_limits<std::int64_t>::min() &&
                       v <= std::numeric_limits<std::int64_t>::max(),
                   "count exceeds int64");
    return static_cast<std::int64_t>(v);
}

inline Dataset ints(std::string name, std::vector<std::uint64_t> dims, std::vector<std::int64_t> v,
                    std::string unit = "") {
    return {std::move(name), std::move(dims), std::move(v), std::move(unit)};
}

inline Dataset reals(std::string name, std::vector<std::uint64_t> dims, std::vector<double> v,
                     std::string unit = "") {
    return {std::move(name), std::move(dims), std::move(v), std::move(unit)};
}

/// window, step_begin, step_end, n_samples, complete: one value per window.
inline void add_window_datasets(ResultGroup& g, std::span<const Window> windows) {
    std::vector<std::int64_t> index, begin, end, n, complete;
    for (const Window& w : windows) {
        index.push_back(w.index);
        begin.push_back(w.step_begin);
        end.push_back(w.step_end);
        n.push_back(static_cast<std::int64_t>(w.samples.size()));
        complete.push_back(w.complete ? 1 : 0);
    }
    const std::vector<std::uint64_t> dims{windows.size()};
    g.datasets.push_back(ints("window", dims, index));
    g.datasets.push_back(ints("step_begin", dims, begin));
    g.datasets.push_back(ints("step_end", dims, end));
    g.datasets.push_back(ints("n_samples", dims, n));
    g.datasets.push_back(ints("complete", dims, complete));
}

/// step, time (s) and window of every complete sample step of the windows, [n_samples]; returns
/// n_samples. Per-sample tasks add their columns in the same order (windows, then steps).
inline std::uint64_t add_sample_datasets(ResultGroup& g, std::span<const Window> windows) {
    std::vector<std::int64_t> step, window;
    std::vector<double> time;
    for (const Window& w : windows)
        for (const auto& [s, t] : w.samples) {
            step.push_back(s);
            time.push_back(t);
            window.push_back(w.index);
        }
    const std::uint64_t n = step.size();
    g.datasets.push_back(ints("step", {n}, step));
    g.datasets.push_back(reals("time", {n}, time, "s"));
    g.datasets.push_back(ints("window", {n}, window));
    return n;
}

/// The element-wise sum of a task's accumulators over the windows (exact: integer addition),
/// and the windows' sample steps in all.
struct WindowTotal {
    std::vector<Exact> acc;
    std::size_t samples = 0;
};
inline WindowTotal sum_windows(std::span<const Window> windows, std::size_t task,
                               std::size_t size) {
    WindowTotal t{std::vector<Exact>(size, 0), 0};
    for (const Window& w : windows) {
        for (std::size_t i = 0; i < size; ++i) t.acc[i] += w.acc[task][i];
        t.samples += w.samples.size();
    }
    return t;
}

inline std::string window_csv_prefix(const Window& w) {
    return std::to_string(w.index) + "," + std::to_string(w.step_begin) + "," +
           std::to_string(w.step_end) + "," + std::to_string(w.samples.size()) + "," +
           (w.complete ? "1" : "0");
}

/// Bin of x on [0, max) with `bins` bins; x >= max (and x < 0 or NaN, which an age or a
/// residence time never is) go to the overflow bin `bins`.
inline std::size_t value_bin(double x, double max, int bins) {
    if (!(x >= 0.0) || !(x < max)) return static_cast<std::size_t>(bins);
    const auto k = static_cast<int>(x / max * bins);
    return static_cast<std::size_t>(k < bins ? k : bins - 1);
}

/// Fixed-point bits of residence-time sums: resolution 5.4e-20 s; rt² (s²) the same.
inline constexpr int residence_bits = 64;

/// Count, mean and population variance of a residence-time histogram laid out as the
/// residence tasks keep it: [count per bin (`hist` entries: bins, then overflow), Σ t, Σ t²]
/// (sums with residence_bits); NaN mean and variance when empty.
struct Moments {
    std::int64_t n = 0;
    double mean = nan, variance = nan;
};
/// Adds residence time t to such a histogram (bins on [0, max), then overflow).
inline void add_to_histogram(Exact* a, std::size_t hist, double t, double max, int bins) {
    a[value_bin(t, max, bins)] += 1;
    a[hist] += quantize(t, residence_bits);
    a[hist + 1] += quantize(t * t, residence_bits);
}
inline Moments histogram_moments(const Exact* a, std::size_t hist) {
    Moments r;
    for (std::size_t k = 0; k < hist; ++k) r.n += to_i64(a[k]);
    if (r.n == 0) return r;
    const auto n = static_cast<double>(r.n);
    r.mean = dequantize(a[hist], residence_bits) / n;
    r.variance = dequantize(a[hist + 1], residence_bits) / n - r.mean * r.mean;
    return r;
}

/// The CSV prefix of the totals row over all (non-empty) windows: window "all", the steps from
/// the first window's start to the last one's end, the samples, complete when every window is.
inline std::string totals_csv_prefix(std::span<const Window> windows) {
    std::size_t samples = 0;
    bool complete = true;
    for (const Window& w : windows) samples += w.samples.size(), complete &= w.complete;
    return "all," + std::to_string(windows.front().step_begin) + "," +
           std::to_string(windows.back().step_end) + "," + std::to_string(samples) + "," +
           (complete ? "1" : "0");
}

} // namespace pyrobed::insitu::task_output
