#include "coupling/cell_window.hpp"

#include "base/error.hpp"

#include <cstdlib>

namespace pyrobed::coupling {

CellWindow CellWindow::contiguous(const grid::CellBox& box, const Index3& period) {
    CellWindow w;
    w.box = box;
    w.period = period;
    w.stride = {1, box.extent(0), static_cast<std::ptrdiff_t>(box.extent(0)) * box.extent(1)};
    return w;
}

void CellWindow::missing(const Index3& c) const {
    PYROBED_VERIFY(false, "coupling: cell ("
                              << c[0] << ", " << c[1] << ", " << c[2]
                              << ") is outside the local window [" << box.lo[0] << ", " << box.hi[0]
                              << ") x [" << box.lo[1] << ", " << box.hi[1] << ") x [" << box.lo[2]
                              << ", " << box.hi[2]
                              << ") (particle not owned here, or too few ghost layers)");
    std::abort(); // not reached: PYROBED_VERIFY(false, ...) throws
}

void CellWindow::missing(const DpvmSplits& s) const {
    for (const auto& abc : stencil_order) {
        const Index3 c{s.cell[static_cast<std::size_t>(abc[0])][0],
                       s.cell[static_cast<std::size_t>(abc[1])][1],
                       s.cell[static_cast<std::size_t>(abc[2])][2]};
        if (find(c) < 0) missing(c);
    }
    std::abort(); // not reached: some cell is missing
}

} // namespace pyrobed::coupling
