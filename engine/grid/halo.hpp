#pragma once
// Halo exchange of grid fields (docs/grid.md), the Cabana gather/scatter pair on a grid.
// Stages x, then y, then z, each sending the whole stored extent of the other axes, so edge
// and corner ghosts fill through two or three hops (like the particle GhostPlan). One message
// per neighbour and stage, non-blocking (Irecv first, then Isend, Waitall). Periodic axes wrap
// (the neighbour may be this rank itself); at physical walls nothing is sent and the ghosts are
// left to the boundary conditions. Collective over the layout's communicator.
#include "grid/field.hpp"

namespace pyrobed::grid {

/// Copy owned values into the neighbours' ghost layers: afterwards every ghost that is not
/// beyond a physical wall holds its owner's value (periodic images included; for face fields
/// the shared face hi holds the upper neighbour's face lo).
void exchange(Field& f);

/// The reverse: add every ghost entry that has an owner into the owner's value (for deposits
/// that spill over block faces), then zero those ghosts. Stages z, y, x, so corner
/// contributions travel to diagonal owners. Ghosts beyond a physical wall are not owned by
/// anyone: they are left as they are (the deposition clips or folds them), so the sum over all
/// owned entries plus the wall ghosts is conserved exactly.
void reverse_sum(Field& f);

} // namespace pyrobed::grid
