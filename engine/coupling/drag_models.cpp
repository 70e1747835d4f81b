#include "coupling/drag_models.hpp"

#include "base/error.hpp"

#include <array>
#include <sstream>

namespace pyrobed::coupling {

namespace {

const std::array<DragLawEntry, 3> k_drag_laws{{
    {WenYuDrag::name, WenYuDrag{}, "Wen & Yu (1966), dilute: Schiller-Naumann C_D, ε_f^-2.65"},
    {ErgunDrag::name, ErgunDrag{}, "Ergun (1952), dense packed beds"},
    {GidaspowDrag::name, GidaspowDrag{},
     "Gidaspow (1994): Ergun for ε_f <= 0.8, Wen-Yu above (no blending)"},
}};

} // namespace

std::span<const DragLawEntry> drag_laws() {
    return k_drag_laws;
}

DragLaw drag_law_from_name(std::string_view name) {
    for (const DragLawEntry& e : k_drag_laws)
        if (e.name == name) return e.law;
    std::ostringstream os;
    os << "unknown drag law '" << name << "'; valid names:";
    for (std::size_t i = 0; i < k_drag_laws.size(); ++i)
        os << (i == 0 ? " " : ", ") << "'" << k_drag_laws[i].name << "'";
    throw InputError(os.str());
}

std::string_view drag_law_name(const DragLaw& law) {
    return std::visit([](const auto& l) { return l.name; }, law);
}

void check_drag_input(const DragInput& in, std::string_view what) {
    const char* bad = nullptr;
    if (!(in.eps_f > 0.0 && in.eps_f <= 1.0))
        bad = "gas volume fraction eps_f must be in (0, 1] (eps_f <= 0: particles overfill the "
              "cell)";
    else if (!(in.rho_f > 0.0 && std::isfinite(in.rho_f)))
        bad = "gas density must be positive";
    else if (!(in.mu_f > 0.0 && std::isfinite(in.mu_f)))
        bad = "gas viscosity must be positive";
    else if (!(in.d_p > 0.0 && std::isfinite(in.d_p)))
        bad = "particle diameter must be positive";
    else if (!(in.slip >= 0.0 && std::isfinite(in.slip)))
        bad = "slip speed |u_f - v| must be finite and >= 0";
    if (bad == nullptr) return;
    std::ostringstream os;
    os << what << ": " << bad << "; got eps_f = " << in.eps_f << ", rho_f = " << in.rho_f
       << " kg/m^3, mu_f = " << in.mu_f << " Pa s, d_p = " << in.d_p
       << " m, |u_f - v| = " << in.slip << " m/s";
    throw NumericalError(os.str());
}

DragCoefficients evaluate_drag(const DragLaw& law, const DragInput& in, double particle_volume) {
    check_drag_input(in);
    const double b = std::visit([&](const auto& l) { return l.beta_over_eps_s(in); }, law);
    return {(1.0 - in.eps_f) * b, particle_volume * b};
}

FrozenDrag freeze_drag(const DragLaw& law, const DragInput& in, double vol) {
    return std::visit([&](const auto& l) { return l.freeze(in, vol); }, law);
}

void particle_drag_coefficients(const DragLaw& law, std::span<const DragInput> in,
                                std::span<const double> particle_volume, std::span<double> out) {
    PYROBED_VERIFY(in.size() >= out.size() && particle_volume.size() >= out.size(),
                   "particle_drag_coefficients: " << out.size() << " outputs from " << in.size()
                                                  << " inputs and " << particle_volume.size()
                                                  << " volumes");
    std::visit(
        [&](const auto& l) {
            for (std::size_t i = 0; i < out.size(); ++i) {
                const DragInput& p = in[i];
                if (!(p.eps_f > 0.0 && p.eps_f <= 1.0 && p.rho_f > 0.0 && p.mu_f > 0.0 &&
                      p.d_p > 0.0 && p.slip >= 0.0))
                    check_drag_input(p, "drag on local particle " + std::to_string(i));
                out[i] = particle_volume[i] * l.beta_over_eps_s(p);
            }
        },
        law);
}

} // namespace pyrobed::coupling
