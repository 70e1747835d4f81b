#include "particles/particle_store.hpp"

#include "base/error.hpp"

#include <cmath>

namespace pyrobed::particles {

ParticleStore::ParticleStore(bool gas) {
    using G = GhostMode;
    //            name          unit        migrates ghost           ckpt   export
    m_fields = {
        {{"id", "-", true, G::at_build, true, true}, &id},
        {{"material", "-", true, G::at_build, true, true}, &material},
        {{"radius", "m", true, G::at_build, true, true}, &radius},
        {{"mass", "kg", true, G::at_build, true, true}, &mass},
        {{"inv_mass", "1/kg", true, G::none, false, false}, &inv_mass},
        {{"inv_inertia", "1/(kg m2)", true, G::none, false, false}, &inv_inertia},
        {{"position", "m", true, G::every_step, true, true}, &x},
        {{"velocity", "m/s", true, G::every_step, true, true}, &v},
        {{"angular_velocity", "rad/s", true, G::every_step, true, true}, &omega},
        {{"force", "N", true, G::none, true, false}, &force},
        {{"torque", "N m", true, G::none, true, false}, &torque},
        {{"x_at_build", "m", false, G::none, true, false}, &x_at_build},
    };
    if (!gas) return;
    // the gas at the particle, frozen over a fluid step, and the sub-step sums of the drag for
    // the gas: they travel with the particle, so neighbour rebuilds never touch the coupling
    const std::vector<FieldEntry> coupling = {
        {{"gas_velocity", "m/s", true, G::none, true, false}, &gas_velocity},
        {{"gas_pressure_gradient", "Pa/m", true, G::none, true, false}, &gas_pressure_gradient},
        {{"gas_volume_fraction", "-", true, G::none, true, false}, &gas_volume_fraction},
        {{"gas_density", "kg/m3", true, G::none, true, false}, &gas_density},
        {{"gas_drag_law", "kg/s, kg/m, s/m", true, G::none, true, false}, &gas_drag_law},
        {{"drag_coefficient_sum", "kg/s", true, G::none, true, false}, &drag_coefficient_sum},
        {{"drag_momentum_sum", "N", true, G::none, true, false}, &drag_momentum_sum},
    };
    m_fields.insert(m_fields.end(), coupling.begin(), coupling.end());
}

const FieldEntry* ParticleStore::field(const std::string& name) const {
    for (const auto& f : m_fields)
        if (f.info.name == name) return &f;
    return nullptr;
}

void ParticleStore::resize(std::size_t n) {
    for (auto& f : m_fields) std::visit([n](auto* vec) { vec->resize(n); }, f.data);
    if (m_owned > n) m_owned = n;
}

void ParticleStore::add(std::uint64_t pid, int mat, double r, double m, const Vec3& pos,
                        const Vec3& vel, const Vec3& w) {
    PYROBED_VERIFY(n_ghost() == 0, "add() with ghosts present");
    const std::size_t i = n_local();
    resize(i + 1);
    id[i] = pid;
    material[i] = mat;
    radius[i] = r;
    mass[i] = m;
    derive(i, i + 1);
    x[i] = pos;
    x_at_build[i] = pos;
    v[i] = vel;
    omega[i] = w;
    m_owned = i + 1;
}

void ParticleStore::derive(std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) {
        inv_mass[i] = 1.0 / mass[i];
        inv_inertia[i] = 1.0 / (0.4 * mass[i] * radius[i] * radius[i]); // solid sphere
    }
}

void ParticleStore::compact_owned(const std::vector<char>& keep) {
    PYROBED_VERIFY(keep.size() == m_owned, "keep mask size");
    clear_ghosts();
    for (auto& f : m_fields)
        std::visit(
            [&](auto* vec) {
                std::size_t k = 0;
                for (std::size_t i = 0; i < m_owned; ++i)
                    if (keep[i]) (*vec)[k++] = (*vec)[i];
            },
            f.data);
    std::size_t kept = 0;
    for (char c : keep) kept += c ? 1 : 0;
    m_owned = kept;
    resize(kept);
}

void ParticleStore::permute_owned(std::span<const std::size_t> order) {
    PYROBED_VERIFY(order.size() == m_owned, "permutation size");
    for (auto& f : m_fields)
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                std::vector<T> tmp(m_owned);
                for (std::size_t k = 0; k < m_owned; ++k) tmp[k] = (*vec)[order[k]];
                std::copy(tmp.begin(), tmp.end(), vec->begin());
            },
            f.data);
}

} // namespace pyrobed::particles
