#include "insitu/exit_tasks.hpp"

#include "insitu/task_output.hpp"

namespace pyrobed::insitu {

namespace {

using namespace task_output;

inline constexpr int exit_mass_bits = 96; // kg: resolution 1.3e-29 kg, range 2^30 kg
inline constexpr int exit_time_bits = 64; // s: resolution 5.4e-20 s, range 2^62 s

/// Accumulator: per material m < material_count, then one "other" column: [count, Σ mass,
/// Σ residence time], one set per window (exits are events, not samples: no slots).
class Exits final : public WindowTask {
public:
    explicit Exits(const AnalysisConfig& c)
        : m_materials(c.material_count) {}

    std::string name() const override { return "exits"; }
    KindId consumes() const override { return KindId::exit_event; }
    std::size_t accumulator_size() const override { return 3 * columns(); }

    void accumulate(const RecordBatch& b, std::int64_t, std::span<Exact> acc) const override {
        const auto mat = b.column<std::int32_t>(exit_field::material);
        const auto time = b.column<double>(exit_field::time);
        const auto birth = b.column<double>(exit_field::birth_time);
        const auto mass = b.column<double>(exit_field::mass);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const std::int32_t m = mat[i];
            const std::size_t k =
                m >= 0 && m < m_materials ? static_cast<std::size_t>(m) : columns() - 1;
            acc[3 * k] += 1;
            acc[3 * k + 1] += quantize(mass[i], exit_mass_bits);
            acc[3 * k + 2] += quantize(time[i] - birth[i], exit_time_bits);
        }
    }

    ResultGroup results(std::span<const Window> windows, std::size_t task) const override {
        ResultGroup g{name(),
                      {{"material_count", std::int64_t{m_materials}},
                       {"columns", std::string("[:, m] for material m < material_count, then "
                                               "other materials; per window")}},
                      {}};
        add_window_datasets(g, windows);
        std::vector<std::int64_t> count;
        std::vector<double> mass, mean_residence;
        for (const Window& w : windows)
            for (std::size_t k = 0; k < columns(); ++k) {
                const auto& a = w.acc[task];
                const std::int64_t n = to_i64(a[3 * k]);
                count.push_back(n);
                mass.push_back(dequantize(a[3 * k + 1], exit_mass_bits));
                mean_residence.push_back(n > 0 ? dequantize(a[3 * k + 2], exit_time_bits) /
                                                     static_cast<double>(n)
                                               : nan);
            }
        const std::vector<std::uint64_t> dims{windows.size(), columns()};
        g.datasets.push_back(ints("count", dims, count));
        g.datasets.push_back(reals("mass", dims, mass, "kg"));
        g.datasets.push_back(reals("mean_residence_time", dims, mean_residence, "s"));
        return g;
    }

    std::string csv(std::span<const Window> windows, std::size_t task) const override {
        std::string out = "window,step_begin,step_end,n_samples,complete,material,count,mass_kg,"
                          "mean_residence_time_s\n";
        for (const Window& w : windows)
            for (std::size_t k = 0; k < columns(); ++k) {
                const auto& a = w.acc[task];
                const std::int64_t n = to_i64(a[3 * k]);
                out += window_csv_prefix(w) + "," +
                       (k + 1 == columns() ? std::string("other") : std::to_string(k)) + "," +
                       std::to_string(n) + "," + fmt(dequantize(a[3 * k + 1], exit_mass_bits)) +
                       "," +
                       fmt(n > 0 ? dequantize(a[3 * k + 2], exit_time_bits) / static_cast<double>(n)
                                 : nan) +
                       "\n";
            }
        return out;
    }

    TaskSummary summary(std::span<const Window> windows, std::size_t task) const override {
        TaskSummary s;
        s.name = name();
        std::int64_t n = 0;
        Exact residence = 0;
        for (const Window& w : windows)
            for (std::size_t k = 0; k < columns(); ++k) {
                n += to_i64(w.acc[task][3 * k]);
                residence += w.acc[task][3 * k + 2];
            }
        s.scalars.emplace_back("exited", std::to_string(n));
        if (n > 0)
            s.scalars.emplace_back(
                "mean residence (s)",
                fmt_short(dequantize(residence, exit_time_bits) / static_cast<double>(n)));
        return s;
    }

private:
    std::size_t columns() const { return static_cast<std::size_t>(m_materials) + 1; }
    int m_materials;
};

} // namespace

std::unique_ptr<WindowTask> make_exits_task(const AnalysisConfig& c) {
    return std::make_unique<Exits>(c);
}

} // namespace pyrobed::insitu
