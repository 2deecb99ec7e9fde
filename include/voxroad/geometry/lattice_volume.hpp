/// @file
/// Volume of a union of polytopes, counted on a regular lattice of cell centres.
#pragma once

#include <vector>

#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad {

/// Volume (m^3) of the union of `polytopes` clipped to `clip`, counted on a lattice of cubic
/// cells of edge `cell_m` filling `clip` from its low corner: a cell counts once if its centre
/// lies in at least one polytope (tolerance kGeometryTolerance). Each polytope is scanned line
/// by line with its x-interval computed from the rows, so the cost is proportional to the
/// lattice points inside the polytopes' boxes. Polytopes must be bounded. `threads` threads
/// count slabs of layers along z (the result does not depend on it).
/// @throws InputError if cell_m is not positive, threads < 1 or the lattice would exceed 2^34
/// cells.
double unionVolumeOnLattice(const std::vector<const HPolytope*>& polytopes, const AlignedBox& clip,
                            double cell_m, int threads = 1);

}  // namespace voxroad
