#pragma once
// A scalar array over a rank's owned cells plus ghost layers (docs/grid.md), for one staggering:
// cell-centred, or normal to axis d on the faces (MAC velocity component d, face coefficients).
// Indices are global (i, j, k); i runs fastest in memory, as in hypre and the cost histogram.
//
// Storage (per axis, ghost width g, owned cells [lo, hi)):
//   cell field and face field along the other axes: [lo - g, hi + g)
//   face field along its normal axis d:             [lo - g, hi + g + 1)   (one more entry)
// Face ownership (every face has exactly one owner): a rank owns the low face of each of its
// cells, faces lo .. hi-1; face n_d at a non-periodic high wall belongs to the last block. Face
// hi of a block with a neighbour above is a ghost here (the neighbour's face lo). On periodic
// axes face n_d is face 0 and is a ghost everywhere.
#include "grid/layout.hpp"

#include <cstddef>
#include <vector>

namespace pyrobed::grid {

enum class Stagger { cell, face_x, face_y, face_z };

inline Stagger face_stagger(int d) {
    return d == 0 ? Stagger::face_x : (d == 1 ? Stagger::face_y : Stagger::face_z);
}

class Field {
public:
    Field() = default;
    Field(const Layout& layout, Stagger stagger, double value = 0.0);

    const Layout& layout() const { return m_layout; }
    Stagger stagger() const { return m_stagger; }
    /// Axis the faces are normal to, or -1 for a cell-centred field.
    int normal_axis() const {
        return m_stagger == Stagger::cell ? -1 : static_cast<int>(m_stagger) - 1;
    }
    int ghost_width() const { return m_layout.ghost_width(); }
    /// Owned entries (global indices [lo, hi)): the owned cells, or Layout::owned_faces(d).
    const CellBox& owned() const { return m_owned; }
    /// All stored entries, owned and ghosts (global indices).
    const CellBox& allocated() const { return m_alloc; }

    /// Offset in data() of global index (i, j, k); must lie in allocated().
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i - m_alloc.lo[0]) +
               m_stride[1] * static_cast<std::size_t>(j - m_alloc.lo[1]) +
               m_stride[2] * static_cast<std::size_t>(k - m_alloc.lo[2]);
    }
    double& operator()(int i, int j, int k) { return m_data[index(i, j, k)]; }
    double operator()(int i, int j, int k) const { return m_data[index(i, j, k)]; }
    double& operator()(const Index3& c) { return (*this)(c[0], c[1], c[2]); }
    double operator()(const Index3& c) const { return (*this)(c[0], c[1], c[2]); }
    /// Local indices: (0, 0, 0) is the first stored entry, allocated().lo.
    double& local(int i, int j, int k) {
        return (*this)(i + m_alloc.lo[0], j + m_alloc.lo[1], k + m_alloc.lo[2]);
    }
    double local(int i, int j, int k) const {
        return (*this)(i + m_alloc.lo[0], j + m_alloc.lo[1], k + m_alloc.lo[2]);
    }
    /// Memory strides of (i, j, k): 1, stride(1), stride(2).
    std::size_t stride(int d) const { return m_stride[static_cast<std::size_t>(d)]; }

    double* data() { return m_data.data(); }
    const double* data() const { return m_data.data(); }
    std::size_t size() const { return m_data.size(); }
    void fill(double v);

    /// f(i, j, k) for every index of box (global indices), k outermost.
    template <class F> static void for_each(const CellBox& box, F&& f) {
        for (int k = box.lo[2]; k < box.hi[2]; ++k)
            for (int j = box.lo[1]; j < box.hi[1]; ++j)
                for (int i = box.lo[0]; i < box.hi[0]; ++i) f(i, j, k);
    }

private:
    Layout m_layout{};
    Stagger m_stagger = Stagger::cell;
    CellBox m_owned{}, m_alloc{};
    std::array<std::size_t, 3> m_stride{1, 0, 0};
    std::vector<double> m_data;
};

/// Do two fields store their entries alike (the same allocated box and strides), so that one
/// flat offset addresses the same entry in both?
inline bool same_storage(const Field& a, const Field& b) {
    return a.allocated().lo == b.allocated().lo && a.allocated().hi == b.allocated().hi &&
           a.stride(1) == b.stride(1) && a.stride(2) == b.stride(2);
}

} // namespace pyrobed::grid
