// The mass and energy budget of a reactive run with feeding and removal (docs/chemistry.md,
// "Budget"): the mass balance to 1e-10 at 1-4 ranks, its bitwise continuation across a
// checkpoint, the particle and gas sides of the releases, and budget.csv's resume rule.
#include "support/scene.hpp"

#include "checkpoint/rotation.hpp"
#include "service/budget_csv.hpp"
#include "service/checkpoints.hpp"
#include "service/gas_state_section.hpp"
#include "service/simulation_state.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace pyrobed;

namespace {

using testing::g17;
using testing::world_rank;

/// [chemistry] of the paper (PHYSICS.md §3.5) with tar cracking and shrinkage pattern 4.
std::string chemistry_toml() {
    const auto reaction = [](const char* name, double a, double e, double h) {
        return std::string("[chemistry.") + name + "]\npre_exponential_per_s = " + g17(a) +
               "\nactivation_energy_j_mol = " + g17(e) + "\nenthalpy_j_kg = " + g17(h) + "\n";
    };
    return std::string("[chemistry]\nmodel = \"pyrolysis\"\nreactive_material = \"grain\"\n"
                       "char_yield = 0.35\nchar_heat_capacity_j_kg_k = 1100.0\n") +
           reaction("primary", 2.8e19, 242.4e3, 0.0) + reaction("tar", 3.28e14, 196.5e3, 255e3) +
           reaction("char_gas", 1.3e10, 150.5e3, -20e3) +
           reaction("tar_cracking", 4.28e6, 108e3, -42e3) + "[chemistry.shrinkage]\npattern = 4\n";
}

/// 0.4 mm cellulose grains (600 kg/m³) on a lattice at 800 K (z 6-14 mm, no gravity, no
/// contacts) in a thermal N2/tar/gas mixture at 800 K with tar cracking, outlet at the top; a
/// feeder of the same grains at 773 K through the x_lo wall (port z 2-4 mm, 0.5 m/s, one
/// grain per 100 steps) and a removal box 1.0-1.5 mm in front of it: every fed grain reacts
/// for ~1.6 ms, then exits partly converted (cellulose, active and char). At 773 K k1 = 1166,
/// k2 = 17.3 1/s: 5 ms release a few % of the solids as tar and gas. Δt = 1e-6 s, Δt_f =
/// 1e-5 s as cases/reacting/hot_cellulose.toml (at Δt_f = 1e-4 s the gas of this scene's
/// releases becomes unstable at 800 K and above).
testing::Scene budget_scene(long steps) {
    testing::Scene s;
    s.hi[0] = 0.008;
    s.hi[1] = 0.008;
    s.hi[2] = 0.016;
    s.density = 600;
    s.material = "heat_capacity_j_kg_k = 2300.0\nconductivity_w_m_k = 0.1\n";
    s.dt = 1e-6;
    s.steps = steps;
    s.skin = 1e-4;
    const double lo[3] = {0.0025, 0.0005, 0.006}, hi[3] = {0.0075, 0.0075, 0.014};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0004\n"
                "box_lo_m = " +
                testing::vec(lo) + "\nbox_hi_m = " + testing::vec(hi) +
                "\nspacing_m = 0.001\ntemperature_k = 773.0\n";
    s.extra =
        std::string("[stability]\nallow_low_tc_ratio = true\n") +
        "[[feeders]]\nmaterial = \"grain\"\ndiameter_m = 0.0004\nmass_flow_kg_s = " +
        g17(600 * 3.141592653589793 / 6 * 0.0004 * 0.0004 * 0.0004 / 1e-4) +
        "\ntemperature_k = 773.0\nface = \"x_lo\"\nlo_m = [0.0, 0.002]\nhi_m = [0.008, 0.004]\n"
        "velocity_m_s = 0.5\n"
        "[[removal_boxes]]\nlo_m = [0.001, 0.0, 0.001]\nhi_m = [0.0015, 0.008, 0.005]\n"
        "[gas]\nmodel = \"thermal\"\nspecies = \"n2_tar_gas\"\n"
        "diffusivity_m2_s = 1.65e-5\ndiffusivity_reference_temperature_k = 298.2\n"
        "diffusivity_temperature_exponent = 1.75\ncells = [6, 6, 12]\ndt_s = 1e-5\n"
        "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 773.0\n"
        "pressure_pa = 101325.0\ndrag = \"gidaspow\"\n"
        "heat_capacity_j_kg_k = 1121.0\nconductivity_w_m_k = 0.0565\n"
        "x_lo = \"no_slip\"\nx_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
        "z_lo = \"no_slip\"\nz_hi = \"pressure_outlet\"\nz_hi_pressure_pa = 101325.0\n"
        "[gas.species_properties.tar]\nmolar_mass_kg_kmol = 100.0\n"
        "heat_capacity_j_kg_k = 2500.0\nviscosity_pa_s = 3.0e-5\nconductivity_w_m_k = 0.0258\n"
        "[gas.species_properties.gas]\nmolar_mass_kg_kmol = 30.0\n"
        "heat_capacity_j_kg_k = 1100.0\nviscosity_pa_s = 3.0e-5\nconductivity_w_m_k = 0.0258\n"
        "[heat]\nmodel = \"particles\"\nconvection = true\ncontact_conduction = \"none\"\n"
        "pfp_conduction = \"none\"\nevery_steps = 1\nwalls = \"adiabatic\"\n" +
        chemistry_toml();
    return s;
}

/// Every field of the budget, for bitwise comparisons.
std::vector<double> all_values(const simulation::ReactiveBudget& b) {
    return {static_cast<double>(b.step),
            static_cast<double>(b.origin_step),
            b.time,
            b.origin_time,
            b.solid_cellulose,
            b.solid_active,
            b.solid_char,
            b.solid,
            b.initial_solid,
            b.fed,
            b.exited_cellulose,
            b.exited_active,
            b.exited_char,
            b.exited,
            b.tar_in_gas,
            b.gas_in_gas,
            b.initial_tar_in_gas,
            b.initial_gas_in_gas,
            b.tar_out,
            b.gas_out,
            b.tar_cracked,
            b.tar_received,
            b.gas_received,
            b.released_tar,
            b.released_gas,
            b.solid_loss,
            b.char_formed,
            b.reaction_heat,
            b.cracking_heat,
            b.particle_enthalpy,
            b.initial_particle_enthalpy,
            b.fed_enthalpy,
            b.exited_enthalpy,
            b.gas_enthalpy,
            b.initial_gas_enthalpy,
            b.gas_heat_in,
            b.convection_heat,
            b.conduction_heat,
            b.mass_loss_enthalpy};
}

} // namespace

