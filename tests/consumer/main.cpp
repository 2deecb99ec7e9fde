// Uses the installed voxroad headers and libraries (see tests/consumer/CMakeLists.txt).
#include <iostream>

#include "voxroad/grid/occupancy_grid.hpp"
#include "voxroad/io/nrrd.hpp"

int main() {
  voxroad::OccupancyGrid grid(4, 3, 2, 0.1);
  grid.set(voxroad::Voxel{1, 2, 1}, voxroad::kOccupied);
  const bool ok = grid.size() == 24 && grid.countOccupied() == 1 &&
                  grid.isOccupied(voxroad::Voxel{1, 2, 1}) && grid.isFree(0, 0, 0) &&
                  !grid.isFree(-1, 0, 0);
  std::cout << "voxroad consumer: " << grid.nx() << "x" << grid.ny() << "x" << grid.nz()
            << " grid, " << grid.countOccupied() << " occupied voxel(s): " << (ok ? "ok" : "FAILED")
            << "\n";
  return ok ? 0 : 1;
}
