#include "simulation/case_schema.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace pyrobed::simulation {

namespace {

using config::Key;
using config::Presence;
using config::SectionKind;

std::string identifier_check(const toml::node& n) {
    const std::string s = *n.value_exact<std::string>();
    if (s == "wall") return "'wall' is reserved for the domain walls";
    auto alpha = [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    };
    auto alnum = [&](char c) { return alpha(c) || (c >= '0' && c <= '9') || c == '-'; };
    if (s.empty() || !alpha(s.front()) || !std::all_of(s.begin(), s.end(), alnum))
        return "a name starts with a letter or '_' and has only letters, digits, '_' and '-'";
    return "";
}

/// [[feeders]], [removal], [[removal_boxes]]: particles that enter and leave during the run
/// (docs/feeding.md).
void add_feeding_sections(config::Schema& s, const std::string& with_heat) {
    auto& feeders = s.add_section(
        "feeders",
        "Particles fed during the run through a rectangular port on a wall face (docs/feeding.md): "
        "inserted at list builds by the rank owning the candidate position, never overlapping "
        "a particle or a wall; a blocked port waits and catches up later.",
        SectionKind::array, Presence::optional);
    feeders.add(Key::string("material", "a [[materials]] name"));
    feeders.add(Key::floating("diameter_m", "m", "(0, inf)", "diameter of the fed particles"));
    feeders.add(Key::floating("mass_flow_kg_s", "kg/s", "(0, inf)",
                              "fed solid mass flow (the paper: 16.7 g/h = 4.639e-6 kg/s)"));
    feeders.add(Key::floating("temperature_k", "K", "(0, inf)", "temperature of the fed particles")
                    .required_when(with_heat));
    feeders.add(Key::enumeration("face", {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"},
                                 "the wall face holding the port; not a periodic face, and with a "
                                 "gas phase a no_slip or free_slip face"));
    feeders.add(Key::float2("lo_m", "m",
                            "lower corner of the port in the face's two other coordinates, in "
                            "axis order: (y, z) on x faces, (x, z) on y faces, (x, y) on z faces; "
                            "inside the face"));
    feeders.add(Key::float2("hi_m", "m", "upper corner of the port, above lo_m, inside the face"));
    feeders.add(Key::floating("velocity_m_s", "m/s", "[0, inf)",
                              "entry speed along the face's inward normal"));
    feeders.add(Key::floating("start_time_s", "s", "[0, inf)", "feeding starts at this time")
                    .with_default("0.0"));
    feeders.add(Key::integer("seed", "[0, 2^63)", "seed of the candidate positions in the port")
                    .with_default("1"));
    feeders.add(Key::integer("retry_every_steps", "[1, 1e9]",
                             "a blocked feeder asks for a list build again after this many steps "
                             "(it also tries at every other list build)")
                    .with_default("100"));

    auto& removal = s.add_section("removal", "Particles leaving the domain (docs/feeding.md).",
                                  SectionKind::table, Presence::optional);
    removal.add(Key::boolean("outlets",
                             "true: the gas pressure_outlet faces are open to particles (no "
                             "particle wall there) and a particle whose centre leaves through one "
                             "is removed with an exit event; needs a gas phase with a "
                             "pressure_outlet face")
                    .with_default("false"));
    auto& boxes = s.add_section("removal_boxes",
                                "Boxes that remove every particle whose centre enters them, with "
                                "an exit event (docs/feeding.md).",
                                SectionKind::array, Presence::optional);
    boxes.add(Key::float3("lo_m", "m", "lower corner of the box"));
    boxes.add(Key::float3("hi_m", "m", "upper corner of the box, above lo_m on every axis"));
}

config::Schema build_schema() {
    config::Schema s;

    auto& domain = s.add_section("domain", "The simulation box.");
    domain.add(Key::float3("lo_m", "m", "lower corner of the box"));
    domain.add(Key::float3("hi_m", "m", "upper corner of the box; hi > lo on every axis"));
    domain.add(Key::bool3("periodic", "per axis; non-periodic faces are plane walls")
                   .with_default("[false, false, false]"));
    domain.add(Key::float3("gravity_m_s2", "m/s^2", "gravitational acceleration"));

    auto& materials = s.add_section("materials", "Solid materials.", SectionKind::array);
    materials.add(Key::string("name", "identifier used by [[contact.pairs]] and [[insert]]; not "
                                      "'wall'")
                      .with_check(identifier_check));
    materials.add(Key::floating("density_kg_m3", "kg/m^3", "(0, inf)", "solid density"));
    const std::string with_heat = "heat.model = \"particles\"";
    materials.add(Key::floating("heat_capacity_j_kg_k", "J/(kg K)", "(0, inf)",
                                "specific heat capacity c_p (sand 800, cellulose 2300)")
                      .required_when(with_heat));
    materials.add(Key::floating("conductivity_w_m_k", "W/(m K)", "(0, inf)",
                                "thermal conductivity k (sand 1.0, cellulose 0.1)")
                      .required_when(with_heat));
    materials.add(Key::floating("youngs_modulus_pa", "Pa", "(0, inf)",
                                "Young's modulus E for the soft-spring correction of the contact "
                                "radius (sand 5e9, biomass 2e7)")
                      .required_when("heat.contact_conduction = \"batchelor_obrien_corrected\""));
    materials.add(Key::floating("poisson_ratio", "-", "[0, 0.5)",
                                "Poisson ratio ν for the soft-spring correction (0.3)")
                      .required_when("heat.contact_conduction = \"batchelor_obrien_corrected\""));

    s.add_section("contact",
                  "Contact laws: linear spring-dashpot with Coulomb friction (PHYSICS.md §3.1). "
                  "Every pair of materials that can meet needs a law, and every material a wall "
                  "law unless all three axes are periodic.");
    auto& pairs = s.add_section("contact.pairs",
                                "The law between two materials, or a material and the walls.",
                                SectionKind::array);
    pairs.add(Key::string2("materials", "the two materials, [\"sand\", \"glass\"], or "
                                        "[\"sand\", \"wall\"] for the walls"));
    pairs.add(Key::floating("stiffness_n_m", "N/m", "(0, inf)", "normal spring stiffness k_n"));
    pairs.add(Key::floating("restitution", "-", "(0, 1]", "normal coefficient of restitution e_n"));
    pairs.add(Key::floating("friction", "-", "[0, inf)", "Coulomb friction coefficient μ"));
    pairs.add(
        Key::floating("tangential_stiffness_ratio", "-", "(0, inf)", "k_t/k_n (MFiX uses 2/7)"));
    pairs.add(
        Key::floating("tangential_damping_ratio", "-", "[0, inf)", "η_t/η_n (MFiX uses 1/2)"));

    auto& insert = s.add_section("insert", "Initial particles.", SectionKind::array);
    insert.add(Key::enumeration("kind", {"lattice", "random", "file"},
                                "lattice: cubic lattice in a box; random: random positions in a "
                                "box; file: positions from a CSV file"));
    insert.add(Key::string("material", "a [[materials]] name"));
    insert.add(Key::floating("diameter_m", "m", "(0, inf)",
                             "particle diameter; for kind = file, of rows without a diameter"));
    insert.add(Key::float3("box_lo_m", "m", "lower corner of the box holding the particle centres")
                   .when("kind", {"lattice", "random"}));
    insert.add(Key::float3("box_hi_m", "m", "upper corner of the box holding the particle centres")
                   .when("kind", {"lattice", "random"}));
    insert.add(Key::floating("spacing_m", "m", "(0, inf)",
                             "cubic lattice spacing, at least the diameter; first centre at "
                             "box_lo_m + spacing/2")
                   .when("kind", {"lattice"}));
    insert.add(Key::integer("count", "[1, 1e9]", "number of particles").when("kind", {"random"}));
    insert.add(Key::integer("seed", "[0, 2^63)", "placement seed")
                   .with_default("1")
                   .when("kind", {"random"}));
    insert.add(Key::string("file", "CSV with x,y,z[,d] in metres, '#' starts a comment; "
                                   "relative to the case file's directory")
                   .when("kind", {"file"}));
    insert.add(Key::floating("temperature_k", "K", "(0, inf)", "initial particle temperature")
                   .required_when(with_heat));
    insert.add(Key::enumeration("velocity", {"zero", "fixed", "gaussian"}, "initial velocities")
                   .with_default("\"zero\""));
    insert.add(Key::float3("velocity_m_s", "m/s", "the initial velocity of every particle")
                   .when("velocity", {"fixed"}));
    insert.add(Key::floating("velocity_sigma_m_s", "m/s", "[0, inf)",
                             "per-component standard deviation; zero net momentum")
                   .when("velocity", {"gaussian"}));
    insert.add(Key::integer("velocity_seed", "[0, 2^63)", "seed of the gaussian velocities")
                   .with_default("12345")
                   .when("velocity", {"gaussian"}));

    add_feeding_sections(s, with_heat);

    auto& neighbor = s.add_section("neighbor", "Verlet neighbour lists.");
    neighbor.add(Key::floating("skin_m", "m", "(0, inf)",
                               "Verlet skin; lists are rebuilt when a particle moved skin/2"));
    neighbor.add(Key::integer("sort_every", "[0, 1e9]",
                              "rebuilds between spatial sorts of the particles; 0 never")
                     .with_default("20"));

    auto& time = s.add_section("time", "Time integration.");
    time.add(Key::floating("dt_s", "s", "(0, inf)", "time step"));
    time.add(Key::integer("steps", "[0, 1e15]", "number of steps"));

    auto& stability =
        s.add_section("stability", "Run-time checks.", SectionKind::table, Presence::optional);
    stability.add(Key::floating("tc_ratio_warn", "-", "(1, inf)",
                                "warn when contact time t_c / dt is below this")
                      .with_default("20.0"));
    stability.add(Key::floating("tc_ratio_error", "-", "(1, inf)",
                                "stop when t_c / dt is below this, unless allow_low_tc_ratio; "
                                "less than tc_ratio_warn")
                      .with_default("5.0"));
    stability.add(Key::boolean("allow_low_tc_ratio", "run even if t_c / dt < tc_ratio_error")
                      .with_default("false"));
    stability.add(Key::floating("overlap_warn", "-", "(0, 1)",
                                "warn when the largest overlap / smaller diameter exceeds this")
                      .with_default("0.05"));
    stability.add(Key::floating("overlap_error", "-", "(0, 1)",
                                "stop when the largest overlap / smaller diameter exceeds this; "
                                "more than overlap_warn")
                      .with_default("0.25"));
    stability.add(Key::integer("check_every", "[1, 1e9]",
                               "steps between NaN, escape and overlap "
                               "checks")
                      .with_default("100"));
    stability.add(Key::floating("min_tc_steps", "-", "[0, 1000]",
                                "contacts whose collision time is below min_tc_steps * dt get "
                                "the stiffness and damping that make it min_tc_steps * dt, "
                                "restitution kept (light particles against stiff ones); 0 off, "
                                "else at least 2")
                      .with_default("0.0"));

    auto& parallel =
        s.add_section("parallel", "Domain decomposition.", SectionKind::table, Presence::optional);
    parallel.add(Key::floating("rebalance_threshold", "-", "[1, inf)",
                               "recompute cut planes when the max/mean cost per rank exceeds "
                               "it (cost: 1 per particle + 1.25 per contact end)")
                     .with_default("1.1"));
    parallel.add(Key::integer("rebalance_check_every", "[1, 1e9]",
                              "neighbour rebuilds between load-balance checks")
                     .with_default("10"));
    parallel.add(Key::int3("ranks_per_axis", "[0, 1e6]", "ranks per axis; 0 = automatic")
                     .with_default("[0, 0, 0]"));

    auto& gas = s.add_section("gas",
                              "Gas phase and coupling (PHYSICS.md §2-3; docs/fluid.md). model = "
                              "\"none\" is a DEM-only scene.",
                              SectionKind::table, Presence::optional);
    gas.add(Key::enumeration("model", {"none", "isothermal", "thermal"},
                             "none: no gas; isothermal: volume-averaged gas at one temperature, "
                             "two-way coupled to the particles; thermal: the same with the gas "
                             "energy equation (T_f per cell, ρ_f = p M/(R T_f))")
                .with_default("\"none\""));
    const std::vector<std::string> on = {"isothermal", "thermal"};
    const std::vector<std::string> thermal = {"thermal"};
    // temperatures of inlets and patches: required with model = "thermal", not allowed
    // otherwise (the reader checks: the schema's conditions take one key)
    const std::string thermal_only = " (K; not allowed with model = \"isothermal\")";
    gas.add(Key::int3("cells", "[1, 100000]", "grid cells per axis (cell >= 1.6 d_p advised)")
                .when("model", on));
    gas.add(Key::floating("dt_s", "s", "(0, inf)",
                          "fluid time step, a whole multiple of time.dt_s (DEM sub-steps)")
                .when("model", on));
    gas.add(Key::floating("viscosity_pa_s", "Pa s", "(0, inf)", "dynamic viscosity μ_f")
                .when("model", on));
    gas.add(Key::floating("molar_mass_kg_kmol", "kg/kmol", "(0, inf)", "molar mass (N2: 28.013)")
                .when("model", on));
    gas.add(Key::floating("temperature_k", "K", "(0, inf)",
                          "gas temperature (isothermal); the initial gas temperature, uniform "
                          "(thermal)")
                .when("model", on));
    const std::string gas_heat = "gas.model = \"thermal\", or an isothermal gas that heats "
                                 "particles (heat.convection, heat.pfp_conduction)";
    gas.add(Key::floating("heat_capacity_j_kg_k", "J/kg/K", "(0, inf)",
                          "specific heat capacity c_p of the gas (N2: 1121)")
                .when("model", on)
                .required_when(gas_heat));
    gas.add(Key::floating("conductivity_w_m_k", "W/m/K", "[0, inf)",
                          "thermal conductivity k_f of the gas (N2: 0.0565)")
                .when("model", on)
                .required_when(gas_heat));
    gas.add(Key::floating("pressure_pa", "Pa", "(0, inf)",
                          "thermodynamic pressure of the ideal-gas law")
                .when("model", on));
    gas.add(Key::enumeration("drag", {"gidaspow", "wen_yu", "ergun"}, "drag law (PHYSICS.md §3.2)")
                .when("model", on));
    gas.add(Key::enumeration("convection", {"upwind", "van_leer"},
                             "convection scheme of the gas momentum (and energy, thermal)")
                .when("model", on)
                .with_default("\"upwind\""));
    gas.add(Key::floating("pressure_tolerance", "-", "(0, 1)",
                          "relative residual of the pressure solve (hypre PCG + PFMG)")
                .when("model", on)
                .with_default("1e-8"));
    gas.add(Key::integer("pressure_preconditioner_every", "[1, 1000]",
                         "fluid steps between set-ups of the PFMG preconditioner; in between "
                         "PCG keeps it and only the matrix is updated (1: every step)")
                .when("model", on)
                .with_default("10"));
    // ---- species N2/tar/gas (docs/fluid.md "Species and tar cracking") ----
    const std::vector<std::string> species_on = {"n2_tar_gas"};
    gas.add(Key::enumeration("species", {"none", "n2_tar_gas"},
                             "transported gas species: none (N2 alone) or n2_tar_gas (N2 the "
                             "carrier with the gas.* properties above, tar and permanent gas "
                             "from [gas.species_properties.tar] and [...gas], the pyrolysis "
                             "products; needs model = \"thermal\")")
                .when("model", thermal)
                .with_default("\"none\""));
    gas.add(Key::floating("diffusivity_m2_s", "m²/s", "[0, inf)",
                          "species diffusivity D_ref of D(T) = D_ref (T/T_ref)^n, all species "
                          "(PHYSICS.md §2: 1.65e-5)")
                .when("species", species_on));
    gas.add(Key::floating("diffusivity_reference_temperature_k", "K", "(0, inf)",
                          "T_ref of the species diffusivity (PHYSICS.md §2: 298.2)")
                .when("species", species_on));
    gas.add(Key::floating("diffusivity_temperature_exponent", "-", "(-inf, inf)",
                          "n of the species diffusivity (PHYSICS.md §2: 1.75)")
                .when("species", species_on));
    for (const char* face : {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"}) {
        const std::string f = face;
        gas.add(Key::enumeration(
                    f, {"no_slip", "free_slip", "velocity_inlet", "pressure_outlet", "periodic"},
                    "gas boundary condition of the " + f +
                        " face (periodic on the axes domain.periodic marks)")
                    .when("model", on));
        gas.add(Key::floating(f + "_velocity_m_s", "m/s", "[0, inf)",
                              "superficial gas velocity into the domain through the " + f + " face")
                    .when(f, {"velocity_inlet"}));
        gas.add(Key::floating(f + "_velocity_ramp_s", "s", "[0, inf)",
                              "the " + f +
                                  " inlet velocity grows linearly from 0 over this time (a gentle "
                                  "start-up); 0 = full velocity at once")
                    .when(f, {"velocity_inlet"})
                    .with_default("0.0"));
        gas.add(
            Key::floating(f + "_pressure_pa", "Pa", "(-inf, inf)", "pressure on the " + f + " face")
                .when(f, {"pressure_outlet"}));
        gas.add(Key::floating(f + "_temperature_k", "K", "(0, inf)",
                              "temperature of the gas entering through the " + f + " inlet" +
                                  thermal_only)
                    .when(f, {"velocity_inlet"})
                    .required_when("gas.model = \"thermal\""));
        for (const char* sp : {"tar", "gas"})
            gas.add(Key::floating(f + "_" + sp + "_mass_fraction", "-", "[0, 1]",
                                  std::string("mass fraction of ") +
                                      (sp[0] == 't' ? "tar" : "permanent gas") +
                                      " in the gas entering through the " + f +
                                      " inlet (gas.species = \"n2_tar_gas\"; the rest is N2)")
                        .when(f, {"velocity_inlet"})
                        .with_default("0.0"));
        gas.add(Key::enumeration(f + "_thermal", {"adiabatic", "fixed"},
                                 "thermal condition of the " + f +
                                     " wall: adiabatic (no heat flux) or fixed (at " + f +
                                     "_wall_temperature_k); fixed needs model = \"thermal\"")
                    .when(f, {"no_slip", "free_slip"})
                    .with_default("\"adiabatic\""));
        gas.add(Key::floating(f + "_wall_temperature_k", "K", "(0, inf)",
                              "temperature of the fixed-temperature " + f + " wall")
                    .when(f + "_thermal", {"fixed"}));
    }
    auto& inlets = s.add_section(
        "gas.mass_inlets",
        "Mass-inlet patches on wall faces (docs/fluid.md), e.g. a feeder's carrier gas: the mass "
        "flow enters through a rectangle of a no_slip or free_slip face, shared evenly by the "
        "gas-grid faces whose centres lie in it (lo <= centre < hi); the tangential velocity is "
        "zero on the patch. Only with model = \"isothermal\" or \"thermal\"; patches on one "
        "face must not overlap.",
        SectionKind::array, Presence::optional);
    inlets.add(Key::enumeration("face", {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"},
                                "the face holding the patch; its gas.<face> is no_slip or "
                                "free_slip"));
    inlets.add(Key::float2("lo_m", "m",
                           "lower corner of the rectangle in the face's two other coordinates, "
                           "in axis order: (y, z) on x faces, (x, z) on y faces, (x, y) on z "
                           "faces; inside the face"));
    inlets.add(Key::float2("hi_m", "m",
                           "upper corner of the rectangle, above lo_m on both axes and inside "
                           "the face; the rectangle holds at least one face centre"));
    inlets.add(Key::floating("mass_flow_kg_s", "kg/s", "(0, inf)",
                             "gas mass flow into the domain through the patch"));
    inlets.add(Key::floating("temperature_k", "K", "(0, inf)",
                             "temperature of the gas entering through the patch" + thermal_only)
                   .required_when("gas.model = \"thermal\""));
    inlets.add(Key::floating("ramp_s", "s", "[0, inf)",
                             "the mass flow grows linearly from 0 over this time (a gentle "
                             "start-up); 0 = full flow at once")
                   .with_default("0.0"));
    for (const char* sp : {"tar", "gas"})
        inlets.add(Key::floating(std::string(sp) + "_mass_fraction", "-", "[0, 1]",
                                 std::string("mass fraction of ") +
                                     (sp[0] == 't' ? "tar" : "permanent gas") +
                                     " in the entering gas (gas.species = \"n2_tar_gas\"; the "
                                     "rest is N2)")
                       .with_default("0.0"));
    s.add_section("gas.species_properties",
                  "Properties of the transported species besides the carrier N2 (whose "
                  "properties are gas.molar_mass_kg_kmol, heat_capacity_j_kg_k, viscosity_pa_s, "
                  "conductivity_w_m_k), constant (PHYSICS.md §2). Only with gas.species = "
                  "\"n2_tar_gas\".",
                  SectionKind::table, Presence::optional);
    for (const char* sp : {"tar", "gas"}) {
        const std::string req = "gas.species = \"n2_tar_gas\"";
        auto& t = s.add_section(std::string("gas.species_properties.") + sp,
                                std::string(sp[0] == 't' ? "Tar" : "Permanent (pyrolysis) gas") +
                                    " (PHYSICS.md §2: " +
                                    (sp[0] == 't' ? "100 kg/kmol, 2500 J/kg/K, 3.0e-5 Pa s, "
                                                    "0.0258 W/m/K"
                                                  : "30 kg/kmol, 1100 J/kg/K, 3.0e-5 Pa s, "
                                                    "0.0258 W/m/K") +
                                    ").",
                                SectionKind::table, Presence::optional);
        t.add(Key::floating("molar_mass_kg_kmol", "kg/kmol", "(0, inf)", "molar mass")
                  .required_when(req));
        t.add(Key::floating("heat_capacity_j_kg_k", "J/kg/K", "(0, inf)",
                            "specific heat capacity c_p")
                  .required_when(req));
        t.add(Key::floating("viscosity_pa_s", "Pa s", "(0, inf)", "dynamic viscosity")
                  .required_when(req));
        t.add(Key::floating("conductivity_w_m_k", "W/m/K", "[0, inf)", "thermal conductivity")
                  .required_when(req));
    }

    auto& heat = s.add_section("heat",
                               "Particle heat transfer (PHYSICS.md §3.4; docs/heat-transfer.md). "
                               "model = \"none\": no particle temperatures.",
                               SectionKind::table, Presence::optional);
    heat.add(Key::enumeration("model", {"none", "particles"},
                              "none: no heat transfer; particles: a temperature per particle, "
                              "heated by the mechanisms below")
                 .with_default("\"none\""));
    const std::vector<std::string> heat_on = {"particles"};
    heat.add(Key::boolean("convection", "Gunn convection between gas and particles (needs a gas "
                                        "phase; an isothermal gas is a bath at gas.temperature_k)")
                 .when("model", heat_on));
    heat.add(Key::enumeration("contact_conduction",
                              {"none", "batchelor_obrien", "batchelor_obrien_corrected"},
                              "conduction through contacts: Batchelor-O'Brien with the contact "
                              "radius of the spring's overlap, or corrected to the Hertzian "
                              "overlap of the same force (the paper's eq. 34-35)")
                 .when("model", heat_on));
    heat.add(Key::enumeration("pfp_conduction", {"none", "rong_horio"},
                              "particle-fluid-particle conduction through a gas lens (needs a gas "
                              "phase with a conductivity)")
                 .when("model", heat_on));
    const std::vector<std::string> lens = {"rong_horio"};
    heat.add(Key::floating("lens_factor", "-", "(1, 2]",
                           "gas lens radius / larger particle radius (paper: 1.04)")
                 .when("pfp_conduction", lens));
    heat.add(Key::floating("min_gap_m", "m", "(0, inf)",
                           "smallest gap s_min of the PFP integral (1e-6 m [S])")
                 .when("pfp_conduction", lens));
    heat.add(Key::integer("every_steps", "[1, 1e6]",
                          "DEM steps per conduction step; with a gas phase a divisor or a multiple "
                          "of the DEM steps per fluid step (docs/heat-transfer.md: the error of "
                          "each choice)")
                 .when("model", heat_on));
    heat.add(Key::enumeration("walls", {"adiabatic", "fixed"},
                              "the plane walls: no heat exchange, or contact conduction to walls "
                              "at wall_temperature_k")
                 .when("model", heat_on));
    const std::vector<std::string> fixed_walls = {"fixed"};
    heat.add(Key::floating("wall_temperature_k", "K", "(0, inf)", "temperature of fixed walls")
                 .when("walls", fixed_walls));
    heat.add(Key::floating("wall_conductivity_w_m_k", "W/(m K)", "(0, inf)",
                           "conductivity of the wall material (fixed walls)")
                 .when("walls", fixed_walls));

    // ---- [chemistry]: pyrolysis of one material (PHYSICS.md §3.5-3.6; docs/chemistry.md)
    auto& chem = s.add_section("chemistry",
                               "Pyrolysis of the particles of one material: the competitive "
                               "scheme cellulose -k1-> active, active -k2-> tar, active -k3-> Y "
                               "char + (1 - Y) gas, and Di Blasi's shrinkage (PHYSICS.md "
                               "§3.5-3.6; docs/chemistry.md). No physics defaults: the case "
                               "sets every constant. Needs heat.model = \"particles\".",
                               SectionKind::table, Presence::optional);
    chem.add(Key::enumeration("model", {"none", "pyrolysis"},
                              "none: no reactions; pyrolysis: the particles of "
                              "reactive_material react at their temperature")
                 .with_default("\"none\""));
    const std::vector<std::string> pyro = {"pyrolysis"};
    const std::string with_pyro = "chemistry.model = \"pyrolysis\"";
    chem.add(Key::string("reactive_material", "the [[materials]] name whose particles react "
                                              "(they start as pure cellulose)")
                 .when("model", pyro));
    chem.add(Key::floating("char_yield", "-", "[0, 1]",
                           "Y: char per mass of active cellulose converted by k3 (paper: 0.35)")
                 .when("model", pyro));
    chem.add(Key::floating("char_heat_capacity_j_kg_k", "J/(kg K)", "(0, inf)",
                           "c_p of the char in the particles (paper: 1100); a particle's heat "
                           "capacity is (cellulose + active) c_p of reactive_material + char "
                           "c_p,char")
                 .when("model", pyro));
    const auto reaction = [&](const char* name, const std::string& doc) {
        auto& r = s.add_section(std::string("chemistry.") + name, doc, SectionKind::table,
                                Presence::optional);
        r.add(Key::floating("pre_exponential_per_s", "1/s", "(0, inf)",
                            "A of k = A exp(-E/(R T)), R = 8.314 J/mol/K")
                  .required_when(with_pyro));
        r.add(Key::floating("activation_energy_j_mol", "J/mol", "[0, inf)", "E")
                  .required_when(with_pyro));
        r.add(Key::floating("enthalpy_j_kg", "J/kg", "(-inf, inf)",
                            "ΔH per kg of reactant converted, > 0 endothermic")
                  .required_when(with_pyro));
    };
    reaction("primary", "k1: cellulose -> active (paper: 2.8e19 1/s, 242.4e3 J/mol, 0 J/kg).");
    reaction("tar", "k2: active -> tar (paper: 3.28e14 1/s, 196.5e3 J/mol, 255e3 J/kg).");
    reaction("char_gas", "k3: active -> Y char + (1 - Y) gas (paper: 1.3e10 1/s, 150.5e3 J/mol, "
                         "-20e3 J/kg).");
    reaction("tar_cracking", "k4: tar -> gas in the gas phase (paper: 4.28e6 1/s, 108e3 J/mol, "
                             "-42e3 J/kg); optional, read into the case for the gas phase.");
    auto& shr = s.add_section("chemistry.shrinkage",
                              "Di Blasi's volume law (PHYSICS.md §3.6): either pattern = 1..4 "
                              "(the paper's presets) or all five values alpha, beta, gamma, "
                              "solid_fraction, pore_fraction (solid + pore = 1).",
                              SectionKind::table, Presence::optional);
    shr.add(Key::integer("pattern", "[1, 4]",
                         "1 constant size, 2 strong shrinkage, 3 medium, 4 constant density")
                .required_when(with_pyro + ", unless the five values are given"));
    for (const auto& [name, doc] : std::vector<std::pair<const char*, const char*>>{
             {"alpha", "α: char solid volume per unit wood solid volume and mass fraction"},
             {"beta", "β: fraction of the initial pores kept as the wood converts"},
             {"gamma", "γ: fraction of the vanished solid volume that becomes pore"},
             {"solid_fraction", "V_w0/V_0: initial solid volume fraction"},
             {"pore_fraction", "V_gi/V_0: initial pore volume fraction"}})
        shr.add(Key::floating(name, "-", "[0, 1]", doc)
                    .required_when(with_pyro + ", unless pattern is given"));

    auto& output = s.add_section("output", "Output.", SectionKind::table, Presence::optional);
    output.add(Key::integer("thermo_every", "[1, 1e15]", "steps between thermo lines")
                   .with_default("1000"));
    output.add(Key::integer("vtk_every", "[0, 1e15]",
                            "steps between VTK particle files (vtk/particles.pvd); 0 = none")
                   .with_default("0"));
    output.add(Key::floating("status_every_s", "s", "(0, inf)",
                             "wall-clock seconds between live/status.json updates")
                   .with_default("5.0"));

    auto& ckpt = s.add_section("checkpoint", "Checkpoints (RUN/checkpoints/, HDF5).",
                               SectionKind::table, Presence::optional);
    ckpt.add(Key::integer("every_steps", "[0, 1e15]", "steps between checkpoints; 0 = none")
                 .with_default("0"));
    ckpt.add(Key::floating("every_hours", "h", "[0, inf)",
                           "wall-clock hours between checkpoints; 0 = none")
                 .with_default("1.0"));
    ckpt.add(Key::integer("keep", "[1, 1000]", "newest checkpoints kept").with_default("3"));

    auto& an = s.add_section("analysis", "In-situ analysis (RUN/analysis/).", SectionKind::table,
                             Presence::optional);
    an.add(Key::integer("sample_every", "[1, 1e9]", "steps between particle samples")
               .with_default("100"));
    an.add(Key::integer("window_steps", "[1, 1e15]",
                        "averaging window of profiles and histograms, a multiple of "
                        "sample_every")
               .with_default("10000"));
    an.add(Key::integer("height_bins", "[1, 100000]",
                        "bins of the profiles vs height (over the domain height)")
               .with_default("40"));
    an.add(Key::integer("speed_bins", "[1, 100000]", "bins of the particle speed histogram")
               .with_default("40"));
    an.add(Key::floating("speed_max_m_s", "m/s", "(0, inf)",
                         "upper end of the speed histogram (faster particles are counted as "
                         "overflow)")
               .with_default("1.0"));
    an.add(Key::floating("bed_surface_solid_fraction", "-", "(0, 1)",
                         "bed_height task (gas scenes): the bed surface is where the layer-mean "
                         "solid fraction falls below this")
               .with_default("0.1"));
    an.add(Key::integer("age_bins", "[1, 100000]",
                        "residence_profile task (reacting particles): bins of the age t - "
                        "birth_time on [0, age_max_s)")
               .with_default("40"));
    an.add(Key::floating("age_max_s", "s", "(0, inf)",
                         "residence_profile task: upper end of the age bins (older particles in "
                         "an overflow bin)")
               .with_default("4.0"));
    an.add(Key::integer("rtd_bins", "[1, 100000]",
                        "residence_time_distribution task (scenes with feeders or removal): "
                        "bins of the residence time at exit on [0, rtd_max_s)")
               .with_default("50"));
    an.add(Key::floating("rtd_max_s", "s", "(0, inf)",
                         "residence_time_distribution task: upper end of the bins (longer "
                         "residence in an overflow bin)")
               .with_default("10.0"));
    an.add(Key::string_list("tasks",
                            "the analysis tasks to run, by name (docs/insitu.md, \"Tasks\"); [] "
                            "runs the scene's default set, and \"default\" in the list stands "
                            "for it: [\"default\", \"exits\"] adds a task to it")
               .with_default("[]"));
    an.add(Key::floating("dense_bed_height_m", "m", "(0, inf)",
                         "dense_bed_residence and dense_bed_escapes tasks (scenes with feeders "
                         "or removal): the height of the dense bed's surface; a particle has "
                         "left the dense bed when its centre first rises above it (the particle "
                         "field dense_bed_exit_time); no default: unset, the field and the "
                         "tasks are absent")
               .required_when("dense_bed_residence is wanted (no default)"));
    an.add(Key::integer("position_bins", "[1, 100000]",
                        "exit_position_residence task (scenes with feeders or removal): bins "
                        "of the exit x across the domain, and of the feed position across the "
                        "feeders' ports")
               .with_default("20"));
    an.add(Key::integer("position_rt_bins", "[1, 100000]",
                        "exit_position_residence task: bins of the residence time at exit on "
                        "[0, rtd_max_s) in its 2D histograms (longer residence in an overflow "
                        "bin)")
               .with_default("10"));
    an.add(Key::enumeration("feed_position_axis", {"auto", "x", "y", "z"},
                            "exit_position_residence task: the axis of the feed position it bins "
                            "the residence against (bins over the feeders' ports along it); "
                            "auto: the first of x, z, y that no feeder's face is normal to (a "
                            "side-fed bed: z, a bottom-fed one: x)")
               .with_default("\"auto\""));
    an.add(Key::integer("max_in_flight", "[1, 1000]",
                        "record batches a simulation rank may have in flight to its analysis "
                        "rank before it waits")
               .with_default("4"));

    return s;
}

Vec3 vec3(const std::array<double, 3>& a) {
    return {a[0], a[1], a[2]};
}

const char* axis_name(int d) {
    return d == 0 ? "x" : (d == 1 ? "y" : "z");
}

std::string num(double v) {
    return config::format_float(v);
}

const toml::table& sub_table(const toml::table& t, std::string_view key) {
    const toml::table* r = t.get_as<toml::table>(key);
    if (!r) throw InternalError("case: validated section '" + std::string(key) + "' is absent");
    return *r;
}

std::string quoted_list(const std::string& a, const std::string& b) {
    return "[\"" + a + "\", \"" + b + "\"]";
}

/// Cross-checks between sections, and conversion to Case. Runs on a schema-valid document.
class Builder {
public:
    explicit Builder(const config::Document& doc)
        : doc_(doc)
        , root_(doc.table()) {}

    Case build() {
        Case c;
        c.file = doc_.source_name();
        domain(c);
        materials(c);
        pairs(c);
        inserts(c);
        feeders(c);
        coverage(c);
        others(c);
        removal(c);
        errors_.throw_if_any();
        return c;
    }

private:
    void error(const toml::node& at, const std::string& msg, const toml::node* fallback = nullptr) {
        doc_.add_error(errors_, at, msg, fallback);
    }

    void domain(Case& c) {
        const toml::table& d = sub_table(root_, "domain");
        c.domain.lo_m = vec3(config::get_float3(d, "lo_m"));
        c.domain.hi_m = vec3(config::get_float3(d, "hi_m"));
        c.domain.periodic = config::get_bool3(d, "periodic");
        c.domain.gravity_m_s2 = vec3(config::get_float3(d, "gravity_m_s2"));
        for (int a = 0; a < 3; ++a) {
            if (!(c.domain.hi_m[a] > c.domain.lo_m[a])) {
                error(*d.get("hi_m"),
                      "domain.hi_m = " + config::format_value(*d.get("hi_m")) +
                          " (m) must exceed domain.lo_m = " + config::format_value(*d.get("lo_m")) +
                          " on every axis; " + axis_name(a) + ": " + num(c.domain.hi_m[a]) +
                          " <= " + num(c.domain.lo_m[a]),
                      &d);
                domain_ok_ = false;
                break;
            }
        }
    }

    void materials(Case& c) {
        const auto tables = config::get_tables(root_, "materials");
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            particles::Material m;
            m.name = config::get_string(t, "name");
            m.density_kg_m3 = config::get_float(t, "density_kg_m3");
            auto it = material_node_.find(m.name);
            if (it != material_node_.end()) {
                error(*t.get("name"), "materials[" + std::to_string(i) + "].name = \"" + m.name +
                                          "\" is a duplicate; first defined at " +
                                          doc_.where(*it->second));
            } else {
                material_node_[m.name] = t.get("name");
                material_names_.push_back(m.name);
            }
            c.materials.push_back(std::move(m));
        }
    }

    bool known_material(const std::string& name) const { return material_node_.count(name) > 0; }

    void pairs(Case& c) {
        const toml::table& contact = sub_table(root_, "contact");
        const auto tables = config::get_tables(contact, "pairs");
        std::vector<std::string> with_wall = material_names_;
        with_wall.push_back("wall");
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            const std::string path = "contact.pairs[" + std::to_string(i) + "]";
            const auto names = config::get_string2(t, "materials");
            const toml::array& arr = *t.get("materials")->as_array();
            contact::PairLaw law;
            law.material_a = names[0];
            law.material_b = names[1];
            law.stiffness_n_m = config::get_float(t, "stiffness_n_m");
            law.restitution = config::get_float(t, "restitution");
            law.friction = config::get_float(t, "friction");
            law.tangential_stiffness_ratio = config::get_float(t, "tangential_stiffness_ratio");
            law.tangential_damping_ratio = config::get_float(t, "tangential_damping_ratio");
            law.where = doc_.where(t);
            bool ok = true;
            for (int j = 0; j < 2; ++j) {
                const std::string shown =
                    path + ".materials[" + std::to_string(j) + "] = \"" + names[j] + "\"";
                if (names[j] == "wall" && j == 0) {
                    error(*arr.get(0), shown + ": 'wall' may only be the second entry, e.g. " +
                                           quoted_list(names[1], "wall"));
                    ok = false;
                } else if (names[j] != "wall" && !known_material(names[j])) {
                    error(*arr.get(j),
                          shown + " is not a material in [[materials]]" +
                              config::did_you_mean(names[j], j == 0 ? material_names_ : with_wall));
                    ok = false;
                }
            }
            pairs_ok_ = pairs_ok_ && ok;
            if (ok) {
                const auto key = std::minmax(names[0], names[1]);
                auto it = pair_node_.find(key);
                if (it != pair_node_.end()) {
                    error(*t.get("materials"),
                          path + ".materials = " + config::format_value(*t.get("materials")) +
                              " repeats the law at " + doc_.where(*it->second));
                } else {
                    pair_node_[key] = &t;
                }
            }
            c.contact_pairs.push_back(std::move(law));
        }
    }

    void inserts(Case& c) {
        const auto tables = config::get_tables(root_, "insert");
        const std::filesystem::path base = std::filesystem::path(doc_.source_name()).parent_path();
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            const std::string path = "insert[" + std::to_string(i) + "]";
            particles::InsertRegion r;
            const std::string kind = config::get_string(t, "kind");
            r.kind = kind == "lattice"  ? particles::InsertRegion::Kind::lattice
                     : kind == "random" ? particles::InsertRegion::Kind::random
                                        : particles::InsertRegion::Kind::file;
            r.material = config::get_string(t, "material");
            r.diameter_m = config::get_float(t, "diameter_m");
            r.where = doc_.where(t);
            if (!known_material(r.material)) {
                error(*t.get("material"), path + ".material = \"" + r.material +
                                              "\" is not a material in [[materials]]" +
                                              config::did_you_mean(r.material, material_names_));
            } else {
                used_.push_back({r.material, &t, i, path});
            }
            if (kind == "lattice" || kind == "random") {
                r.lo_m = vec3(config::get_float3(t, "box_lo_m"));
                r.hi_m = vec3(config::get_float3(t, "box_hi_m"));
                box_checks(c, t, path, r);
            }
            if (kind == "lattice") {
                r.spacing_m = config::get_float(t, "spacing_m");
                if (r.spacing_m < r.diameter_m)
                    error(*t.get("spacing_m"),
                          path + ".spacing_m = " + config::format_value(*t.get("spacing_m")) +
                              " (m) is smaller than " + path +
                              ".diameter_m = " + config::format_value(*t.get("diameter_m")) +
                              "; lattice particles would overlap");
            }
            if (kind == "random") {
                r.count = config::get_int(t, "count");
                r.seed = static_cast<std::uint64_t>(config::get_int(t, "seed"));
            }
            if (kind == "file") {
                const std::string given = config::get_string(t, "file");
                std::filesystem::path p(given);
                if (p.is_relative() && !base.empty()) p = (base / p).lexically_normal();
                r.file = p.string();
                std::error_code ec;
                if (!std::filesystem::is_regular_file(p, ec))
                    error(*t.get("file"),
                          path + ".file = \"" + given + "\" is not a readable file" +
                              (r.file != given ? " (resolved to " + r.file + ")" : std::string()));
            }
            const std::string velocity = config::get_string(t, "velocity");
            r.velocity.seed = 12345;
            if (velocity == "zero") {
                r.velocity.kind = particles::VelocityInit::Kind::zero;
            } else if (velocity == "fixed") {
                r.velocity.kind = particles::VelocityInit::Kind::fixed;
                r.velocity.fixed_m_s = vec3(config::get_float3(t, "velocity_m_s"));
            } else {
                r.velocity.kind = particles::VelocityInit::Kind::gaussian;
                r.velocity.sigma_m_s = config::get_float(t, "velocity_sigma_m_s");
                r.velocity.seed = static_cast<std::uint64_t>(config::get_int(t, "velocity_seed"));
            }
            c.inserts.push_back(std::move(r));
        }
    }

    void box_checks(const Case& c, const toml::table& t, const std::string& path,
                    const particles::InsertRegion& r) {
        const toml::node& lo = *t.get("box_lo_m");
        const toml::node& hi = *t.get("box_hi_m");
        for (int a = 0; a < 3; ++a) {
            if (!(r.hi_m[a] > r.lo_m[a])) {
                error(hi, path + ".box_hi_m = " + config::format_value(hi) + " (m) must exceed " +
                              path + ".box_lo_m = " + config::format_value(lo) +
                              " on every axis; " + axis_name(a) + ": " + num(r.hi_m[a]) +
                              " <= " + num(r.lo_m[a]));
                return;
            }
        }
        if (!domain_ok_) return;
        for (int a = 0; a < 3; ++a) {
            if (r.lo_m[a] < c.domain.lo_m[a]) {
                error(lo, path + ".box_lo_m = " + config::format_value(lo) +
                              " (m) is outside the domain; " + axis_name(a) + ": " +
                              num(r.lo_m[a]) + " < domain.lo_m " + num(c.domain.lo_m[a]));
                return;
            }
        }
        for (int a = 0; a < 3; ++a) {
            if (r.hi_m[a] > c.domain.hi_m[a]) {
                error(hi, path + ".box_hi_m = " + config::format_value(hi) +
                              " (m) is outside the domain; " + axis_name(a) + ": " +
                              num(r.hi_m[a]) + " > domain.hi_m " + num(c.domain.hi_m[a]));
                return;
            }
        }
    }

    /// Every pair of used materials needs a law; every used material a wall law unless fully
    /// periodic. Reported at the insert that first uses the later material.
    void coverage(const Case& c) {
        if (!pairs_ok_) return;        // a misnamed law would be reported again as missing
        std::vector<const Use*> first; // first use of each material, in insert order
        for (const Use& u : used_) {
            if (std::none_of(first.begin(), first.end(),
                             [&](const Use* f) { return f->material == u.material; }))
                first.push_back(&u);
        }
        const bool all_periodic =
            c.domain.periodic[0] && c.domain.periodic[1] && c.domain.periodic[2];
        for (std::size_t j = 0; j < first.size(); ++j) {
            const Use& u = *first[j];
            const std::string at = u.path + " uses material '" + u.material + "': ";
            for (std::size_t i = 0; i <= j; ++i) {
                const std::string& other = first[i]->material;
                if (pair_node_.count(std::minmax(other, u.material))) continue;
                const std::string between =
                    i == j ? "between '" + u.material + "' particles"
                           : "between materials '" + other + "' and '" + u.material + "'";
                error(*u.table, at + "no contact law " + between +
                                    "; add a [[contact.pairs]] with materials = " +
                                    quoted_list(other, u.material));
            }
            if (!all_periodic && !pair_node_.count(std::minmax(u.material, std::string("wall"))))
                error(*u.table, at +
                                    "no wall contact law; add a [[contact.pairs]] with "
                                    "materials = " +
                                    quoted_list(u.material, "wall") +
                                    ", or make all three axes periodic");
        }
    }

    void others(Case& c) {
        const toml::table& n = sub_table(root_, "neighbor");
        c.neighbor.skin_m = config::get_float(n, "skin_m");
        c.neighbor.sort_every = config::get_int(n, "sort_every");

        const toml::table& t = sub_table(root_, "time");
        c.time.dt_s = config::get_float(t, "dt_s");
        c.time.steps = config::get_int(t, "steps");

        const toml::table& s = sub_table(root_, "stability");
        c.stability.tc_ratio_warn = config::get_float(s, "tc_ratio_warn");
        c.stability.tc_ratio_error = config::get_float(s, "tc_ratio_error");
        c.stability.allow_low_tc_ratio = config::get_bool(s, "allow_low_tc_ratio");
        c.stability.overlap_warn = config::get_float(s, "overlap_warn");
        c.stability.overlap_error = config::get_float(s, "overlap_error");
        c.stability.check_every = config::get_int(s, "check_every");
        c.stability.min_tc_steps = config::get_float(s, "min_tc_steps");
        if (!(c.stability.tc_ratio_error < c.stability.tc_ratio_warn))
            error(*s.get("tc_ratio_error"),
                  "stability.tc_ratio_error = " + config::format_value(*s.get("tc_ratio_error")) +
                      " (-) must be smaller than stability.tc_ratio_warn = " +
                      config::format_value(*s.get("tc_ratio_warn")),
                  s.get("tc_ratio_warn"));
        if (c.stability.min_tc_steps > 0 && c.stability.min_tc_steps < 2)
            error(*s.get("min_tc_steps"),
                  "stability.min_tc_steps = " + config::format_value(*s.get("min_tc_steps")) +
                      " (-) must be 0 (off) or at least 2: velocity Verlet is unstable for "
                      "t_c / dt below pi / 2 (10 keeps restitution within ~1 %)");
        if (!(c.stability.overlap_warn < c.stability.overlap_error))
            error(*s.get("overlap_error"),
                  "stability.overlap_error = " + config::format_value(*s.get("overlap_error")) +
                      " (-) must be larger than stability.overlap_warn = " +
                      config::format_value(*s.get("overlap_warn")),
                  s.get("overlap_warn"));

        const toml::table& p = sub_table(root_, "parallel");
        c.parallel.rebalance_threshold = config::get_float(p, "rebalance_threshold");
        c.parallel.rebalance_check_every = config::get_int(p, "rebalance_check_every");
        const auto ranks = config::get_int3(p, "ranks_per_axis");
        for (int a = 0; a < 3; ++a) c.parallel.ranks_per_axis[a] = static_cast<int>(ranks[a]);

        const toml::table& o = sub_table(root_, "output");
        c.output.thermo_every = config::get_int(o, "thermo_every");
        c.output.vtk_every = config::get_int(o, "vtk_every");
        c.output.status_every_s = config::get_float(o, "status_every_s");

        gas(c);
        heat(c);
        chemistry(c);

        const toml::table& ck = sub_table(root_, "checkpoint");
        c.checkpoint.every_steps = config::get_int(ck, "every_steps");
        c.checkpoint.every_hours = config::get_float(ck, "every_hours");
        c.checkpoint.keep = static_cast<int>(config::get_int(ck, "keep"));

        const toml::table& an = sub_table(root_, "analysis");
        auto& a = c.analysis;
        a.sample_every = config::get_int(an, "sample_every");
        a.window_steps = config::get_int(an, "window_steps");
        a.height_bins = static_cast<int>(config::get_int(an, "height_bins"));
        a.speed_bins = static_cast<int>(config::get_int(an, "speed_bins"));
        a.speed_max_m_s = config::get_float(an, "speed_max_m_s");
        a.max_in_flight = static_cast<int>(config::get_int(an, "max_in_flight"));
        a.bed_surface_solid_fraction = config::get_float(an, "bed_surface_solid_fraction");
        a.age_bins = static_cast<int>(config::get_int(an, "age_bins"));
        a.age_max_s = config::get_float(an, "age_max_s");
        a.rtd_bins = static_cast<int>(config::get_int(an, "rtd_bins"));
        a.rtd_max_s = config::get_float(an, "rtd_max_s");
        a.tasks = config::get_string_list(an, "tasks");
        // where each name was written, for the analysis layer's messages (it knows the names)
        const toml::array& names = *an.get("tasks")->as_array();
        for (std::size_t i = 0; i < names.size(); ++i)
            a.tasks_where.push_back(doc_.where(*names.get(i), an.get("tasks")));
        if (const toml::node* h = an.get("dense_bed_height_m"))
            a.dense_bed_height_m = *h->value<double>();
        a.position_bins = static_cast<int>(config::get_int(an, "position_bins"));
        a.position_rt_bins = static_cast<int>(config::get_int(an, "position_rt_bins"));
        a.feed_position_axis = config::get_string(an, "feed_position_axis");
        if (a.window_steps % a.sample_every != 0)
            error(*an.get("window_steps"),
                  "analysis.window_steps = " + config::format_value(*an.get("window_steps")) +
                      " must be a multiple of analysis.sample_every = " +
                      config::format_value(*an.get("sample_every")),
                  an.get("sample_every"));
    }

    /// A key required by [heat] in another section: its value, or an error at the table.
    double required_by_heat(const toml::table& t, const std::string& path, const char* key,
                            const char* unit, const char* range, const std::string& why) {
        if (const toml::node* v = t.get(key)) return *v->value<double>();
        error(t, "missing required key '" + path + "." + key + "' (" + unit + ", allowed " + range +
                     ") for " + why);
        return 0.0;
    }

    void heat(Case& c) {
        const toml::table& t = sub_table(root_, "heat");
        auto& h = c.heat;
        h.enabled = config::get_string(t, "model") == "particles";
        const auto mats = config::get_tables(root_, "materials");
        const auto ins = config::get_tables(root_, "insert");
        if (!h.enabled) {
            // thermal keys elsewhere would be silently ignored: say so
            const auto unused = [&](const toml::table& tab, const std::string& path,
                                    const char* key) {
                if (const toml::node* v = tab.get(key))
                    error(*v, path + "." + key + " = " + config::format_value(*v) +
                                  " has no effect: the scene has no heat transfer (heat.model = "
                                  "\"none\"); remove it or set heat.model = \"particles\"");
            };
            for (std::size_t i = 0; i < mats.size(); ++i)
                for (const char* k : {"heat_capacity_j_kg_k", "conductivity_w_m_k",
                                      "youngs_modulus_pa", "poisson_ratio"})
                    unused(*mats[i], "materials[" + std::to_string(i) + "]", k);
            for (std::size_t i = 0; i < ins.size(); ++i)
                unused(*ins[i], "insert[" + std::to_string(i) + "]", "temperature_k");
            return;
        }
        h.convection = config::get_bool(t, "convection");
        const std::string contact = config::get_string(t, "contact_conduction");
        h.contact = contact == "none" ? thermal::ContactConduction::none
                    : contact == "batchelor_obrien"
                        ? thermal::ContactConduction::batchelor_obrien
                        : thermal::ContactConduction::batchelor_obrien_corrected;
        h.pfp = config::get_string(t, "pfp_conduction") == "rong_horio";
        if (h.pfp) {
            h.lens_factor = config::get_float(t, "lens_factor");
            h.min_gap_m = config::get_float(t, "min_gap_m");
        }
        h.every_steps = config::get_int(t, "every_steps");
        h.walls = config::get_string(t, "walls") == "fixed" ? thermal::WallThermal::fixed
                                                            : thermal::WallThermal::adiabatic;
        if (h.walls == thermal::WallThermal::fixed) {
            h.wall_temperature_k = config::get_float(t, "wall_temperature_k");
            h.wall_conductivity_w_m_k = config::get_float(t, "wall_conductivity_w_m_k");
        }
        const std::string why = "heat.model = \"particles\"";
        const bool corrected = h.contact == thermal::ContactConduction::batchelor_obrien_corrected;
        for (std::size_t i = 0; i < mats.size(); ++i) {
            const toml::table& m = *mats[i];
            const std::string path = "materials[" + std::to_string(i) + "]";
            thermal::ThermalMaterial tm;
            tm.heat_capacity =
                required_by_heat(m, path, "heat_capacity_j_kg_k", "J/(kg K)", "(0, inf)", why);
            tm.conductivity =
                required_by_heat(m, path, "conductivity_w_m_k", "W/(m K)", "(0, inf)", why);
            if (corrected) {
                const std::string c2 = "heat.contact_conduction = \"batchelor_obrien_corrected\"";
                tm.youngs_modulus =
                    required_by_heat(m, path, "youngs_modulus_pa", "Pa", "(0, inf)", c2);
                tm.poisson_ratio = required_by_heat(m, path, "poisson_ratio", "-", "[0, 0.5)", c2);
            }
            h.materials.push_back(tm);
        }
        for (std::size_t i = 0; i < ins.size(); ++i)
            h.insert_temperature_k.push_back(
                required_by_heat(*ins[i], "insert[" + std::to_string(i) + "]", "temperature_k", "K",
                                 "(0, inf)", why));
        if ((h.convection || h.pfp) && !c.gas.enabled)
            error(*t.get(h.convection ? "convection" : "pfp_conduction"),
                  std::string("heat.") +
                      (h.convection ? "convection = true" : "pfp_conduction = \"rong_horio\"") +
                      " needs a gas phase (gas.model = \"isothermal\" or \"thermal\")");
        if (c.gas.enabled && !c.gas.params.thermal() && (h.convection || h.pfp)) {
            const toml::table& g = sub_table(root_, "gas");
            const std::string w = std::string("heat.") +
                                  (h.convection ? "convection = true" : "pfp_conduction") +
                                  " with an isothermal gas (a bath)";
            if (h.convection && !g.get("heat_capacity_j_kg_k"))
                required_by_heat(g, "gas", "heat_capacity_j_kg_k", "J/kg/K", "(0, inf)", w);
            if (!g.get("conductivity_w_m_k"))
                required_by_heat(g, "gas", "conductivity_w_m_k", "W/m/K", "[0, inf)", w);
        }
        if (h.pfp && c.gas.enabled && !(c.gas.params.conductivity > 0))
            error(*t.get("pfp_conduction"),
                  "heat.pfp_conduction = \"rong_horio\" conducts through the gas, whose "
                  "conductivity gas.conductivity_w_m_k is 0 W/m/K");
        if (c.gas.enabled && c.gas.substeps % h.every_steps != 0 &&
            h.every_steps % c.gas.substeps != 0)
            error(*t.get("every_steps"),
                  "heat.every_steps = " + std::to_string(h.every_steps) +
                      " must divide the DEM steps per fluid step or be a multiple of them (" +
                      std::to_string(c.gas.substeps) + " = gas.dt_s / time.dt_s)");
    }

    void chemistry(Case& c) {
        const toml::table& t = sub_table(root_, "chemistry");
        auto& ch = c.chemistry;
        ch.enabled = config::get_string(t, "model") == "pyrolysis";
        const char* subs[] = {"primary", "tar", "char_gas", "tar_cracking", "shrinkage"};
        if (!ch.enabled) {
            for (const char* n : subs)
                if (const toml::node* v = t.get(n); v && v->is_table() && !v->as_table()->empty())
                    error(*v, std::string("[chemistry.") + n +
                                  "] has no effect: chemistry.model = \"none\"; remove it or "
                                  "set chemistry.model = \"pyrolysis\"");
            return;
        }
        const std::string why = "chemistry.model = \"pyrolysis\"";
        ch.reactive_material = config::get_string(t, "reactive_material");
        if (!known_material(ch.reactive_material)) {
            error(*t.get("reactive_material"),
                  "chemistry.reactive_material = \"" + ch.reactive_material +
                      "\" is not a material in [[materials]]" +
                      config::did_you_mean(ch.reactive_material, material_names_));
        } else {
            ch.material = static_cast<int>(
                std::find(material_names_.begin(), material_names_.end(), ch.reactive_material) -
                material_names_.begin());
        }
        if (!c.heat.enabled)
            error(*t.get("model"),
                  "chemistry.model = \"pyrolysis\" needs heat.model = \"particles\": the "
                  "rates depend on the particle temperature and the reaction heat changes it");
        ch.kinetics.char_yield = config::get_float(t, "char_yield");
        ch.char_heat_capacity = config::get_float(t, "char_heat_capacity_j_kg_k");
        const auto reaction = [&](const char* name,
                                  bool required) -> std::optional<chemistry::Arrhenius> {
            const toml::table& r = sub_table(t, name);
            if (!required && r.empty()) return std::nullopt;
            const std::string path = std::string("chemistry.") + name;
            chemistry::Arrhenius a{};
            a.pre_exponential_per_s =
                required_by_heat(r, path, "pre_exponential_per_s", "1/s", "(0, inf)", why);
            a.activation_energy_j_per_mol =
                required_by_heat(r, path, "activation_energy_j_mol", "J/mol", "[0, inf)", why);
            a.enthalpy_j_per_kg =
                required_by_heat(r, path, "enthalpy_j_kg", "J/kg", "(-inf, inf)", why);
            return a;
        };
        ch.kinetics.primary = reaction("primary", true).value_or(chemistry::Arrhenius{});
        ch.kinetics.tar = reaction("tar", true).value_or(chemistry::Arrhenius{});
        ch.kinetics.char_gas = reaction("char_gas", true).value_or(chemistry::Arrhenius{});
        ch.tar_cracking = reaction("tar_cracking", false);

        const toml::table& s = sub_table(t, "shrinkage");
        const char* values[] = {"alpha", "beta", "gamma", "solid_fraction", "pore_fraction"};
        int given = 0;
        for (const char* k : values) given += s.get(k) ? 1 : 0;
        if (const toml::node* pat = s.get("pattern")) {
            if (given > 0)
                error(*pat, "chemistry.shrinkage.pattern = " + config::format_value(*pat) +
                                " and explicit shrinkage values are both given: choose the "
                                "preset or the five values alpha, beta, gamma, solid_fraction, "
                                "pore_fraction");
            ch.shrinkage_preset = static_cast<int>(config::get_int(s, "pattern"));
            ch.shrinkage = chemistry::shrinkage_pattern(ch.shrinkage_preset);
        } else if (given == 0) {
            error(s.empty() ? t : s,
                  "missing [chemistry.shrinkage]: pattern = 1..4 (1 constant size, 2 strong "
                  "shrinkage, 3 medium, 4 constant density) or the five values alpha, beta, "
                  "gamma, solid_fraction, pore_fraction in [0, 1], for " +
                      why);
        } else {
            const std::string path = "chemistry.shrinkage";
            auto& p = ch.shrinkage;
            p.alpha = required_by_heat(s, path, "alpha", "-", "[0, 1]", why);
            p.beta = required_by_heat(s, path, "beta", "-", "[0, 1]", why);
            p.gamma = required_by_heat(s, path, "gamma", "-", "[0, 1]", why);
            p.solid_fraction = required_by_heat(s, path, "solid_fraction", "-", "[0, 1]", why);
            p.pore_fraction = required_by_heat(s, path, "pore_fraction", "-", "[0, 1]", why);
            if (given == 5 && !(std::abs(p.solid_fraction + p.pore_fraction - 1.0) <= 1e-12))
                error(*s.get("pore_fraction"),
                      "chemistry.shrinkage.solid_fraction + pore_fraction = " +
                          num(p.solid_fraction + p.pore_fraction) +
                          ": the two are fractions of the initial volume and must sum to 1");
        }
        if (c.gas.enabled) {
            // the released tar and gas are species of the gas: their properties (c_p of the
            // enthalpy they carry in) are the gas's species table, and k4 cracks the tar there
            if (!c.gas.params.species)
                error(*t.get("model"),
                      "chemistry.model = \"pyrolysis\" in a scene with a gas needs "
                      "gas.model = \"thermal\" with gas.species = \"n2_tar_gas\": the particles "
                      "release tar and permanent gas into it");
            ch.tar_heat_capacity = c.gas.params.species->table[1].heat_capacity;
            ch.gas_heat_capacity = c.gas.params.species->table[2].heat_capacity;
            c.gas.params.tar_cracking = ch.tar_cracking;
        }
    }

    void gas(Case& c) {
        const toml::table& t = sub_table(root_, "gas");
        if (config::get_string(t, "model") == "none") {
            const auto inlets = config::get_tables(t, "mass_inlets");
            if (!inlets.empty())
                error(*inlets[0], "[[gas.mass_inlets]] needs gas.model = \"isothermal\" or "
                                  "\"thermal\" (the gas model is \"none\")");
            return;
        }
        auto& g = c.gas;
        g.enabled = true;
        const auto cells = config::get_int3(t, "cells");
        for (int a = 0; a < 3; ++a)
            g.cells[static_cast<std::size_t>(a)] = static_cast<int>(cells[a]);
        auto& q = g.params;
        q.dt = config::get_float(t, "dt_s");
        q.viscosity = config::get_float(t, "viscosity_pa_s");
        q.molar_mass = config::get_float(t, "molar_mass_kg_kmol");
        q.temperature = config::get_float(t, "temperature_k");
        q.p_thermo = config::get_float(t, "pressure_pa");
        const bool is_thermal = config::get_string(t, "model") == "thermal";
        // required for the thermal model here, for an isothermal gas that heats particles by
        // heat() (which reads them from params)
        if (is_thermal) q.model = fluid::GasModel::thermal;
        const std::string why = "gas.model = \"thermal\"";
        if (is_thermal || t.get("heat_capacity_j_kg_k"))
            q.heat_capacity =
                required_by_heat(t, "gas", "heat_capacity_j_kg_k", "J/kg/K", "(0, inf)", why);
        if (is_thermal || t.get("conductivity_w_m_k"))
            q.conductivity =
                required_by_heat(t, "gas", "conductivity_w_m_k", "W/m/K", "[0, inf)", why);
        q.gravity = c.domain.gravity_m_s2;
        q.convection = config::get_string(t, "convection") == "van_leer"
                           ? fluid::ConvectionScheme::van_leer
                           : fluid::ConvectionScheme::upwind;
        q.pressure.tolerance = config::get_float(t, "pressure_tolerance");
        q.pressure.preconditioner_every =
            static_cast<int>(config::get_int(t, "pressure_preconditioner_every"));
        g.drag = config::get_string(t, "drag");
        const double ratio = q.dt / c.time.dt_s;
        g.substeps = static_cast<int>(std::llround(ratio));
        if (g.substeps < 1 || std::abs(ratio - g.substeps) > 1e-9 * ratio)
            error(*t.get("dt_s"), "gas.dt_s = " + config::format_value(*t.get("dt_s")) +
                                      " s must be a whole multiple of time.dt_s = " +
                                      num(c.time.dt_s) + " s (the DEM sub-steps of a fluid step)");
        if (g.substeps >= 1 && c.time.steps % g.substeps != 0)
            error(*t.get("dt_s"),
                  "time.steps = " + std::to_string(c.time.steps) +
                      " must be a whole number of fluid steps (gas.dt_s / time.dt_s = " +
                      std::to_string(g.substeps) + " DEM steps each)");
        const char* names[3][2] = {{"x_lo", "x_hi"}, {"y_lo", "y_hi"}, {"z_lo", "z_hi"}};
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                const std::string f = names[a][side];
                const std::string kind = config::get_string(t, f);
                auto& bc = g.bc.face[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)];
                using fluid::GasBcType;
                bc.type = kind == "no_slip"           ? GasBcType::no_slip_wall
                          : kind == "free_slip"       ? GasBcType::free_slip_wall
                          : kind == "velocity_inlet"  ? GasBcType::velocity_inlet
                          : kind == "pressure_outlet" ? GasBcType::pressure_outlet
                                                      : GasBcType::periodic;
                if (bc.type == GasBcType::velocity_inlet) {
                    bc.velocity = config::get_float(t, f + "_velocity_m_s");
                    g.inlet_ramp_s[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)] =
                        config::get_float(t, f + "_velocity_ramp_s");
                }
                if (bc.type == GasBcType::velocity_inlet)
                    bc.mass_fractions = {config::get_float(t, f + "_tar_mass_fraction"),
                                         config::get_float(t, f + "_gas_mass_fraction")};
                if (bc.type == GasBcType::pressure_outlet)
                    bc.pressure = config::get_float(t, f + "_pressure_pa");
                if (bc.type == GasBcType::velocity_inlet)
                    bc.temperature =
                        thermal_temperature(t, f + "_temperature_k", "gas." + f + "_temperature_k",
                                            is_thermal, *t.get(f));
                if (bc.type == GasBcType::no_slip_wall || bc.type == GasBcType::free_slip_wall) {
                    const std::string key = f + "_thermal";
                    if (config::get_string(t, key) == "fixed") {
                        bc.thermal = fluid::WallThermal::fixed;
                        bc.temperature = config::get_float(t, f + "_wall_temperature_k");
                        if (!is_thermal)
                            error(*t.get(key), "gas." + key +
                                                   " = \"fixed\" needs gas.model = \"thermal\" "
                                                   "(the gas model is \"isothermal\"); allowed: "
                                                   "\"adiabatic\"");
                    }
                }
                const bool periodic = c.domain.periodic[static_cast<std::size_t>(a)];
                if (periodic != (bc.type == GasBcType::periodic))
                    error(*t.get(f),
                          "gas." + f + " = \"" + kind + "\": " +
                              (periodic ? "domain.periodic makes this axis periodic, so the face "
                                          "must be \"periodic\""
                                        : "\"periodic\" needs domain.periodic on this axis"));
            }
        mass_inlets(c, t);
        gas_species(c, t);
    }

    /// gas.species: the species table (the carrier from the gas.* keys), D(T), and the inlet
    /// and patch compositions (not allowed without species; tar + gas at most 1).
    void gas_species(Case& c, const toml::table& t) {
        auto& q = c.gas.params;
        const toml::node* sp = t.get("species");
        const bool on = sp && config::get_string(t, "species") == "n2_tar_gas";
        const toml::table& props = sub_table(t, "species_properties");
        const char* names[2] = {"tar", "gas"};
        const char* keys[4] = {"molar_mass_kg_kmol", "heat_capacity_j_kg_k", "viscosity_pa_s",
                               "conductivity_w_m_k"};
        const char* units[4] = {"kg/kmol", "J/kg/K", "Pa s", "W/m/K"};
        const char* ranges[4] = {"(0, inf)", "(0, inf)", "(0, inf)", "[0, inf)"};
        const std::string why = "gas.species = \"n2_tar_gas\"";
        // the compositions of the entering gas: only with species, tar + gas <= 1
        auto composition = [&](const toml::table& tab, const std::string& path,
                               const std::string& prefix) {
            const toml::node* yt = tab.get(prefix + "tar_mass_fraction");
            const toml::node* yg = tab.get(prefix + "gas_mass_fraction");
            if (!yt || !yg) return;
            const double a = *yt->value<double>(), b = *yg->value<double>();
            if (!on && (a != 0.0 || b != 0.0))
                error(a != 0.0 ? *yt : *yg,
                      path + prefix + (a != 0.0 ? "tar" : "gas") +
                          "_mass_fraction = " + config::format_value(a != 0.0 ? *yt : *yg) +
                          " needs gas.species = \"n2_tar_gas\" (the gas is N2 alone); allowed: 0");
            if (on && a + b > 1.0)
                error(*yt, path + prefix + "tar_mass_fraction + " + prefix +
                               "gas_mass_fraction = " + config::format_value(*yt) + " + " +
                               config::format_value(*yg) +
                               " (-) exceeds 1 (allowed: sum in [0, 1]; N2 is the rest)");
        };
        for (const char* face : {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"})
            composition(t, "gas.", std::string(face) + "_");
        const auto inlets = config::get_tables(t, "mass_inlets");
        for (std::size_t i = 0; i < inlets.size(); ++i)
            composition(*inlets[i], "gas.mass_inlets[" + std::to_string(i) + "].", "");
        for (int k = 0; k < 2; ++k) {
            const toml::table* pt = props.get_as<toml::table>(names[k]);
            for (int j = 0; j < 4; ++j) {
                const toml::node* v = pt ? pt->get(keys[j]) : nullptr;
                if (!on && v)
                    error(*v, std::string("gas.species_properties.") + names[k] + "." + keys[j] +
                                  " = " + config::format_value(*v) +
                                  " applies only with gas.species = \"n2_tar_gas\"; remove it "
                                  "or set gas.species");
            }
        }
        if (!on) return;
        fluid::SpeciesParams s;
        s.table[0] = {"N2", q.molar_mass, q.heat_capacity, q.viscosity, q.conductivity};
        for (int k = 0; k < 2; ++k) {
            const toml::table* pt = props.get_as<toml::table>(names[k]);
            const std::string path = std::string("gas.species_properties.") + names[k];
            double v[4] = {0.0, 0.0, 0.0, 0.0};
            for (int j = 0; j < 4; ++j)
                v[j] = pt ? required_by_heat(*pt, path, keys[j], units[j], ranges[j], why)
                          : required_by_heat(props, path, keys[j], units[j], ranges[j], why);
            s.table[static_cast<std::size_t>(k) + 1] = {names[k], v[0], v[1], v[2], v[3]};
        }
        s.diffusivity = config::get_float(t, "diffusivity_m2_s");
        s.diffusivity_reference_temperature =
            config::get_float(t, "diffusivity_reference_temperature_k");
        s.diffusivity_temperature_exponent =
            config::get_float(t, "diffusivity_temperature_exponent");
        q.species = s;
        for (std::size_t i = 0; i < inlets.size() && i < c.gas.bc.mass_inlets.size(); ++i)
            c.gas.bc.mass_inlets[i].mass_fractions = {
                config::get_float(*inlets[i], "tar_mass_fraction"),
                config::get_float(*inlets[i], "gas_mass_fraction")};
    }

    /// An inlet temperature key: required when thermal, not allowed otherwise. Returns the
    /// value (0 when not thermal or absent).
    double thermal_temperature(const toml::table& t, const std::string& key,
                               const std::string& path, bool is_thermal, const toml::node& anchor) {
        const toml::node* given = t.get(key);
        const double v = given ? *given->value<double>() : 0.0;
        if (is_thermal && !given)
            error(anchor, "missing required key '" + path +
                              "' (K, allowed (0, inf)) for model = 'thermal': the temperature of "
                              "the entering gas");
        if (!is_thermal && given)
            error(*t.get(key), path + " = " + config::format_value(*t.get(key)) +
                                   " (K) applies only with gas.model = \"thermal\" (the "
                                   "isothermal gas has one temperature, gas.temperature_k)");
        return is_thermal ? v : 0.0;
    }

    // ------------------------------------------------ feeders and removal (docs/feeding.md)

    /// [[feeders]]: a known material; a port on a wall face (not periodic; with a gas phase a
    /// no_slip or free_slip face), non-empty and inside the face; the temperature with heat.
    void feeders(Case& c) {
        const auto tables = config::get_tables(root_, "feeders");
        const bool heat = config::get_string(sub_table(root_, "heat"), "model") == "particles";
        const toml::table* gas = root_.get_as<toml::table>("gas");
        const bool with_gas = gas && config::get_string(*gas, "model") != "none";
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            const std::string path = "feeders[" + std::to_string(i) + "]";
            particles::FeederParams f;
            f.material = config::get_string(t, "material");
            f.diameter_m = config::get_float(t, "diameter_m");
            f.mass_flow_kg_s = config::get_float(t, "mass_flow_kg_s");
            f.velocity_m_s = config::get_float(t, "velocity_m_s");
            f.start_time_s = config::get_float(t, "start_time_s");
            f.seed = static_cast<std::uint64_t>(config::get_int(t, "seed"));
            f.retry_every_steps = config::get_int(t, "retry_every_steps");
            f.where = doc_.where(t);
            const auto mat = std::find(material_names_.begin(), material_names_.end(), f.material);
            if (mat == material_names_.end()) {
                error(*t.get("material"), path + ".material = \"" + f.material +
                                              "\" is not a material in [[materials]]" +
                                              config::did_you_mean(f.material, material_names_));
            } else {
                used_.push_back({f.material, &t, i, path});
                f.material_index = static_cast<int>(mat - material_names_.begin());
                f.density_kg_m3 =
                    c.materials[static_cast<std::size_t>(f.material_index)].density_kg_m3;
            }
            if (const toml::node* v = t.get("temperature_k")) {
                if (heat)
                    f.temperature_k = *v->value<double>();
                else
                    error(*v, path + ".temperature_k = " + config::format_value(*v) +
                                  " has no effect: the scene has no heat transfer (heat.model = "
                                  "\"none\"); remove it or set heat.model = \"particles\"");
            }
            const std::string face = config::get_string(t, "face");
            f.axis = face[0] - 'x';
            f.side = face.substr(2) == "lo" ? -1 : +1;
            f.lo_m = config::get_float2(t, "lo_m");
            f.hi_m = config::get_float2(t, "hi_m");
            const toml::node& lo = *t.get("lo_m");
            const toml::node& hi = *t.get("hi_m");
            const std::string shown_lo = path + ".lo_m = " + config::format_value(lo);
            const std::string shown_hi = path + ".hi_m = " + config::format_value(hi);
            if (!domain_ok_) continue;
            if (c.domain.periodic[static_cast<std::size_t>(f.axis)]) {
                error(*t.get("face"), path + ".face = \"" + face +
                                          "\" is a periodic face "
                                          "(domain.periodic on axis " +
                                          axis_name(f.axis) +
                                          "): a feeder port must be on a wall; allowed: a face of "
                                          "a non-periodic axis");
                continue;
            }
            if (with_gas) {
                const std::string kind = config::get_string(*gas, face);
                if (kind != "no_slip" && kind != "free_slip") {
                    error(*t.get("face"), path + ".face = \"" + face + "\" is not a wall: gas." +
                                              face + " = \"" + kind +
                                              "\"; allowed: a no_slip or free_slip face");
                    continue;
                }
            }
            const int ax[2] = {f.axis == 0 ? 1 : 0, f.axis == 2 ? 1 : 2}; // tangential axes
            std::string allowed;
            for (int a = 0; a < 2; ++a)
                allowed += std::string(a ? ", " : "") + axis_name(ax[a]) + " in [" +
                           num(c.domain.lo_m[ax[a]]) + ", " + num(c.domain.hi_m[ax[a]]) + "]";
            bool ok = true;
            for (std::size_t a = 0; a < 2 && ok; ++a)
                if (!(f.hi_m[a] > f.lo_m[a])) {
                    error(hi, shown_hi + " (m) must exceed " + shown_lo + " on both axes; " +
                                  axis_name(ax[a]) + ": " + num(f.hi_m[a]) +
                                  " <= " + num(f.lo_m[a]));
                    ok = false;
                }
            for (std::size_t a = 0; a < 2 && ok; ++a) {
                const int e = ax[a];
                const bool below = f.lo_m[a] < c.domain.lo_m[e];
                const bool above = f.hi_m[a] > c.domain.hi_m[e];
                if (below || above) {
                    error(below ? lo : hi,
                          (below ? shown_lo : shown_hi) + " (m) is outside the " + face +
                              " face of the domain; " + axis_name(e) + ": " +
                              (below ? num(f.lo_m[a]) + " < " + num(c.domain.lo_m[e])
                                     : num(f.hi_m[a]) + " > " + num(c.domain.hi_m[e])) +
                              "; allowed " + allowed + " (m)");
                    ok = false;
                }
            }
            const double normal = c.domain.hi_m[f.axis] - c.domain.lo_m[f.axis];
            if (ok && !(f.diameter_m < normal))
                error(*t.get("diameter_m"),
                      path + ".diameter_m = " + config::format_value(*t.get("diameter_m")) +
                          " (m) does not fit the domain along " + axis_name(f.axis) + " (" +
                          num(normal) + " m)");
            c.feeders.push_back(std::move(f));
        }
    }

    /// [removal] outlets (a gas phase with a pressure_outlet face) and [[removal_boxes]].
    void removal(Case& c) {
        const toml::table& r = sub_table(root_, "removal");
        auto& rm = c.removal;
        if (config::get_bool(r, "outlets")) {
            bool any = false;
            if (c.gas.enabled)
                for (int a = 0; a < 3; ++a)
                    for (int side = 0; side < 2; ++side)
                        if (c.gas.bc
                                .face[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)]
                                .type == fluid::GasBcType::pressure_outlet)
                            rm.open_face[static_cast<std::size_t>(a)]
                                        [static_cast<std::size_t>(side)] = true,
 any = true;
            if (!any)
                error(*r.get("outlets"),
                      "removal.outlets = true needs a gas phase with a pressure_outlet face "
                      "(gas.<face> = \"pressure_outlet\"); " +
                          std::string(c.gas.enabled ? "the gas has none"
                                                    : "the scene has no gas (gas.model = "
                                                      "\"none\")"));
        }
        const auto tables = config::get_tables(root_, "removal_boxes");
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            const std::string path = "removal_boxes[" + std::to_string(i) + "]";
            RemovalBox b{vec3(config::get_float3(t, "lo_m")), vec3(config::get_float3(t, "hi_m"))};
            bool ok = true;
            for (int a = 0; a < 3 && ok; ++a)
                if (!(b.hi_m[a] > b.lo_m[a])) {
                    error(*t.get("hi_m"), path + ".hi_m = " + config::format_value(*t.get("hi_m")) +
                                              " (m) must exceed " + path +
                                              ".lo_m = " + config::format_value(*t.get("lo_m")) +
                                              " on every axis; " + axis_name(a) + ": " +
                                              num(b.hi_m[a]) + " <= " + num(b.lo_m[a]));
                    ok = false;
                }
            for (int a = 0; a < 3 && ok && domain_ok_; ++a)
                if (b.hi_m[a] <= c.domain.lo_m[a] || b.lo_m[a] >= c.domain.hi_m[a]) {
                    error(t, path + " lies outside the domain along " + axis_name(a) + " ([" +
                                 num(b.lo_m[a]) + ", " + num(b.hi_m[a]) + "] m against [" +
                                 num(c.domain.lo_m[a]) + ", " + num(c.domain.hi_m[a]) +
                                 "] m); allowed: a box that meets the domain");
                    ok = false;
                }
            rm.boxes.push_back(b);
        }
    }

    /// [[gas.mass_inlets]]: on a wall face, non-empty, inside the face, holding at least one
    /// face centre of the gas grid, not overlapping an earlier patch of the same face.
    void mass_inlets(Case& c, const toml::table& gas) {
        const auto tables = config::get_tables(gas, "mass_inlets");
        auto& g = c.gas;
        const grid::GridGeometry geom{c.domain.lo_m, c.domain.hi_m, g.cells};
        for (std::size_t i = 0; i < tables.size(); ++i) {
            const toml::table& t = *tables[i];
            const std::string path = "gas.mass_inlets[" + std::to_string(i) + "]";
            const std::string face = config::get_string(t, "face");
            fluid::MassInletPatch p;
            p.axis = face[0] - 'x';
            p.side = face.substr(2) == "lo" ? -1 : +1;
            p.lo = config::get_float2(t, "lo_m");
            p.hi = config::get_float2(t, "hi_m");
            p.mass_flow = config::get_float(t, "mass_flow_kg_s");
            p.temperature = thermal_temperature(t, "temperature_k", path + ".temperature_k",
                                                config::get_string(gas, "model") == "thermal", t);
            const toml::node& lo = *t.get("lo_m");
            const toml::node& hi = *t.get("hi_m");
            const std::string shown_lo = path + ".lo_m = " + config::format_value(lo);
            const std::string shown_hi = path + ".hi_m = " + config::format_value(hi);
            const std::string kind = config::get_string(gas, face);
            if (kind != "no_slip" && kind != "free_slip") {
                error(*t.get("face"), path + ".face = \"" + face + "\" is a " + kind +
                                          " face (gas." + face + " = \"" + kind +
                                          "\"); allowed: a no_slip or free_slip face");
                continue;
            }
            const int ax[2] = {p.axis == 0 ? 1 : 0, p.axis == 2 ? 1 : 2}; // tangential axes
            std::string allowed; // "y in [0, 0.002], z in [0, 0.024]"
            for (int a = 0; a < 2; ++a)
                allowed += std::string(a ? ", " : "") + axis_name(ax[a]) + " in [" +
                           num(geom.lo[ax[a]]) + ", " + num(geom.hi[ax[a]]) + "]";
            bool ok = true;
            for (std::size_t a = 0; a < 2 && ok; ++a)
                if (!(p.hi[a] > p.lo[a])) {
                    error(hi, shown_hi + " (m) must exceed " + shown_lo + " on both axes; " +
                                  axis_name(ax[a]) + ": " + num(p.hi[a]) + " <= " + num(p.lo[a]));
                    ok = false;
                }
            for (std::size_t a = 0; a < 2 && ok && domain_ok_; ++a) {
                const int e = ax[a];
                const bool below = p.lo[a]<geom.lo[e], above = p.hi[a]> geom.hi[e];
                if (below || above) {
                    error(below ? lo : hi, (below ? shown_lo : shown_hi) + " (m) is outside the " +
                                               face + " face; " + axis_name(e) + ": " +
                                               (below ? num(p.lo[a]) + " < " + num(geom.lo[e])
                                                      : num(p.hi[a]) + " > " + num(geom.hi[e])) +
                                               "; allowed " + allowed + " (m)");
                    ok = false;
                }
            }
            if (!ok || !domain_ok_) continue;
            if (fluid::patch_faces(p, geom).count() == 0) {
                std::string centres;
                for (int a = 0; a < 2; ++a)
                    centres += std::string(a ? ", " : "") + axis_name(ax[a]) + " = " +
                               num(geom.centre(ax[a], 0)) + " + " + num(geom.spacing(ax[a])) +
                               (a ? " j" : " i");
                error(lo, shown_lo + ", hi_m = " + config::format_value(hi) +
                              " (m) hold no face centre of the " + face +
                              " face on the gas grid (centres at " + centres +
                              "); allowed: a rectangle holding at least one centre");
                continue;
            }
            for (std::size_t q = 0; q < g.bc.mass_inlets.size(); ++q) {
                const fluid::MassInletPatch& o = g.bc.mass_inlets[q];
                if (o.axis != p.axis || o.side != p.side) continue;
                if (p.lo[0] < o.hi[0] && o.lo[0] < p.hi[0] && p.lo[1] < o.hi[1] &&
                    o.lo[1] < p.hi[1]) {
                    error(t, path + " overlaps the patch at " + doc_.where(*inlet_node_[q]) +
                                 " on face " + face + "; allowed: disjoint patches");
                    ok = false;
                    break;
                }
            }
            if (!ok) continue;
            g.bc.mass_inlets.push_back(p);
            g.mass_inlet_ramp_s.push_back(config::get_float(t, "ramp_s"));
            inlet_node_.push_back(&t);
        }
    }

    struct Use {
        std::string material;
        const toml::table* table;
        std::size_t index;
        std::string path; // "insert[0]", "feeders[1]"
    };

    const config::Document& doc_;
    const toml::table& root_;
    config::ErrorList errors_;
    bool domain_ok_ = true;
    bool pairs_ok_ = true;
    std::map<std::string, const toml::node*> material_node_;
    std::vector<std::string> material_names_;
    std::map<std::pair<std::string, std::string>, const toml::table*> pair_node_;
    std::vector<Use> used_;
    std::vector<const toml::table*> inlet_node_; // per accepted mass-inlet patch
};

} // namespace