TEST_CASE("the mass balance of a reactive run with feeding and removal closes to 1e-10", "[mpi]") {
    // initial solids + fed − exited − solids in the domain = (tar + gas in the gas − initial)
    // + tar and gas out, at every 100th step. Why 1e-10 of the mass basis (initial + fed) can
    // hold: each side is exact to round-off per operation — the reaction step conserves mass to
    // ~1e-16 per particle (docs/chemistry.md), the deposit hands the releases to the gas to
    // ~1e-14 per fluid step (tests/reacting), the species transport changes Σ ε ρ Y V by
    // exactly its fluxes and sources (docs/fluid.md), and the fed and exited masses are sums of
    // the particles' own values; 300 fluid steps of ~1e-14 of the released mass stay far below
    // 1e-10 of the basis. A lost term fails at once: one exited grain is 2e-8 kg, 1e-4 of the
    // basis; the tar out is checked to be a visible part of the balance (> 1e-9 of the basis).
    const long steps = 5000;
    const auto cs = testing::make_case(budget_scene(steps));
    simulation::Simulation sim(cs, MPI_COMM_WORLD);
    sim.setup();
    REQUIRE(sim.has_budget());
    double worst = 0, worst_release = 0;
    int checked = 0;
    simulation::ReactiveBudget b = sim.reactive_budget();
    CHECK(b.mass_residual() == 0.0);
    CHECK(b.origin_step == 0);
    for (long n = 1; n <= steps; ++n) {
        sim.step();
        if (n % 100 != 0) continue;
        b = sim.reactive_budget();
        REQUIRE(b.basis() > 0);
        const double rel = std::abs(b.mass_residual()) / b.basis();
        worst = std::max(worst, rel);
        CHECK(rel <= 1e-10);
        // the two sides of the releases: the particles' reaction steps and the gas species
        const double released = b.released_tar + b.released_gas;
        REQUIRE(released > 0);
        const double rr = std::abs(b.tar_received + b.gas_received - released) / released;
        worst_release = std::max(worst_release, rr);
        CHECK(rr <= 1e-12);
        // Σ (m_before − m_after) per particle and step: an ulp of the grain's mass each, 1e-12 of
        // the basis bounds 5000 such roundings per grain
        CHECK(std::abs(b.solid_loss - released) <= 1e-12 * b.basis());
        ++checked;
    }
    CHECK(checked == 50);
    // the balance has every kind of term
    const auto fed_grains = sim.fed_particles();
    const auto exited_grains = sim.exited_particles();
    CHECK(fed_grains >= 49);
    CHECK(exited_grains > 25);
    CHECK(b.fed ==
          Approx(static_cast<double>(fed_grains) * cs.feeders[0].particle_mass()).epsilon(1e-13));
    CHECK(b.exited_char > 0);
    CHECK(b.exited_active > 0);
    CHECK(b.exited_cellulose + b.exited_active + b.exited_char == Approx(b.exited).epsilon(1e-13));
    CHECK(b.tar_out > 1e-9 * b.basis());
    CHECK(b.tar_cracked > 0);
    CHECK(b.solid_char > 0);
    CHECK(b.yield_tar() > 0.03);
    // the particles' energy: Σ C (T_p − T_ref) (C = (M_c + M_a) c_p + M_char c_p,char) changes
    // by the fed and exited enthalpy, the reaction heat, the mass-loss enthalpy Σ (C − C') θ and
    // the convective heat (adiabatic walls: no conduction), each applied by an explicit update
    // whose C ΔT is the term to a few
    // roundings: 1e-10 of the terms' magnitudes. A term left out fails by far (each is
    // printed below: the smallest, the exited enthalpy, is far above 1e-10 of the scale).
    CHECK(std::abs(b.particle_energy_residual()) <= 1e-10 * b.particle_energy_scale());
    CHECK(b.convection_heat != 0.0);
    CHECK(b.mass_loss_enthalpy != 0.0);
    CHECK(b.exited_enthalpy != 0.0);
    // the gas's energy: its enthalpy Σ (ε ρ) c_p(Y) (T − T_ref) V changes by the heat of its
    // energy steps (Δt heat_in: the particles' heat, the boundary flows, the released gas's
    // enthalpy, the cracking), because each step's corrector ends on the state's mass and
    // c_p and the next starts from them (docs/fluid.md "Energy"): per fluid step a few
    // roundings of each cell's m c_p θ, 500 steps of them far below 1e-10 of the enthalpy and
    // heat's scale. The extrapolated-mass scheme missed 10 % of the heat here.
    const double gas_scale =
        std::abs(b.gas_enthalpy) + std::abs(b.initial_gas_enthalpy) + std::abs(b.gas_heat_in);
    CHECK(std::abs(b.gas_heat_in) > 1e-3 * gas_scale); // the heat is a visible part of it
    CHECK(std::abs(b.gas_energy_residual()) <= 1e-10 * gas_scale);
    // the particles' enthalpy is the composition's Σ C (T_p − T_ref), recomputed here from the
    // gathered fields (every grain is of the reactive material, T_ref = the gas's 773 K) to
    // 1e-12 of Σ |C θ| (sums in another order); with m c_p it would differ by the char's
    // (c_p − c_p,char) M_char θ, 6e-4 of the sum at 1 rank
    {
        const auto T = sim.gather_field("temperature"), mc = sim.gather_field("cellulose_mass"),
                   ma = sim.gather_field("active_mass"), mch = sim.gather_field("char_mass");
        if (testing::world_rank() == 0) {
            double h = 0, scale = 0, char_part = 0;
            REQUIRE(!T.empty());
            for (std::size_t k = 0; k < T.size(); ++k) {
                const double c = (mc[k] + ma[k]) * 2300.0 + mch[k] * 1100.0;
                h += c * (T[k] - 773.0);
                scale += std::abs(c * (T[k] - 773.0));
                char_part += std::abs(mch[k] * 1200.0 * (T[k] - 773.0));
            }
            CHECK(std::abs(h - b.particle_enthalpy) <= 1e-12 * scale);
            CHECK(char_part > 1e-6 * scale); // the char's capacity is a visible part of it
            WARN("particle enthalpy Σ C θ = " << h << " J; the char's (c_p - c_p,char) part "
                                              << char_part << " J of Σ |C θ| = " << scale);
        }
    }
    // the yields and the unconverted solid add up to 1 (the balance in other words)
    const double sum = b.yield_char() + b.yield_tar() + b.yield_gas() + b.unconverted();
    CHECK(std::abs(sum - 1.0) <= 1e-10);
    if (world_rank() == 0)
        WARN(testing::world_size()
             << " ranks, " << fed_grains << " fed, " << exited_grains << " exited, basis "
             << b.basis() << " kg: worst |mass residual| / basis " << worst
             << ", worst |received − released| / released " << worst_release << "; yields char "
             << b.yield_char() << ", tar " << b.yield_tar() << ", gas " << b.yield_gas()
             << ", unconverted " << b.unconverted() << "; tar out " << b.tar_out / b.basis()
             << ", cracked " << b.tar_cracked / b.basis() << " of the basis; gas energy: "
             << "ΔH " << b.gas_enthalpy - b.initial_gas_enthalpy << " J against Σ heat in "
             << b.gas_heat_in << " J (residual " << b.gas_energy_residual() << " J); reaction heat "
             << b.reaction_heat << " J, particle enthalpy change "
             << b.particle_enthalpy - b.initial_particle_enthalpy << " J, convective heat "
             << b.convection_heat << " J, mass-loss enthalpy " << b.mass_loss_enthalpy << " J, fed "
             << b.fed_enthalpy << " J, exited " << b.exited_enthalpy
             << " J: particle energy residual " << b.particle_energy_residual() << " J of "
             << b.particle_energy_scale() << " J");
}

