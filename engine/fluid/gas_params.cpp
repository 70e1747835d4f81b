#include "fluid/gas_params.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pyrobed::fluid {

namespace {

constexpr const char* allowed_bcs =
    "velocity_inlet, pressure_outlet, no_slip_wall, free_slip_wall, periodic";

void require_positive(double v, const char* what, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v)) {
        std::ostringstream os;
        os << "gas phase: " << what << " = " << v << " " << unit << " must be positive and finite";
        throw InputError(os.str());
    }
}

/// Mass fractions (tar, gas) of an entering gas: each in [0, 1], their sum <= 1.
void require_mass_fractions(const std::array<double, transported_species>& y,
                            const std::string& where, bool species) {
    if (!species && (y[0] != 0.0 || y[1] != 0.0))
        throw InputError(where + ": mass fractions of tar and gas need the gas species (the gas "
                                 "is N2 alone); allowed: 0");
    for (std::size_t k = 0; k < y.size(); ++k)
        if (!(y[k] >= 0.0 && y[k] <= 1.0)) {
            std::ostringstream os;
            os << where << ": mass fraction " << species_field_names[k] << " = " << y[k]
               << " (-) is outside the allowed range [0, 1]";
            throw InputError(os.str());
        }
    if (y[0] + y[1] > 1.0) {
        std::ostringstream os;
        os << where << ": mass fractions Y_tar + Y_gas = " << y[0] + y[1]
           << " (-) exceed 1 (allowed: sum in [0, 1]; N2 is 1 - Y_tar - Y_gas)";
        throw InputError(os.str());
    }
}

void validate_species(const GasParams& params) {
    if (params.tar_cracking && !params.species)
        throw InputError("gas phase: tar cracking needs the gas species (N2, tar, gas)");
    if (!params.species) return;
    if (!params.thermal())
        throw InputError("gas phase: the species N2/tar/gas need the thermal gas model (the "
                         "isothermal gas has one composition); allowed: model = thermal");
    const SpeciesParams& sp = *params.species;
    for (const GasSpecies& g : sp.table) {
        const std::string who = "gas species " + g.name + ": ";
        require_positive(g.molar_mass, (who + "molar mass").c_str(), "kg/kmol");
        require_positive(g.heat_capacity, (who + "heat capacity").c_str(), "J/kg/K");
        require_positive(g.viscosity, (who + "viscosity").c_str(), "Pa s");
        if (!(g.conductivity >= 0.0) || !std::isfinite(g.conductivity)) {
            std::ostringstream os;
            os << "gas phase: " << who << "conductivity = " << g.conductivity
               << " W/m/K must be finite and >= 0 (allowed [0, inf) W/m/K)";
            throw InputError(os.str());
        }
    }
    const GasSpecies& c = sp.table[0];
    if (c.molar_mass != params.molar_mass || c.heat_capacity != params.heat_capacity ||
        c.viscosity != params.viscosity || c.conductivity != params.conductivity)
        throw InputError("gas phase: the carrier species " + c.name +
                         " must have the gas's molar mass, heat capacity, viscosity and "
                         "conductivity (the carrier's properties are the gas's)");
    if (!(sp.diffusivity >= 0.0) || !std::isfinite(sp.diffusivity)) {
        std::ostringstream os;
        os << "gas phase: species diffusivity D_ref = " << sp.diffusivity
           << " m²/s must be finite and >= 0 (allowed [0, inf) m²/s)";
        throw InputError(os.str());
    }
    require_positive(sp.diffusivity_reference_temperature, "diffusivity reference temperature",
                     "K");
    if (!std::isfinite(sp.diffusivity_temperature_exponent))
        throw InputError("gas phase: the diffusivity temperature exponent must be finite");
    if (params.tar_cracking) {
        const chemistry::Arrhenius& a = *params.tar_cracking;
        require_positive(a.pre_exponential_per_s, "tar cracking pre-exponential factor A", "1/s");
        if (!(a.activation_energy_j_per_mol >= 0.0) ||
            !std::isfinite(a.activation_energy_j_per_mol))
            throw InputError("gas phase: tar cracking activation energy E = " +
                             std::to_string(a.activation_energy_j_per_mol) +
                             " J/mol must be finite and >= 0 (allowed [0, inf) J/mol)");
        if (!std::isfinite(a.enthalpy_j_per_kg))
            throw InputError("gas phase: tar cracking enthalpy must be finite (J/kg)");
    }
}

} // namespace

std::string_view gas_bc_name(GasBcType t) {
    switch (t) {
    case GasBcType::unset:
        return "unset";
    case GasBcType::velocity_inlet:
        return "velocity_inlet";
    case GasBcType::pressure_outlet:
        return "pressure_outlet";
    case GasBcType::no_slip_wall:
        return "no_slip_wall";
    case GasBcType::free_slip_wall:
        return "free_slip_wall";
    case GasBcType::periodic:
        return "periodic";
    }
    return "?";
}

