#include "insitu/gas_tasks.hpp"

#include <array>

#include <cmath>

#include "insitu/task_output.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

/// The gas grid of the configuration: cell index arithmetic and cell centres.
struct Grid {
    explicit Grid(const AnalysisConfig& c)
        : n{c.gas.cells[0], c.gas.cells[1], c.gas.cells[2]} {
        for (std::size_t a = 0; a < 3; ++a) {
            lo[a] = c.gas.lo[a];
            h[a] = (c.gas.hi[a] - c.gas.lo[a]) / n[a];
        }
    }
    std::int64_t layer_size() const { return static_cast<std::int64_t>(n[0]) * n[1]; }
    std::int64_t cells() const { return layer_size() * n[2]; }
    /// The z layer of a global cell index (the index is i + nx (j + ny k)).
    int layer(std::int64_t cell) const { return static_cast<int>(cell / layer_size()); }
    double centre(std::size_t a, int i) const { return lo[a] + (i + 0.5) * h[a]; }
    std::vector<double> centres(std::size_t a) const {
        std::vector<double> c;
        for (int i = 0; i < n[a]; ++i) c.push_back(centre(a, i));
        return c;
    }
    /// The global index of cell (i, j, k) and the cell count along axis a (as HDF5 dims).
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i + n[0] * (j + static_cast<std::int64_t>(n[1]) * k));
    }
    std::uint64_t dim(std::size_t a) const { return static_cast<std::uint64_t>(n[a]); }
    void check(std::int64_t cell) const {
        PYROBED_VERIFY(cell >= 0 && cell < cells(), "gas_sample cell index "
                                                        << cell << " outside the grid of "
                                                        << cells() << " cells");
    }

    std::array<int, 3> n;
    std::array<double, 3> lo{}, h{};
};

/// Index of a sample step's slot inside its window.
std::size_t slot_of(const Window& w, std::int64_t step, std::int64_t sample_every) {
    return static_cast<std::size_t>((step - w.step_begin) / sample_every);
}

// (d) Bed pressure drop: per sample slot Σp over the bottom and the top cell layers.
class BedPressureDrop final : public WindowTask {
public:
    explicit BedPressureDrop(const AnalysisConfig& c)
        : m_grid(c)
        , m_slots(c.window_steps / c.sample_every)
        , m_sample_every(c.sample_every) {}

    std::string name() const override { return "bed_pressure_drop"; }
    KindId consumes() const override { return KindId::gas_sample; }
    std::size_t accumulator_size() const override { return static_cast<std::size_t>(m_slots) * 2; }

    void accumulate(const RecordBatch& b, std::int64_t slot, std::span<Exact> acc) const override {
        auto cell = b.column<std::int64_t>(gas_sample_field::cell);
        auto p = b.column<double>(gas_sample_field::p);
        const int top = m_grid.n[2] - 1;
        for (std::size_t r = 0; r < b.size(); ++r) {
            m_grid.check(cell[r]);
            const int k = m_grid.layer(cell[r]);
            if (k == 0) acc[static_cast<std::size_t>(slot) * 2] += quantize(p[r], pressure_bits);
            if (k == top)
                acc[static_cast<std::size_t>(slot) * 2 + 1] += quantize(p[r], pressure_bits);
        }
    }

