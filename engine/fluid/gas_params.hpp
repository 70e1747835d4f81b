#pragma once
// Parameters and boundary conditions of the gas phase (PHYSICS.md §2; docs/fluid.md). Plain
// structs: the case schema (simulation/) fills them, the solver only checks them.
//
// Boundary conditions, one per domain face (axis x/y/z, side lo/hi):
//   velocity_inlet   uniform superficial velocity U into the domain (m/s; the distributor):
//                    the face carries the mass flux ρ_f U, i.e. u_f = U / ε_f at the face;
//                    tangential velocity zero; pressure: zero normal gradient
//   pressure_outlet  p = value on the face (Pa); zero normal gradient of all velocity components
//   no_slip_wall     u = 0
//   free_slip_wall   normal u = 0, zero normal gradient of the tangential components
//   periodic         both sides of the axis, and only on the layout's periodic axes
// Mass-inlet patches sit on wall faces: a rectangle of the face (in its two tangential
// coordinates, ascending axis order) through which a given gas mass flow ṁ (kg/s) enters, e.g.
// the carrier gas of the biomass feeder. A boundary face belongs to a patch when its centre lies
// in the rectangle, lo <= x < hi. Each of the patch's N faces carries the same mass flux
// ṁ/(N A_face), so Σ ρ_f ε_f u_n A_face = ṁ exactly; the tangential velocity is zero there.
//
// Thermal model (GasModel::thermal, docs/fluid.md "Energy"): velocity inlets and mass-inlet
// patches carry the temperature of the entering gas (K; the inlet's mass flux is ρ(T_in) U);
// walls are adiabatic or at a fixed temperature; pressure outlets have zero gradient (gas that
// flows in at an outlet has the boundary cell's temperature).
#include "base/vec3.hpp"
#include "chemistry/kinetics.hpp"
#include "fluid/gas_mixture.hpp"
#include "fluid/pressure_solver.hpp"
#include "grid/grid_geometry.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pyrobed::fluid {

/// Universal gas constant, J/(kmol K) (CODATA 2018; as coupling::gas_constant).
inline constexpr double universal_gas_constant = 8314.462618;

enum class ConvectionScheme {
    upwind,  // first-order upwind
    van_leer // TVD: upwind + van Leer limited second-order correction (needs 2 ghost layers)
};

enum class GasModel {
    isothermal, // one constant temperature, uniform ρ_f
    thermal     // energy equation for T_f, ρ_f = p_thermo M / (R T_f) per cell
};

/// The transported species of the thermal gas (docs/fluid.md "Species and tar cracking"):
/// N2 (the carrier, table[0]), tar (table[1]) and permanent gas (table[2]). The state carries
/// Y_tar and Y_gas; Y_N2 = 1 − Y_tar − Y_gas. Diffusion with D(T) = D_ref (T/T_ref)^n, the same
/// for all species (PHYSICS.md §2: 1.65e-5 m²/s (T/298.2)^1.75).
struct SpeciesParams {
    std::array<GasSpecies, 3> table{};              // N2, tar, gas: M, c_p, μ, k
    double diffusivity = 0.0;                       // D_ref, m²/s (>= 0)
    double diffusivity_reference_temperature = 0.0; // T_ref of D, K (> 0)
    double diffusivity_temperature_exponent = 0.0;  // n (finite)

    /// D(T) = D_ref (T/T_ref)^n, m²/s.
    double diffusivity_at(double temperature) const {
        return diffusivity * std::pow(temperature / diffusivity_reference_temperature,
                                      diffusivity_temperature_exponent);
    }
};

/// The number of transported species (tar, gas) and their names in the state.
inline constexpr std::size_t transported_species = 2;
inline constexpr std::array<const char*, transported_species> species_field_names{"Y_tar", "Y_gas"};

struct GasParams {
    GasModel model = GasModel::isothermal;
    double viscosity = 3.58e-5;    // μ_f, Pa s
    double molar_mass = 28.013;    // M, kg/kmol
    double temperature = 773.0;    // T_f, K: isothermal the constant temperature; thermal the
                                   // initial temperature and the reference of the enthalpy
    double heat_capacity = 0.0;    // c_p, J/kg/K (thermal; > 0)
    double conductivity = 0.0;     // k_f, W/m/K (thermal; >= 0)
    double p_thermo = 101325.0;    // thermodynamic pressure of the ideal-gas law, Pa
    Vec3 gravity{0.0, 0.0, -9.81}; // m/s² (also used as a body force in verification tests)
    double dt = 1e-5;              // fluid time step Δt_f, s
    ConvectionScheme convection = ConvectionScheme::upwind;
    double cfl_max = 0.5; // convective limit for check_time_step(): Σ_d |u_d| Δt/Δx_d
    PressureSolverParams pressure{1e-10, 200, 1};
    // thermal model only: the species N2/tar/gas (absent: N2 alone, the scalars above); with
    // species, table[0] must equal the carrier's molar_mass, heat_capacity, viscosity and
    // conductivity above
    std::optional<SpeciesParams> species;
    // tar --k4--> gas in the gas phase, R = k4(T_f) ε_f ρ_f Y_tar, heat −ΔH4 R to the gas
    // (chemistry::Arrhenius sign convention: ΔH > 0 endothermic); needs species; absent: none
    std::optional<chemistry::Arrhenius> tar_cracking;