std::string face_name(int axis, int side) {
    return std::string(1, "xyz"[axis]) + (side < 0 ? "-lo" : "-hi");
}

bool is_wall(GasBcType t) {
    return t == GasBcType::no_slip_wall || t == GasBcType::free_slip_wall;
}

void validate(const GasParams& params, const GasBoundaryConditions& bc,
              const grid::GridGeometry& geom, std::array<bool, 3> periodic) {
    require_positive(params.viscosity, "viscosity", "Pa s");
    require_positive(params.molar_mass, "molar mass", "kg/kmol");
    require_positive(params.temperature, "temperature", "K");
    require_positive(params.p_thermo, "thermodynamic pressure", "Pa");
    require_positive(params.dt, "time step dt", "s");
    require_positive(params.cfl_max, "cfl_max", "");
    for (int d = 0; d < 3; ++d)
        if (!std::isfinite(params.gravity[d]))
            throw InputError("gas phase: gravity must be finite");
    validate_species(params);
    const bool thermal = params.thermal();
    if (thermal) {
        require_positive(params.heat_capacity, "heat capacity c_p", "J/kg/K");
        if (!(params.conductivity >= 0.0) || !std::isfinite(params.conductivity)) {
            std::ostringstream os;
            os << "gas phase: conductivity k = " << params.conductivity
               << " W/m/K must be finite and >= 0 (allowed [0, inf) W/m/K)";
            throw InputError(os.str());
        }
    }
    auto require_temperature = [](double t, const std::string& what) {
        if (!(t > 0.0) || !std::isfinite(t)) {
            std::ostringstream os;
            os << what << ": temperature " << t << " K must be positive and finite (allowed "
               << "(0, inf) K)";
            throw InputError(os.str());
        }
    };

    for (int d = 0; d < 3; ++d) {
        const auto& lo = bc.at(d, -1);
        const auto& hi = bc.at(d, +1);
        for (int s : {-1, +1}) {
            const GasFaceBc& f = bc.at(d, s);
            const std::string name = face_name(d, s);
            if (f.type == GasBcType::unset)
                throw InputError("gas boundary condition missing on face " + name +
                                 "; allowed: " + allowed_bcs);
            if (f.type == GasBcType::velocity_inlet && !std::isfinite(f.velocity))
                throw InputError("gas boundary condition on face " + name +
                                 ": velocity_inlet needs a finite velocity (m/s)");
            if (f.type == GasBcType::pressure_outlet && !std::isfinite(f.pressure))
                throw InputError("gas boundary condition on face " + name +
                                 ": pressure_outlet needs a finite pressure (Pa)");
            const bool fixed_wall = is_wall(f.type) && f.thermal == WallThermal::fixed;
            if (fixed_wall && !thermal)
                throw InputError("gas boundary condition on face " + name +
                                 ": a fixed-temperature wall needs the thermal gas model");
            if (thermal && fixed_wall)
                require_temperature(f.temperature, "gas wall " + name + " (fixed)");
            if (thermal && f.type == GasBcType::velocity_inlet)
                require_temperature(f.temperature, "gas velocity inlet " + name);
            if (f.type == GasBcType::velocity_inlet)
                require_mass_fractions(f.mass_fractions, "gas velocity inlet " + name,
                                       params.species.has_value());
        }
        const bool plo = lo.type == GasBcType::periodic, phi = hi.type == GasBcType::periodic;
        const std::string ax(1, "xyz"[d]);
        if (plo != phi)
            throw InputError("gas boundary conditions along " + ax + ": face " +
                             face_name(d, plo ? -1 : +1) + " is periodic but face " +
                             face_name(d, plo ? +1 : -1) + " is " +
                             std::string(gas_bc_name(plo ? hi.type : lo.type)) +
                             "; periodic must be given on both faces of an axis");
        if (plo && !periodic[static_cast<std::size_t>(d)])
            throw InputError("gas boundary conditions: faces " + face_name(d, -1) + " and " +
                             face_name(d, +1) +
                             " are periodic but the grid is not periodic along " + ax +
                             "; make the domain periodic along " + ax +
                             " or choose one of: velocity_inlet, pressure_outlet, no_slip_wall, "
                             "free_slip_wall");
        if (!plo && periodic[static_cast<std::size_t>(d)])
            throw InputError("gas boundary conditions: the grid is periodic along " + ax +
                             " but face " + face_name(d, -1) + " is " +
                             std::string(gas_bc_name(lo.type)) + " and face " + face_name(d, +1) +
                             " is " + std::string(gas_bc_name(hi.type)) +
                             "; use periodic on both " + ax + " faces");
    }

    for (std::size_t n = 0; n < bc.mass_inlets.size(); ++n) {
        const MassInletPatch& m = bc.mass_inlets[n];
        std::ostringstream where;
        where << "gas mass-inlet patch " << n;
        if (m.axis < 0 || m.axis > 2 || (m.side != -1 && m.side != 1))
            throw InputError(where.str() + ": axis must be 0, 1 or 2 and side -1 (lo) or +1 (hi)");
        const std::string name = face_name(m.axis, m.side);
        if (!is_wall(bc.at(m.axis, m.side).type))
            throw InputError(where.str() + " on face " + name + ": the face is " +
                             std::string(gas_bc_name(bc.at(m.axis, m.side).type)) +
                             "; mass inlets are allowed on no_slip_wall and free_slip_wall faces");
        if (!(m.mass_flow > 0.0) || !std::isfinite(m.mass_flow)) {
            std::ostringstream os;
            os << where.str() << " on face " << name << ": mass flow " << m.mass_flow
               << " kg/s must be positive and finite (allowed (0, inf) kg/s)";
            throw InputError(os.str());
        }
        if (thermal) require_temperature(m.temperature, where.str() + " on face " + name);
        require_mass_fractions(m.mass_fractions, where.str() + " on face " + name,
                               params.species.has_value());
        const PatchFaces pf = patch_faces(m, geom);
        for (int t = 0; t < 2; ++t) {
            const auto ut = static_cast<std::size_t>(t);
            const int e = pf.axis[ut];
            if (!(m.lo[ut] < m.hi[ut]) || m.lo[ut] < geom.lo[e] || m.hi[ut] > geom.hi[e]) {
                std::ostringstream os;
                os << where.str() << " on face " << name << ": the rectangle along "
                   << "xyz"[e] << " [" << m.lo[ut] << ", " << m.hi[ut]
                   << "] m must be non-empty and inside [" << geom.lo[e] << ", " << geom.hi[e]
                   << "] m";
                throw InputError(os.str());
            }
        }
        if (pf.count() == 0) {
            std::ostringstream os;
            os << where.str() << " on face " << name << ": the rectangle "
               << "xyz"[pf.axis[0]] << " [" << m.lo[0] << ", " << m.hi[0] << "] m, "
               << "xyz"[pf.axis[1]] << " [" << m.lo[1] << ", " << m.hi[1]
               << "] m contains no face centre (centres at "
               << "xyz"[pf.axis[0]] << " = " << geom.centre(pf.axis[0], 0) << " + "
               << geom.spacing(pf.axis[0]) << " i, "
               << "xyz"[pf.axis[1]] << " = " << geom.centre(pf.axis[1], 0) << " + "
               << geom.spacing(pf.axis[1]) << " j); enlarge it to hold at least one";
            throw InputError(os.str());
        }
        for (std::size_t q = 0; q < n; ++q) {
            const MassInletPatch& o = bc.mass_inlets[q];
            if (o.axis != m.axis || o.side != m.side) continue;
            const bool overlap =
                m.lo[0] < o.hi[0] && o.lo[0] < m.hi[0] && m.lo[1] < o.hi[1] && o.lo[1] < m.hi[1];
            if (overlap) {
                std::ostringstream os;
                os << where.str() << " overlaps patch " << q << " on face " << name;
                throw InputError(os.str());
            }
        }
    }
}

