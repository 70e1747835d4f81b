#pragma once
// Parameters of the linear spring-dashpot law with Coulomb friction (PHYSICS.md §3.1).
#include <string>

namespace pyrobed::contact {

/// The law between two materials, or a material and the walls ([[contact.pairs]]).
struct PairLaw {
    std::string material_a;
    std::string material_b;                  // a material name or "wall"
    double stiffness_n_m = 0.0;              // k_n
    double restitution = 0.0;                // e_n in (0, 1]
    double friction = 0.0;                   // Coulomb μ >= 0
    double tangential_stiffness_ratio = 0.0; // k_t / k_n (MFiX default 2/7)
    double tangential_damping_ratio = 0.0;   // η_t / η_n (MFiX default 1/2)
    std::string where;                       // "file:line:col" of the table
};

} // namespace pyrobed::contact
