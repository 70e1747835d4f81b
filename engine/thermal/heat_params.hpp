#pragma once
// Parameters of particle heat transfer (PHYSICS.md §3.4; docs/heat-transfer.md). Plain structs:
// the case schema (simulation/) fills them from [heat], [[materials]] and [[insert]].
#include <vector>

namespace pyrobed::thermal {

/// The thermal properties of one material (required for every material of a scene with heat).
struct ThermalMaterial {
    double heat_capacity = 0.0;  // c_p, J/(kg K)
    double conductivity = 0.0;   // k, W/(m K)
    double youngs_modulus = 0.0; // E, Pa (the soft-spring correction of the contact radius)
    double poisson_ratio = 0.0;  // ν
};

enum class ContactConduction {
    none,
    batchelor_obrien,          // R_c from the linear spring's overlap
    batchelor_obrien_corrected // R_c from the Hertzian overlap of the same force (eq. 34-35)
};

enum class WallThermal { adiabatic, fixed };

struct HeatParams {
    bool enabled = false;
    bool convection = false; // Gunn convection to the gas (needs a gas phase)
    ContactConduction contact = ContactConduction::none;
    bool pfp = false;          // Rong-Horio particle-fluid-particle conduction (needs a gas)
    double lens_factor = 0.0;  // fluid lens radius / larger particle radius (paper: 1.04)
    double min_gap_m = 0.0;    // s_min of the PFP integral, m (1e-6 [S])
    long long every_steps = 1; // heat step every N DEM steps (explicit, T_p += N Δt q/(m c))
    WallThermal walls = WallThermal::adiabatic;
    double wall_temperature_k = 0.0;      // fixed walls
    double wall_conductivity_w_m_k = 0.0; // fixed walls: the wall material's k
    /// per material (the case's materials order)
    std::vector<ThermalMaterial> materials;
    /// initial temperature of the particles of each [[insert]] (the case's order), K
    std::vector<double> insert_temperature_k;
};

} // namespace pyrobed::thermal