PatchFaces patch_faces(const MassInletPatch& p, const grid::GridGeometry& geom) {
    PatchFaces pf;
    int t = 0;
    for (int e = 0; e < 3; ++e) {
        if (e == p.axis) continue;
        const auto ut = static_cast<std::size_t>(t++);
        const int n = geom.n[static_cast<std::size_t>(e)];
        pf.axis[ut] = e;
        pf.first[ut] = n;
        pf.last[ut] = 0;
        for (int i = 0; i < n; ++i) { // centres increase with i: the hits are contiguous
            const double x = geom.centre(e, i);
            if (x >= p.lo[ut] && x < p.hi[ut]) {
                pf.first[ut] = std::min(pf.first[ut], i);
                pf.last[ut] = i + 1;
            }
        }
        pf.last[ut] = std::max(pf.last[ut], pf.first[ut]);
    }
    return pf;
}

PressureBcs pressure_bcs(const GasBoundaryConditions& bc) {
    PressureBcs p{};
    for (int d = 0; d < 3; ++d)
        for (int s : {-1, +1}) {
            const GasFaceBc& f = bc.at(d, s);
            PressureBc& out = p[static_cast<std::size_t>(d)][s < 0 ? 0 : 1];
            if (f.type == GasBcType::periodic)
                out.type = PressureBcType::periodic;
            else if (f.type == GasBcType::pressure_outlet) {
                out.type = PressureBcType::dirichlet;
                out.value = f.pressure;
            } else
                out.type = PressureBcType::neumann;
        }
    return p;
}

} // namespace pyrobed::fluid