    struct Row {
        double bottom, top, drop;
    };
    Row row(const Window& w, std::size_t task, std::int64_t step) const {
        const std::size_t s = slot_of(w, step, m_sample_every) * 2;
        const auto n = static_cast<double>(m_grid.layer_size());
        Row r{dequantize(w.acc[task][s], pressure_bits) / n,
              dequantize(w.acc[task][s + 1], pressure_bits) / n, 0};
        r.drop = r.bottom - r.top;
        return r;
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"definition", std::string("mean p of the bottom cell layer minus mean p "
                                                  "of the top cell layer")},
                       {"pressure_resolution", std::ldexp(1.0, -pressure_bits)}},
                      {}};
        const std::uint64_t n = add_sample_datasets(g, windows);
        std::vector<double> drop, bottom, top;
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                const Row r = row(w, task, s);
                drop.push_back(r.drop);
                bottom.push_back(r.bottom);
                top.push_back(r.top);
            }
        g.datasets.push_back(reals("pressure_drop", {n}, drop, "Pa"));
        g.datasets.push_back(reals("p_bottom", {n}, bottom, "Pa"));
        g.datasets.push_back(reals("p_top", {n}, top, "Pa"));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "step,time,window,pressure_drop_pa,p_bottom_pa,p_top_pa\n";
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                const Row r = row(w, task, s);
                out += std::to_string(s) + "," + fmt(t) + "," + std::to_string(w.index) + "," +
                       fmt(r.drop) + "," + fmt(r.bottom) + "," + fmt(r.top) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "time [s]", "bed dP [Pa]", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        const Window& w = windows.back();
        double sum = 0;
        for (const auto& [step, t] : w.samples) {
            s.plot_x.push_back(t);
            s.plot_y.push_back(row(w, task, step).drop);
            sum += s.plot_y.back();
        }
        if (!s.plot_y.empty()) {
            s.scalars.emplace_back("bed dP [Pa]", fmt_short(s.plot_y.back()));
            s.scalars.emplace_back("window mean bed dP [Pa]",
                                   fmt_short(sum / static_cast<double>(s.plot_y.size())));
        }
        return s;
    }

private:
    Grid m_grid;
    std::int64_t m_slots, m_sample_every;
};

// (e) Bed height: per sample slot and z layer, Σε_f over the layer's cells.
class BedHeight final : public WindowTask {
public:
    explicit BedHeight(const AnalysisConfig& c)
        : m_grid(c)
        , m_slots(c.window_steps / c.sample_every)
        , m_sample_every(c.sample_every)
        , m_threshold(c.bed_surface_solid_fraction) {}

    std::string name() const override { return "bed_height"; }
    KindId consumes() const override { return KindId::gas_sample; }
    std::size_t accumulator_size() const override {
        return static_cast<std::size_t>(m_slots) * static_cast<std::size_t>(m_grid.n[2]);
    }

    void accumulate(const RecordBatch& b, std::int64_t slot, std::span<Exact> acc) const override {
        auto cell = b.column<std::int64_t>(gas_sample_field::cell);
        auto eps = b.column<double>(gas_sample_field::eps_f);
        const std::size_t base = static_cast<std::size_t>(slot) * static_cast<std::size_t>(nz());
        for (std::size_t r = 0; r < b.size(); ++r) {
            m_grid.check(cell[r]);
            acc[base + static_cast<std::size_t>(m_grid.layer(cell[r]))] +=
                quantize(eps[r], fraction_bits);
        }
    }

    struct Row {
        std::vector<double> solid; // layer-mean solid fraction, bottom to top
        double surface = 0, centroid = 0;
    };

