#include "fluid/gas_state.hpp"

namespace pyrobed::fluid {

namespace {
template <class State, class F> std::vector<std::pair<std::string, F*>> fields_of(State& s) {
    std::vector<std::pair<std::string, F*>> list{{"eps_f", &s.eps_f},
                                                 {"eps_f_prev", &s.eps_f_prev},
                                                 {"rho_f", &s.rho_f},
                                                 {"rho_f_prev", &s.rho_f_prev},
                                                 {"p", &s.p},
                                                 {"u_x", &s.u[0]},
                                                 {"u_y", &s.u[1]},
                                                 {"u_z", &s.u[2]},
                                                 {"preconditioner_a_x", &s.preconditioner_a[0]},
                                                 {"preconditioner_a_y", &s.preconditioner_a[1]},
                                                 {"preconditioner_a_z", &s.preconditioner_a[2]}};
    if (s.thermal()) list.emplace_back("temperature", &s.temperature);
    for (auto& sc : s.scalars) list.emplace_back(sc.name, &sc.value);
    return list;
}
} // namespace

std::vector<std::pair<std::string, grid::Field*>> named_fields(GasState& s) {
    return fields_of<GasState, grid::Field>(s);
}
std::vector<std::pair<std::string, const grid::Field*>> named_fields(const GasState& s) {
    return fields_of<const GasState, const grid::Field>(s);
}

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
