#pragma once
// CellWindow: where a block of global cells (or faces) lives in a flat array, so the coupling
// kernels plug into any field storage. The window covers the global index box `box` (ghost
// layers included; on periodic axes it may reach below 0 or to n_d and beyond), laid out with
// the given strides from element 0 at box.lo. `period[d]` is n_d on periodic axes, 0 on wall
// axes: a global index g is found as g itself if it is inside the box, else as its periodic
// image g - n_d or g + n_d. The owned copy is preferred, so deposits go straight to the owner
// when a rank holds a cell and its periodic ghost image; ghost-cell deposits are summed back
// to their owners by grid/'s reverse sum (AMReX SumBoundary, Cabana scatter).
//
// Face-centred components use the same window over face indices: component d has faces
// 0 .. n_d along axis d (period n_d: face n_d is face 0 on a periodic axis).
//
// Sinks and sources: the deposition kernels call `sink(cell, value)`, the interpolation kernels
// `source(cell)`, with global indices; the span adapters below implement them over a window.
#include "base/vec3.hpp"
#include "coupling/dpvm.hpp"
#include "grid/grid_geometry.hpp"

#include <array>
#include <cstddef>
#include <span>

namespace pyrobed::coupling {

using grid::Index3;

struct CellWindow {
    grid::CellBox box;
    std::array<std::ptrdiff_t, 3> stride{1, 0, 0};
    Index3 period{0, 0, 0};

    /// Contiguous x-fastest layout of `box` (stride 1, ex, ex*ey).
    static CellWindow contiguous(const grid::CellBox& box, const Index3& period = {0, 0, 0});
    /// Elements the array must hold for a contiguous window.
    std::size_t size() const { return static_cast<std::size_t>(box.cells()); }
    /// The axis-d term of find(): (g or its periodic image - box.lo[d]) stride[d], -1 if the
    /// window misses g along d.
    std::ptrdiff_t axis_offset(std::size_t d, int g) const {
        if (g < box.lo[d] || g >= box.hi[d]) {
            if (period[d] == 0) return -1;
            g = g < box.lo[d] ? g + period[d] : g - period[d];
            if (g < box.lo[d] || g >= box.hi[d]) return -1;
        }
        return static_cast<std::ptrdiff_t>(g - box.lo[d]) * stride[d];
    }
    /// Flat index of global index c (or of its periodic image), -1 if the window misses it.
    std::ptrdiff_t find(const Index3& c) const {
        std::ptrdiff_t k = 0;
        for (std::size_t d = 0; d < 3; ++d) {
            const std::ptrdiff_t o = axis_offset(d, c[d]);
            if (o < 0) return -1;
            k += o;
        }
        return k;
    }
    /// find(), throwing InternalError if the window misses c (a particle deposits or reads
    /// beyond the ghost layers: not owned, or the ghost layer is too thin). Inline: the
    /// deposits and the sampling call it for every stencil cell.
    std::ptrdiff_t at(const Index3& c) const {
        const std::ptrdiff_t k = find(c);
        if (k < 0) [[unlikely]]
            missing(c);
        return k;
    }

    /// Flat indices of the eight cells of s in stencil_order (DpvmSplits): six axis look-ups
    /// instead of eight find()s. InternalError, as at(), if the window misses one.
    std::array<std::ptrdiff_t, 8> cells(const DpvmSplits& s) const {
        std::array<std::array<std::ptrdiff_t, 2>, 3> o{};
        bool inside = true;
        for (std::size_t d = 0; d < 3; ++d)
            for (std::size_t e = 0; e < 2; ++e) {
                o[d][e] = axis_offset(d, s.cell[e][d]);
                inside &= o[d][e] >= 0;
            }
        if (!inside) [[unlikely]]
            missing(s);
        std::array<std::ptrdiff_t, 8> k{};
        for (std::size_t j = 0; j < 8; ++j) {
            const auto& abc = stencil_order[j];
            k[j] = o[0][static_cast<std::size_t>(abc[0])] + o[1][static_cast<std::size_t>(abc[1])] +
                   o[2][static_cast<std::size_t>(abc[2])];
        }
        return k;
    }

private:
    [[noreturn]] void missing(const Index3& c) const;
    [[noreturn]] void missing(const DpvmSplits& s) const;
};

/// Adds to a scalar field stored in `data` through `window`.
struct ScalarSink {
    CellWindow window;
    std::span<double> data;
    void operator()(const Index3& c, double v) const {
        data[static_cast<std::size_t>(window.at(c))] += v;
    }
};

/// Adds to a cell-centred vector field stored as three component arrays.
struct VectorSink {
    CellWindow window;
    std::span<double> x, y, z;
    void operator()(const Index3& c, const Vec3& v) const {
        const auto k = static_cast<std::size_t>(window.at(c));
        x[k] += v.x;
        y[k] += v.y;
        z[k] += v.z;
    }
};

/// Reads a scalar field (cell-centred, or one face-centred component) through `window`.
struct ScalarSource {
    CellWindow window;
    std::span<const double> data;
    double operator()(const Index3& c) const {
        return data[static_cast<std::size_t>(window.at(c))];
    }
};

} // namespace pyrobed::coupling
