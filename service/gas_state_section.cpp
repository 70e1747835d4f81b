#include "service/gas_state_section.hpp"

#include <string>
#include <utility>
#include <vector>

namespace pyrobed::service {

namespace {

using grid::Field;

/// Global linear index of entry c of a field with `n` entries per axis.
std::int64_t linear(const grid::Index3& c, const grid::Index3& n) {
    return c[0] + static_cast<std::int64_t>(n[0]) * (c[1] + static_cast<std::int64_t>(n[1]) * c[2]);
}

/// Entries per axis of a field's global index space (cells, or faces along its normal).
grid::Index3 extent(const Field& f) {
    grid::Index3 n = f.layout().geometry().n;
    if (f.normal_axis() >= 0) n[static_cast<std::size_t>(f.normal_axis())] += 1;
    return n;
}

void save(simulation::Simulation& sim, checkpoint::Writer& w) {
    auto& s = sim.gas()->state();
    w.attribute("gas", "time", s.time);
    w.attribute("gas", "step", static_cast<std::int64_t>(s.step));
    for (auto& [name, f] : fluid::named_fields(s)) {
        std::vector<std::int64_t> idx;
        std::vector<double> val;
        const auto n = extent(*f);
        Field::for_each(f->owned(), [&](int i, int j, int k) {
            idx.push_back(linear({i, j, k}, n));
            val.push_back((*f)(i, j, k));
        });
        w.write_global<std::int64_t>("gas/" + name + "_index", idx);
        w.write_global<double>("gas/" + name, val);
    }
}

void load(simulation::Simulation& sim, checkpoint::Reader& r) {
    auto& s = sim.gas()->state();
    s.time = r.attribute_double("gas", "time");
    s.step = r.attribute_int64("gas", "step");
    for (auto& [name, f] : fluid::named_fields(s)) {
        // every rank reads the whole field (a gas grid is small next to the particles) and
        // keeps what it owns
        const auto idx = r.read_replicated<std::int64_t>("gas/" + name + "_index");
        const auto val = r.read_replicated<double>("gas/" + name);
        const auto n = extent(*f);
        const grid::CellBox& own = f->owned();
        for (std::size_t q = 0; q < idx.size(); ++q) {
            const std::int64_t l = idx[q];
            const grid::Index3 c{static_cast<int>(l % n[0]), static_cast<int>((l / n[0]) % n[1]),
                                 static_cast<int>(l / (static_cast<std::int64_t>(n[0]) * n[1]))};
            if (own.contains(c)) (*f)(c) = val[q];
        }
    }
    sim.gas()->restart();
}

} // namespace

StateSection gas_section(simulation::Simulation& sim) {
    return {"gas", [&sim](checkpoint::Writer& w) { save(sim, w); },
            [&sim](checkpoint::Reader& r, const LoadContext&) { load(sim, r); }};
}

} // namespace pyrobed::service
