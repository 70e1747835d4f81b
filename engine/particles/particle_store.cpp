#include "particles/particle_store.hpp"

#include "base/error.hpp"

#include <cmath>

namespace pyrobed::particles {

ParticleStore::ParticleStore() {
    using G = GhostMode;
    // The particle core. Columns: migrates, ghost, checkpointed, exported (VTK), recorded
    // (analysis). Every core field is required in a checkpoint (no restart default).
    const auto core = [](const char* name, const char* unit, bool migrates, G ghost, bool ckpt,
                         bool exported, bool recorded) {
        return FieldInfo{name, unit, migrates, ghost, ckpt, exported, recorded, {}, "particles"};
    };
    m_fields = {
        {core("id", "-", true, G::at_build, true, true, true), &id},
        {core("material", "-", true, G::at_build, true, true, true), &material},
        {core("radius", "m", true, G::at_build, true, true, false), &radius},
        {core("mass", "kg", true, G::at_build, true, true, false), &mass},
        {core("inv_mass", "1/kg", true, G::none, false, false, false), &inv_mass},
        {core("inv_inertia", "1/(kg m2)", true, G::none, false, false, false), &inv_inertia},
        {core("position", "m", true, G::every_step, true, true, true), &x},
        {core("velocity", "m/s", true, G::every_step, true, true, true), &v},
        {core("angular_velocity", "rad/s", true, G::every_step, true, true, false), &omega},
        {core("force", "N", true, G::none, true, false, false), &force},
        {core("torque", "N m", true, G::none, true, false, false), &torque},
        {core("x_at_build", "m", false, G::none, true, false, false), &x_at_build},
    };
}

void ParticleStore::field_error(const std::string& what) const {
    throw InternalError("particle field registry: " + what);
}

const FieldEntry* ParticleStore::field(const std::string& name) const {
    for (const auto& f : m_fields)
        if (f.info.name == name) return &f;
    return nullptr;
}

void ParticleStore::set_ghost_mode(const std::string& name, GhostMode mode) {
    for (auto& f : m_fields)
        if (f.info.name == name) {
            f.info.ghost = mode;
            return;
        }
    field_error("set_ghost_mode: no field '" + name + "'");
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
