#include "grid/field.hpp"

#include <algorithm>

namespace pyrobed::grid {

Field::Field(const Layout& layout, Stagger stagger, double value)
    : m_layout(layout)
    , m_stagger(stagger) {
    const int d = normal_axis();
    const int g = layout.ghost_width();
    m_owned = d < 0 ? layout.owned_cells() : layout.owned_faces(d);
    m_alloc = layout.owned_cells();
    for (std::size_t a = 0; a < 3; ++a) {
        m_alloc.lo[a] -= g;
        m_alloc.hi[a] += g + (static_cast<int>(a) == d ? 1 : 0);
    }
    m_stride = {1, static_cast<std::size_t>(m_alloc.extent(0)),
                static_cast<std::size_t>(m_alloc.extent(0)) *
                    static_cast<std::size_t>(m_alloc.extent(1))};
    m_data.assign(static_cast<std::size_t>(m_alloc.cells()), value);
}

void Field::fill(double v) {
    std::fill(m_data.begin(), m_data.end(), v);
}

} // namespace pyrobed::grid