    /// The layer profile of one sample and the two heights above the grid's bottom: the bed
    /// surface (linear interpolation between the centres of the highest layer at or above the
    /// threshold and the layer above it; the grid top if the top layer is at or above it, 0 if
    /// none is) and twice the solids' centroid height (the height of a uniform bed of the same
    /// centroid).
    Row row(const Window& w, std::size_t task, std::int64_t step) const {
        const std::size_t base = slot_of(w, step, m_sample_every) * static_cast<std::size_t>(nz());
        const auto n = static_cast<double>(m_grid.layer_size());
        const double dz = m_grid.h[2];
        Row r;
        double mass = 0, moment = 0;
        for (int k = 0; k < nz(); ++k) {
            const double phi =
                1.0 -
                dequantize(w.acc[task][base + static_cast<std::size_t>(k)], fraction_bits) / n;
            r.solid.push_back(phi);
            mass += phi;
            moment += phi * (k + 0.5) * dz;
        }
        r.centroid = mass > 0 ? 2 * moment / mass : 0;
        for (int k = nz() - 1; k >= 0; --k) {
            const double phi = r.solid[static_cast<std::size_t>(k)];
            if (!(phi >= m_threshold)) continue;
            if (k == nz() - 1) {
                r.surface = nz() * dz;
            } else {
                const double above = r.solid[static_cast<std::size_t>(k) + 1];
                r.surface = (k + 0.5 + (phi - m_threshold) / (phi - above)) * dz;
            }
            break;
        }
        return r;
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"bed_surface_solid_fraction", m_threshold},
                       {"z_bottom", m_grid.lo[2]},
                       {"definition",
                        std::string("surface_height: where the layer-mean solid fraction falls "
                                    "below bed_surface_solid_fraction; centroid_height: twice the "
                                    "solids' centroid height; both above z_bottom")}},
                      {}};
        const std::uint64_t n = add_sample_datasets(g, windows);
        std::vector<double> surface, centroid, profile;
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                const Row r = row(w, task, s);
                surface.push_back(r.surface);
                centroid.push_back(r.centroid);
                profile.insert(profile.end(), r.solid.begin(), r.solid.end());
            }
        const auto nzu = static_cast<std::uint64_t>(nz());
        g.datasets.push_back(reals("z_center", {nzu}, m_grid.centres(2), "m"));
        g.datasets.push_back(reals("surface_height", {n}, surface, "m"));
        g.datasets.push_back(reals("centroid_height", {n}, centroid, "m"));
        g.datasets.push_back(reals("solid_fraction", {n, nzu}, profile));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "step,time,window,surface_height_m,centroid_height_m\n";
        for (const Window& w : windows)
            for (const auto& [s, t] : w.samples) {
                const Row r = row(w, task, s);
                out += std::to_string(s) + "," + fmt(t) + "," + std::to_string(w.index) + "," +
                       fmt(r.surface) + "," + fmt(r.centroid) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "time [s]", "bed surface [m]", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty()) return s;
        const Window& w = windows.back();
        for (const auto& [step, t] : w.samples) {
            const Row r = row(w, task, step);
            s.plot_x.push_back(t);
            s.plot_y.push_back(r.surface);
        }
        if (!w.samples.empty()) {
            const Row r = row(w, task, w.samples.rbegin()->first);
            s.scalars.emplace_back("bed surface [m]", fmt_short(r.surface));
            s.scalars.emplace_back("2 x centroid [m]", fmt_short(r.centroid));
        }
        return s;
    }

private:
    int nz() const { return m_grid.n[2]; }
    Grid m_grid;
    std::int64_t m_slots, m_sample_every;
    double m_threshold;
};

// (f) Time-averaged gas volume fraction: per window and cell, Σε_f over the window's samples.
class GasFractionField final : public WindowTask {
public:
    explicit GasFractionField(const AnalysisConfig& c)
        : m_grid(c) {}

