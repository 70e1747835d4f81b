#pragma once
// Moving grid fields onto another Layout of the same grid (docs/fluid.md, "Rebalancing with the
// gas on"): after the cut planes change, every owned entry goes from its old owner to its new
// one. Owned sets are boxes, so each pair of ranks exchanges the intersection of the sender's
// old box and the receiver's new box, packed in Field::for_each order on both sides: no indices
// travel and the values arrive bit for bit. One MPI_Alltoallv for all fields together.
#include "grid/field.hpp"

#include <vector>

namespace pyrobed::grid {

/// to[q]'s owned entries = from[q]'s (same geometry and stagger, layouts on the same
/// communicator, any cuts). Ghosts of `to` are left untouched (complete them afterwards).
/// Collective over the layouts' communicator.
void redistribute(const std::vector<const Field*>& from, const std::vector<Field*>& to);

} // namespace pyrobed::grid
