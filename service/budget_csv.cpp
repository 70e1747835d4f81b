#include "service/budget_csv.hpp"

#include "base/error.hpp"

#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <utility>

namespace pyrobed::service {

namespace {

using simulation::ReactiveBudget;

struct Column {
    const char* name; // with the unit as its suffix
    std::function<double(const ReactiveBudget&)> value;
};

const std::vector<Column>& columns() {
    using B = ReactiveBudget;
    static const std::vector<Column> c{
        {"time_s", [](const B& b) { return b.time; }},
        {"solid_cellulose_kg", [](const B& b) { return b.solid_cellulose; }},
        {"solid_active_kg", [](const B& b) { return b.solid_active; }},
        {"solid_char_kg", [](const B& b) { return b.solid_char; }},
        {"solid_kg", [](const B& b) { return b.solid; }},
        {"initial_solid_kg", [](const B& b) { return b.initial_solid; }},
        {"fed_kg", [](const B& b) { return b.fed; }},
        {"exited_cellulose_kg", [](const B& b) { return b.exited_cellulose; }},
        {"exited_active_kg", [](const B& b) { return b.exited_active; }},
        {"exited_char_kg", [](const B& b) { return b.exited_char; }},
        {"exited_kg", [](const B& b) { return b.exited; }},
        {"tar_in_gas_kg", [](const B& b) { return b.tar_in_gas; }},
        {"gas_in_gas_kg", [](const B& b) { return b.gas_in_gas; }},
        {"initial_tar_in_gas_kg", [](const B& b) { return b.initial_tar_in_gas; }},
        {"initial_gas_in_gas_kg", [](const B& b) { return b.initial_gas_in_gas; }},
        {"tar_out_kg", [](const B& b) { return b.tar_out; }},
        {"gas_out_kg", [](const B& b) { return b.gas_out; }},
        {"tar_cracked_kg", [](const B& b) { return b.tar_cracked; }},
        {"tar_received_kg", [](const B& b) { return b.tar_received; }},
        {"gas_received_kg", [](const B& b) { return b.gas_received; }},
        {"released_tar_kg", [](const B& b) { return b.released_tar; }},
        {"released_gas_kg", [](const B& b) { return b.released_gas; }},
        {"solid_loss_kg", [](const B& b) { return b.solid_loss; }},
        {"char_formed_kg", [](const B& b) { return b.char_formed; }},
        {"reaction_heat_j", [](const B& b) { return b.reaction_heat; }},
        {"cracking_heat_j", [](const B& b) { return b.cracking_heat; }},
        {"particle_enthalpy_j", [](const B& b) { return b.particle_enthalpy; }},
        {"initial_particle_enthalpy_j", [](const B& b) { return b.initial_particle_enthalpy; }},
        {"fed_enthalpy_j", [](const B& b) { return b.fed_enthalpy; }},
        {"exited_enthalpy_j", [](const B& b) { return b.exited_enthalpy; }},
        {"gas_enthalpy_j", [](const B& b) { return b.gas_enthalpy; }},
        {"initial_gas_enthalpy_j", [](const B& b) { return b.initial_gas_enthalpy; }},
        {"gas_heat_in_j", [](const B& b) { return b.gas_heat_in; }},
        {"convection_heat_j", [](const B& b) { return b.convection_heat; }},
        {"conduction_heat_j", [](const B& b) { return b.conduction_heat; }},
        {"mass_loss_enthalpy_j", [](const B& b) { return b.mass_loss_enthalpy; }},
        {"yield_char_1", [](const B& b) { return b.yield_char(); }},
        {"yield_tar_1", [](const B& b) { return b.yield_tar(); }},
        {"yield_gas_1", [](const B& b) { return b.yield_gas(); }},
        {"unconverted_1", [](const B& b) { return b.unconverted(); }},
        {"mass_residual_kg", [](const B& b) { return b.mass_residual(); }},
        {"gas_energy_residual_j", [](const B& b) { return b.gas_energy_residual(); }},
        {"particle_energy_residual_j", [](const B& b) { return b.particle_energy_residual(); }},
        {"origin_time_s", [](const B& b) { return b.origin_time; }},
    };
    return c;
}

/// The step of a data line (its first column), or -1.
std::int64_t line_step(const std::string& line) {
    try {
        std::size_t used = 0;
        const long long s = std::stoll(line, &used);
        return used > 0 ? static_cast<std::int64_t>(s) : -1;
    } catch (const std::exception&) {
        return -1;
    }
}

} // namespace

std::string budget_csv_header() {
    std::string h = "step";
    for (const auto& c : columns()) h += std::string(",") + c.name;
    return h + ",origin_step";
}

std::string budget_csv_row(const ReactiveBudget& b) {
    std::string row = std::to_string(b.step);
    char v[32];
    for (const auto& c : columns()) {
        std::snprintf(v, sizeof v, ",%.17g", c.value(b));
        row += v;
    }
    return row + "," + std::to_string(b.origin_step);
}

void prepare_budget_csv(const std::string& path, bool resume, std::int64_t step) {
    const std::string header = budget_csv_header();
    std::vector<std::string> keep{header};
    if (resume) {
        std::ifstream in(path);
        std::string line;
        if (in && std::getline(in, line) && line == header)
            while (std::getline(in, line)) {
                const std::int64_t s = line_step(line);
                if (s >= 0 && s <= step) keep.push_back(line);
            }
    }
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        for (const auto& l : keep) out << l << '\n';
        if (!out) throw InputError(tmp + ": cannot write the budget file");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw InputError(path + ": cannot replace the budget file");
}

void append_budget_csv(const std::string& path, const ReactiveBudget& b) {
    std::ofstream out(path, std::ios::app);
    out << budget_csv_row(b) << '\n';
}

} // namespace pyrobed::service