TEST_CASE("the budget continues bitwise from a checkpoint", "[mpi]") {
    // The replicated counters are checkpointed as they are; the rank-local ones (the reaction
    // steps' sums) one row per rank, restored to the same rank on the same rank count: every
    // sum continues in the same order, so the budget after the resume equals the
    // uninterrupted run's bit for bit (all 39 numbers).
    namespace fs = std::filesystem;
    const auto c = testing::make_case(budget_scene(2500));
    const fs::path dir = fs::absolute("ckpt_budget_np" + std::to_string(testing::world_size()));
    if (world_rank() == 0) {
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 2500; ++k) whole.step();
    const auto ref = all_values(whole.reactive_budget());
    {
        simulation::Simulation first(c, MPI_COMM_WORLD);
        first.setup();
        for (int k = 0; k < 1800; ++k) first.step(); // grains exit from ~1600
        service::StateRegistry reg;
        reg.add(service::simulation_section(first, MPI_COMM_WORLD));
        reg.add(service::gas_section(first));
        service::write_checkpoint(dir, first.step_count(), first.time(), reg, c.resolved_toml, 3,
                                  MPI_COMM_WORLD);
    }
    const auto found = checkpoint::find_newest_valid(dir, MPI_COMM_WORLD);
    REQUIRE(found.found);
    simulation::Simulation second(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, MPI_COMM_WORLD));
    reg.add(service::gas_section(second));
    service::read_checkpoint(found.found->path, reg, MPI_COMM_WORLD);
    REQUIRE(second.step_count() == 1800);
    for (int k = 0; k < 700; ++k) second.step();
    const auto got = all_values(second.reactive_budget());
    REQUIRE(got.size() == ref.size());
    for (std::size_t q = 0; q < ref.size(); ++q) {
        INFO("budget value " << q);
        CHECK(got[q] == ref[q]);
    }
    CHECK(ref[10] + ref[11] + ref[12] > 0); // grains exited
    CHECK(ref[23] > 0);                     // tar released

    // another rank count (the P-rank checkpoint read by rank 0 alone): rank 0 takes the sums
    // of the rank-local counters, and the budget continues to round-off. Tolerance 1e-9 of
    // each value's scale: the 1-rank continuation differs from the P-rank run only by the
    // order of its sums (the reactive scene is rank invariant to ~1e-14, docs/chemistry.md)
    // and the pressure solver's tolerance; a counter lost in the re-slicing (e.g. the
    // released tar of P − 1 ranks) would be off by a large fraction.
    if (testing::world_size() > 1 && world_rank() == 0) {
        simulation::Simulation one(c, MPI_COMM_SELF);
        service::StateRegistry reg1;
        reg1.add(service::simulation_section(one, MPI_COMM_SELF));
        reg1.add(service::gas_section(one));
        service::read_checkpoint(found.found->path, reg1, MPI_COMM_SELF);
        for (int k = 0; k < 700; ++k) one.step();
        const auto b1 = one.reactive_budget();
        const auto v1 = all_values(b1);
        double worst = 0;
        for (std::size_t q = 0; q < ref.size(); ++q) {
            const double scale = std::max(std::abs(ref[q]), 1e-300);
            worst = std::max(worst, std::abs(v1[q] - ref[q]) / scale);
            INFO("budget value " << q << ": " << v1[q] << " against " << ref[q]);
            CHECK(std::abs(v1[q] - ref[q]) <= 1e-9 * std::abs(ref[q]));
        }
        CHECK(std::abs(b1.mass_residual()) <= 1e-10 * b1.basis());
        WARN("resumed on 1 rank from " << testing::world_size()
                                       << " ranks: worst relative difference of the budget "
                                       << worst);
    }
}