    std::string name() const override { return "gas_fraction_field"; }
    KindId consumes() const override { return KindId::gas_sample; }
    std::size_t accumulator_size() const override {
        return static_cast<std::size_t>(m_grid.cells());
    }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto cell = b.column<std::int64_t>(gas_sample_field::cell);
        auto eps = b.column<double>(gas_sample_field::eps_f);
        for (std::size_t r = 0; r < b.size(); ++r) {
            m_grid.check(cell[r]);
            acc[static_cast<std::size_t>(cell[r])] += quantize(eps[r], fraction_bits);
        }
    }

    /// Time-averaged ε_f of every cell (NaN without samples), in cell-index order.
    std::vector<double> mean(const Window& w, std::size_t task) const {
        const auto n = static_cast<double>(w.samples.size());
        std::vector<double> m;
        m.reserve(w.acc[task].size());
        for (Exact q : w.acc[task]) m.push_back(n > 0 ? dequantize(q, fraction_bits) / n : nan);
        return m;
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"layout", std::string("eps_f_mean[window, k, j, i]: cell (i, j, k), "
                                              "x = x_center[i], y = y_center[j], "
                                              "z = z_center[k]")}},
                      {}};
        g.datasets.push_back(reals("x_center", {u(0)}, m_grid.centres(0), "m"));
        g.datasets.push_back(reals("y_center", {u(1)}, m_grid.centres(1), "m"));
        g.datasets.push_back(reals("z_center", {u(2)}, m_grid.centres(2), "m"));
        add_window_datasets(g, windows);
        std::vector<double> all;
        for (const Window& w : windows) {
            const auto m = mean(w, task);
            all.insert(all.end(), m.begin(), m.end());
        }
        g.datasets.push_back(reals("eps_f_mean", {windows.size(), u(2), u(1), u(0)}, all));
        return g;
    }

    /// The y-averaged x-z map of each window (the full field is in analysis.h5).
    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,i,k,x_center,z_center,"
                          "eps_f_mean_y_averaged\n";
        for (const Window& w : windows) {
            const auto m = mean(w, task);
            const std::string prefix = window_csv_prefix(w);
            for (int k = 0; k < m_grid.n[2]; ++k)
                for (int i = 0; i < m_grid.n[0]; ++i) {
                    double sum = 0;
                    for (int j = 0; j < m_grid.n[1]; ++j) sum += m[index(i, j, k)];
                    out += prefix + "," + std::to_string(i) + "," + std::to_string(k) + "," +
                           fmt(m_grid.centre(0, i)) + "," + fmt(m_grid.centre(2, k)) + "," +
                           fmt(sum / m_grid.n[1]) + "\n";
                }
        }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "z [m]", "layer-mean time-averaged eps_f", {}, {}};
        s.scalars.emplace_back("windows", std::to_string(windows.size()));
        if (windows.empty() || windows.back().samples.empty()) return s;
        const auto m = mean(windows.back(), task);
        double lowest = 1.0;
        for (int k = 0; k < m_grid.n[2]; ++k) {
            double sum = 0;
            for (int j = 0; j < m_grid.n[1]; ++j)
                for (int i = 0; i < m_grid.n[0]; ++i) {
                    sum += m[index(i, j, k)];
                    lowest = std::min(lowest, m[index(i, j, k)]);
                }
            s.plot_x.push_back(m_grid.centre(2, k));
            s.plot_y.push_back(sum / static_cast<double>(m_grid.layer_size()));
        }
        s.scalars.emplace_back("lowest mean eps_f", fmt_short(lowest));
        return s;
    }

private:
    std::uint64_t u(std::size_t a) const { return m_grid.dim(a); }
    std::size_t index(int i, int j, int k) const { return m_grid.index(i, j, k); }
    Grid m_grid;
};

// (Fig. 9) The time-averaged tar mass fraction and tar-cracking rate of every cell over each
// window (scenes with gas species) and over all windows. Accumulator: per cell [Σ Y_tar,
// Σ cracking] (Y_tar F = 64; the rate kg/m³/s F = 64: resolution 5.4e-20, a sample < 2^62).
class TarField final : public WindowTask {
public:
    explicit TarField(const AnalysisConfig& c)
        : m_grid(c) {}

