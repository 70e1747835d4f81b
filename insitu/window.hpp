#pragma once
// Window accumulators. A window is the steps [index * window_steps, (index + 1) * window_steps);
// its accumulator holds, per windowed task, a flat vector of exact integers (exact.hpp), plus the
// sample steps that are complete (all sources delivered) with their times. Partial windows from
// different ranks merge exactly (integer sums, union of steps), in any order.
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <vector>

#include "insitu/exact.hpp"

namespace pyrobed::insitu {

struct Window {
    std::int64_t index = 0;
    std::int64_t step_begin = 0, step_end = 0; // [begin, end)
    /// Sample steps complete on this rank (merged: in the window), with their simulated times.
    std::map<std::int64_t, double> samples;
    /// Per windowed task (in task order), its accumulator.
    std::vector<std::vector<Exact>> acc;
    /// Closed with every sample step delivered (false: closed by finish()).
    bool complete = false;

    /// Merges one task's accumulator `from` into `into` (same size).
    using AccumulatorMerge =
        std::function<void(std::size_t task, std::span<Exact> into, std::span<const Exact> from)>;
    /// Merges `other` (same index and layout) exactly: the union of the sample steps, each
    /// task's accumulator by `merge_task` (empty: element-wise addition).
    void merge(const Window& other, const AccumulatorMerge& merge_task = {});
};

void write_window(ByteWriter& w, const Window& win);
Window read_window(ByteReader& r);

/// A list of windows as bytes, and back.
std::vector<std::byte> pack_windows(std::span<const Window> windows);
std::vector<Window> unpack_windows(std::span<const std::byte> bytes, const std::string& what);

} // namespace pyrobed::insitu
