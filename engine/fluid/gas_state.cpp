#include "fluid/gas_state.hpp"

namespace pyrobed::fluid {

GasState make_gas_state(const grid::Layout& layout, double density, double eps_f, double pressure) {
    using grid::Field;
    using grid::Stagger;
    GasState s;
    s.eps_f = Field(layout, Stagger::cell, eps_f);
    s.eps_f_prev = Field(layout, Stagger::cell, eps_f);
    s.rho_f = Field(layout, Stagger::cell, density);
    s.rho_f_prev = Field(layout, Stagger::cell, density);
    s.p = Field(layout, Stagger::cell, pressure);
    for (int d = 0; d < 3; ++d)
        s.u[static_cast<std::size_t>(d)] = Field(layout, grid::face_stagger(d), 0.0);
    for (int d = 0; d < 3; ++d)
        s.preconditioner_a[static_cast<std::size_t>(d)] = Field(layout, grid::face_stagger(d), 1.0);
    return s;
}

} // namespace pyrobed::fluid
