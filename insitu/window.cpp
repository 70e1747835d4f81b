#include "insitu/window.hpp"

#include "base/error.hpp"

namespace pyrobed::insitu {

void Window::merge(const Window& other, const AccumulatorMerge& merge_task) {
    PYROBED_VERIFY(other.index == index && other.acc.size() == acc.size(),
                   "merging window " << other.index << " into window " << index);
    for (const auto& [step, time] : other.samples) samples.emplace(step, time);
    for (std::size_t t = 0; t < acc.size(); ++t) {
        PYROBED_VERIFY(acc[t].size() == other.acc[t].size(), "window accumulator size mismatch");
        if (merge_task)
            merge_task(t, acc[t], other.acc[t]);
        else
            for (std::size_t i = 0; i < acc[t].size(); ++i) acc[t][i] += other.acc[t][i];
    }
    complete = complete || other.complete;
}

void write_window(ByteWriter& w, const Window& win) {
    w.put<std::int64_t>(win.index);
    w.put<std::int64_t>(win.step_begin);
    w.put<std::int64_t>(win.step_end);
    w.put<std::uint8_t>(win.complete ? 1 : 0);
    w.put<std::uint64_t>(win.samples.size());
    for (const auto& [step, time] : win.samples) {
        w.put<std::int64_t>(step);
        w.put<double>(time);
    }
    w.put<std::uint64_t>(win.acc.size());
    for (const auto& a : win.acc) w.put_span<Exact>(a);
}

Window read_window(ByteReader& r) {
    Window win;
    win.index = r.get<std::int64_t>();
    win.step_begin = r.get<std::int64_t>();
    win.step_end = r.get<std::int64_t>();
    win.complete = r.get<std::uint8_t>() != 0;
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < n; ++i) {
        const auto step = r.get<std::int64_t>();
        win.samples.emplace(step, r.get<double>());
    }
    const auto tasks = r.get<std::uint64_t>();
    for (std::uint64_t t = 0; t < tasks; ++t) win.acc.push_back(r.get_vector<Exact>());
    return win;
}

std::vector<std::byte> pack_windows(std::span<const Window> windows) {
    ByteWriter w;
    w.put<std::uint64_t>(windows.size());
    for (const Window& win : windows) write_window(w, win);
    return w.take();
}

std::vector<Window> unpack_windows(std::span<const std::byte> bytes, const std::string& what) {
    ByteReader r(bytes, what);
    const auto n = r.get<std::uint64_t>();
    std::vector<Window> out;
    for (std::uint64_t i = 0; i < n; ++i) out.push_back(read_window(r));
    if (!r.done()) throw InputError(what + ": trailing bytes");
    return out;
}

} // namespace pyrobed::insitu
