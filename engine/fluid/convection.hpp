#pragma once
// The convection schemes of the gas equations (momentum and energy; docs/fluid.md).
#include "fluid/gas_params.hpp"

namespace pyrobed::fluid {

/// Value at the face between b and c (a left of b, d right of c) for a flux phi along +axis:
/// the upwind value, plus for van Leer the limited correction ½ ψ(r) (down - up),
/// r = (up - far)/(down - up), ψ = (r + |r|)/(1 + |r|) (TVD, ψ = 0 at extrema).
inline double face_value(ConvectionScheme scheme, double phi, double a, double b, double c,
                         double d) {
    const double up = phi >= 0.0 ? b : c;
    if (scheme == ConvectionScheme::upwind) return up;
    const double far = phi >= 0.0 ? a : d, down = phi >= 0.0 ? c : b;
    const double num = up - far, den = down - up;
    if (num * den <= 0.0) return up;
    const double r = num / den;
    return up + 0.5 * (2.0 * r / (1.0 + r)) * den;
}

} // namespace pyrobed::fluid