TEST_CASE("a checkpoint without the budget restarts it at the resume, exact from there", "[mpi]") {
    // A checkpoint written before the budget existed (here: its budget group deleted) has no
    // cumulative counters: the budget's origin becomes the state read (step 1800), where the
    // balance is 0 by definition, and from where it must close to 1e-10 again (the argument
    // of the first test) while grains are fed and removed.
    namespace fs = std::filesystem;
    const auto c = testing::make_case(budget_scene(2500));
    const fs::path dir = fs::absolute("ckpt_budget_old_np" + std::to_string(testing::world_size()));
    if (world_rank() == 0) {
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    fs::path file;
    {
        simulation::Simulation first(c, MPI_COMM_WORLD);
        first.setup();
        for (int k = 0; k < 1800; ++k) first.step();
        service::StateRegistry reg;
        reg.add(service::simulation_section(first, MPI_COMM_WORLD));
        reg.add(service::gas_section(first));
        file = service::write_checkpoint(dir, first.step_count(), first.time(), reg,
                                         c.resolved_toml, 3, MPI_COMM_WORLD)
                   .path;
    }
    if (world_rank() == 0) {
        const hid_t f = H5Fopen(file.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        REQUIRE(f >= 0);
        CHECK(H5Ldelete(f, "budget", H5P_DEFAULT) >= 0);
        H5Fclose(f);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    simulation::Simulation second(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, MPI_COMM_WORLD));
    reg.add(service::gas_section(second));
    service::read_checkpoint(file, reg, MPI_COMM_WORLD);
    const auto b0 = second.reactive_budget();
    CHECK(b0.origin_step == 1800);
    CHECK(b0.mass_residual() == 0.0);
    CHECK(b0.fed == 0.0);
    CHECK(b0.initial_solid == b0.solid);
    CHECK(b0.initial_tar_in_gas == b0.tar_in_gas);
    REQUIRE(b0.tar_in_gas > 0);
    for (int k = 0; k < 700; ++k) second.step();
    const auto b = second.reactive_budget();
    CHECK(b.origin_step == 1800);
    CHECK(b.fed > 0);
    CHECK(b.exited > 0);
    CHECK(std::abs(b.mass_residual()) <= 1e-10 * b.basis());
}

TEST_CASE("budget.csv: a resume keeps the lines up to its step and appends", "[unit]") {
    namespace fs = std::filesystem;
    const std::string path = fs::absolute("budget_unit.csv").string();
    simulation::ReactiveBudget b;
    b.fed = 2.0;
    b.solid_char = 0.5;
    b.tar_out = 1.0;
    service::prepare_budget_csv(path, false, 0);
    for (std::int64_t s : {0, 100, 200, 300}) {
        b.step = s;
        service::append_budget_csv(path, b);
    }
    service::prepare_budget_csv(path, true, 200); // resumed at step 200
    b.step = 300;
    service::append_budget_csv(path, b);
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> lines;
    while (std::getline(in, line)) lines.push_back(line);
    REQUIRE(lines.size() == 5);
    CHECK(lines[0] == service::budget_csv_header());
    CHECK(lines[0].rfind("step,time_s,", 0) == 0);
    CHECK(lines[0].find("yield_char_1") != std::string::npos);
    for (std::size_t k = 1; k < lines.size(); ++k)
        CHECK(lines[k].rfind(std::to_string(100 * (k - 1)) + ",", 0) == 0);
    CHECK(lines[4] == service::budget_csv_row(b));
    CHECK(b.yield_char() == 0.25);
    CHECK(b.yield_tar() == 0.5);
    fs::remove(path);
}