const config::Schema& case_schema() {
    static const config::Schema schema = build_schema();
    return schema;
}

Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::vector<std::string>& overrides) {
    config::Document doc = config::Document::parse(toml_text, source_name);
    for (const std::string& o : overrides) doc.apply_override(case_schema(), o);
    doc.validate(case_schema());
    Case c = Builder(doc).build();
    // the resolved case lives in the run directory: insertion files by absolute path, so that
    // `resume` (which reads RUN/case.toml) finds them from there
    if (auto* inserts = doc.table()["insert"].as_array()) {
        PYROBED_VERIFY(inserts->size() == c.inserts.size(), "insert tables vs regions");
        for (std::size_t i = 0; i < c.inserts.size(); ++i)
            if (c.inserts[i].kind == particles::InsertRegion::Kind::file) {
                c.inserts[i].file = std::filesystem::absolute(c.inserts[i].file).string();
                inserts->at(i).as_table()->insert_or_assign("file", c.inserts[i].file);
            }
    }
    c.resolved_toml = doc.to_toml();
    return c;
}

Case read_case(const std::string& path, const std::vector<std::string>& overrides) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError("cannot read case file '" + path + "': it is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot read case file '" + path + "': " + std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError("cannot read case file '" + path + "': read error");
    return parse_case(text.str(), path, overrides);
}

std::string case_reference_markdown() {
    return config::markdown_reference(
        case_schema(), "Case file reference",
        "Generated from the schema in `engine/simulation/case_schema.cpp` by "
        "`pyrobed schema > docs/case-reference.md`; do not edit by hand.\n\n"
        "A case is a TOML file. Units are SI and appear in the key names (`_m`, `_s`, "
        "`_kg_m3`, ...). Keys marked *required* have no default: physics parameters must be "
        "given explicitly. Ranges use interval notation: `(0, 1]` excludes 0 and includes 1. "
        "Any key can be overridden on the command line with `--set key=value`, e.g. "
        "`--set time.steps=100` or `--set contact.pairs[0].friction=0.2`.");
}

} // namespace pyrobed::simulation