    /// Ideal-gas density ρ = p_thermo M / (R T), kg/m³.
    double density() const {
        return p_thermo * molar_mass / (universal_gas_constant * temperature);
    }
    bool thermal() const { return model == GasModel::thermal; }
};

/// The thermal condition of a wall face (thermal model).
enum class WallThermal {
    adiabatic, // zero heat flux
    fixed      // T = wall_temperature on the face (Dirichlet through the ghost cells)
};

enum class GasBcType {
    unset,
    velocity_inlet,
    pressure_outlet,
    no_slip_wall,
    free_slip_wall,
    periodic
};

struct GasFaceBc {
    GasBcType type = GasBcType::unset;
    double velocity = 0.0; // velocity_inlet: superficial velocity into the domain, m/s
    double pressure = 0.0; // pressure_outlet: p on the face, Pa
    // thermal model: velocity_inlet the temperature of the entering gas; walls with
    // thermal = fixed the wall temperature (K)
    double temperature = 0.0;
    WallThermal thermal = WallThermal::adiabatic; // walls (thermal model)
    // species: mass fractions (tar, gas) of the gas entering a velocity inlet (0: pure N2)
    std::array<double, transported_species> mass_fractions{};
};

struct MassInletPatch {
    int axis = 0;               // face normal axis (0, 1, 2)
    int side = -1;              // -1: lo face, +1: hi face
    std::array<double, 2> lo{}; // rectangle in the two other axes (ascending axis order), m
    std::array<double, 2> hi{};
    double mass_flow = 0.0;   // ṁ, kg/s into the domain through the whole patch
    double temperature = 0.0; // thermal model: temperature of the entering gas, K
    // species: mass fractions (tar, gas) of the entering gas (0: pure N2)
    std::array<double, transported_species> mass_fractions{};
};

/// The boundary faces of a patch: along the two tangential axes (ascending) the face-index
/// ranges [first[t], last[t]) whose centres lie in [lo, hi). Empty ranges: no face centre.
struct PatchFaces {
    std::array<int, 2> axis{}; // the tangential axes
    std::array<int, 2> first{}, last{};
    long long count() const {
        return static_cast<long long>(last[0] - first[0]) * (last[1] - first[1]);
    }
};
PatchFaces patch_faces(const MassInletPatch& p, const grid::GridGeometry& geom);

struct GasBoundaryConditions {
    std::array<std::array<GasFaceBc, 2>, 3> face{}; // face[axis][0 = lo, 1 = hi]
    std::vector<MassInletPatch> mass_inlets;

    GasFaceBc& at(int axis, int side) {
        return face[static_cast<std::size_t>(axis)][side < 0 ? 0 : 1];
    }
    const GasFaceBc& at(int axis, int side) const {
        return face[static_cast<std::size_t>(axis)][side < 0 ? 0 : 1];
    }
};

std::string_view gas_bc_name(GasBcType t);
/// "x-lo", "z-hi", ...
std::string face_name(int axis, int side);
bool is_wall(GasBcType t);

/// InputError naming the face (or parameter) and what is allowed: missing BCs, one-sided or
/// mismatched periodic axes (periodic = the layout's periodic axes), non-finite values, patches
/// off a wall face, outside it, covering no face centre, overlapping, or with ṁ <= 0,
/// non-positive μ, M, T, p_thermo, Δt; thermal model: non-positive c_p, negative k, inlet,
/// patch or fixed-wall temperatures not positive and finite; isothermal: a fixed thermal wall;
/// species: an isothermal gas, table entries not positive and finite (M, c_p, μ; k >= 0), a
/// carrier entry differing from the scalars, D_ref < 0, T_ref <= 0, inlet or patch mass
/// fractions outside [0, 1] or summing above 1; tar cracking without species, A <= 0, E < 0.
void validate(const GasParams& params, const GasBoundaryConditions& bc,
              const grid::GridGeometry& geom, std::array<bool, 3> periodic);

/// The pressure solver's boundary types: Dirichlet at outlets, periodic, Neumann elsewhere.
PressureBcs pressure_bcs(const GasBoundaryConditions& bc);

} // namespace pyrobed::fluid