    std::string name() const override { return "tar_field"; }
    KindId consumes() const override { return KindId::gas_sample; }
    std::size_t accumulator_size() const override {
        return 2 * static_cast<std::size_t>(m_grid.cells());
    }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        auto cell = b.column<std::int64_t>(gas_sample_field::cell);
        auto y = b.column<double>(gas_sample_field::Y_tar);
        auto r = b.column<double>(gas_sample_field::tar_cracking);
        for (std::size_t q = 0; q < b.size(); ++q) {
            m_grid.check(cell[q]);
            const auto c = static_cast<std::size_t>(cell[q]);
            acc[2 * c] += quantize(y[q], fraction_bits);
            acc[2 * c + 1] += quantize(r[q], rate_bits);
        }
    }

    /// Per cell the time averages [Y_tar, cracking] of accumulator a over n samples.
    static std::array<std::vector<double>, 2> mean(std::span<const Exact> a, std::size_t n) {
        std::array<std::vector<double>, 2> m;
        for (std::size_t c = 0; 2 * c < a.size(); ++c) {
            const auto d = static_cast<double>(n);
            m[0].push_back(n > 0 ? dequantize(a[2 * c], fraction_bits) / d : nan);
            m[1].push_back(n > 0 ? dequantize(a[2 * c + 1], rate_bits) / d : nan);
        }
        return m;
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"layout", std::string("[window, k, j, i]: cell (i, j, k), x = x_center[i], "
                                              "y = y_center[j], z = z_center[k]; total_*: over "
                                              "all windows' samples")}},
                      {}};
        g.datasets.push_back(reals("x_center", {u(0)}, m_grid.centres(0), "m"));
        g.datasets.push_back(reals("y_center", {u(1)}, m_grid.centres(1), "m"));
        g.datasets.push_back(reals("z_center", {u(2)}, m_grid.centres(2), "m"));
        add_window_datasets(g, windows);
        std::vector<double> y, r;
        for (const Window& w : windows) {
            const auto m = mean(w.acc[task], w.samples.size());
            y.insert(y.end(), m[0].begin(), m[0].end());
            r.insert(r.end(), m[1].begin(), m[1].end());
        }
        const auto [total, samples] = sum_windows(windows, task, accumulator_size());
        const std::vector<std::uint64_t> dims{windows.size(), u(2), u(1), u(0)};
        g.datasets.push_back(reals("y_tar_mean", dims, y));
        g.datasets.push_back(reals("tar_cracking_mean", dims, r, "kg/m^3/s"));
        const auto t = mean(total, samples);
        g.datasets.push_back(reals("total_y_tar_mean", {u(2), u(1), u(0)}, t[0]));
        g.datasets.push_back(
            reals("total_tar_cracking_mean", {u(2), u(1), u(0)}, t[1], "kg/m^3/s"));
        return g;
    }

    /// The y-averaged x-z maps over all windows (per window: analysis.h5).
    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "i,k,x_center,z_center,y_tar_mean_y_averaged,"
                          "tar_cracking_mean_y_averaged_kg_m3_s\n";
        const auto [total, samples] = sum_windows(windows, task, accumulator_size());
        const auto m = mean(total, samples);
        for (int k = 0; k < m_grid.n[2]; ++k)
            for (int i = 0; i < m_grid.n[0]; ++i) {
                double sy = 0, sr = 0;
                for (int j = 0; j < m_grid.n[1]; ++j) {
                    sy += m[0][index(i, j, k)];
                    sr += m[1][index(i, j, k)];
                }
                out += std::to_string(i) + "," + std::to_string(k) + "," +
                       fmt(m_grid.centre(0, i)) + "," + fmt(m_grid.centre(2, k)) + "," +
                       fmt(sy / m_grid.n[1]) + "," + fmt(sr / m_grid.n[1]) + "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s{name(), {}, "z [m]", "layer-mean time-averaged Y_tar", {}, {}};
        if (windows.empty() || windows.back().samples.empty()) return s;
        const auto m = mean(windows.back().acc[task], windows.back().samples.size());
        double top = 0;
        for (int k = 0; k < m_grid.n[2]; ++k) {
            double sum = 0;
            for (int j = 0; j < m_grid.n[1]; ++j)
                for (int i = 0; i < m_grid.n[0]; ++i) sum += m[0][index(i, j, k)];
            s.plot_x.push_back(m_grid.centre(2, k));
            s.plot_y.push_back(sum / static_cast<double>(m_grid.layer_size()));
            top = s.plot_y.back();
        }
        s.scalars.emplace_back("Y_tar at the top", fmt_short(top));
        return s;
    }

private:
    static constexpr int rate_bits = 64;
    std::uint64_t u(std::size_t a) const { return m_grid.dim(a); }
    std::size_t index(int i, int j, int k) const { return m_grid.index(i, j, k); }
    Grid m_grid;
};

} // namespace

std::unique_ptr<WindowTask> make_tar_field(const AnalysisConfig& c) {
    return std::make_unique<TarField>(c);
}

std::unique_ptr<WindowTask> make_bed_pressure_drop(const AnalysisConfig& c) {
    return std::make_unique<BedPressureDrop>(c);
}
std::unique_ptr<WindowTask> make_bed_height(const AnalysisConfig& c) {
    return std::make_unique<BedHeight>(c);
}
std::unique_ptr<WindowTask> make_gas_fraction_field(const AnalysisConfig& c) {
    return std::make_unique<GasFractionField>(c);
}

} // namespace pyrobed::insitu
