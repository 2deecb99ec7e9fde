#include "voxroad/geometry/lattice_volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "internal/bit_array.hpp"
#include "internal/run_on_threads.hpp"
#include "voxroad/error.hpp"

namespace voxroad {

namespace {
constexpr double kMaxLatticeCells = 17179869184.0;  // 2^34: 2 GiB of bits
}  // namespace

double unionVolumeOnLattice(const std::vector<const HPolytope*>& polytopes, const AlignedBox& clip,
                            double cell_m, int threads) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) {
    throwInputError("unionVolumeOnLattice: cell_m must be positive, got ", cell_m);
  }
  if (threads < 1) throwInputError("unionVolumeOnLattice: threads must be >= 1, got ", threads);
  const Eigen::Vector3d extent = clip.hi - clip.lo;
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a) {
    n[a] =
        std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(extent[a] / cell_m + 1e-9)));
  }
  const double total = static_cast<double>(n[0]) * n[1] * n[2];
  if (total > kMaxLatticeCells) {
    throwInputError("unionVolumeOnLattice: ", total, " lattice cells exceed the limit");
  }
  if (total == 0) return 0.0;
  auto centre = [&](int axis, std::int64_t i) { return clip.lo[axis] + (i + 0.5) * cell_m; };
  auto firstIndexAtOrAbove = [&](int axis, double v) {
    return std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::ceil((v - clip.lo[axis]) / cell_m - 0.5)), 0, n[axis]);
  };
  auto lastIndexAtOrBelow = [&](int axis, double v) {
    return std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((v - clip.lo[axis]) / cell_m - 0.5)), -1, n[axis] - 1);
  };
  // Lattice boxes of the polytopes (from their vertices, polytope t, t + threads, ... on thread
  // t; empty polytopes are skipped).
  struct Extent {
    std::int64_t y0, y1, z0, z1;
  };
  std::vector<Extent> extents(polytopes.size(), Extent{0, -1, 0, -1});
  runOnThreads(threads, [&](int t) {
    for (std::size_t p = static_cast<std::size_t>(t); p < polytopes.size();
         p += static_cast<std::size_t>(threads)) {
      const std::vector<Eigen::Vector3d> verts = polytopes[p]->vertices();
      if (verts.empty()) continue;
      Eigen::Vector3d lo = verts.front(), hi = verts.front();
      for (const auto& v : verts) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      extents[p] = Extent{firstIndexAtOrAbove(1, lo.y() - kGeometryTolerance),
                          lastIndexAtOrBelow(1, hi.y() + kGeometryTolerance),
                          firstIndexAtOrAbove(2, lo.z() - kGeometryTolerance),
                          lastIndexAtOrBelow(2, hi.z() + kGeometryTolerance)};
    }
  });
  // Slab t of the lattice holds the layers [k_begin, k_end) with bits of its own, so that
  // threads never share a word; the count does not depend on the number of slabs. Four slabs per
  // thread, taken in turn: the polytopes crowd some layers more than others.
  const auto layers = static_cast<std::size_t>(n[2]);
  const std::size_t slabs = std::min(layers, 4 * static_cast<std::size_t>(threads));
  std::vector<std::uint64_t> counts(slabs, 0);
  runEach(threads, slabs, [&](std::size_t t) {
    const std::size_t first_layer = layers * t / slabs, end_layer = layers * (t + 1) / slabs;
    const auto k_begin = static_cast<std::int64_t>(first_layer);
    const auto k_end = static_cast<std::int64_t>(end_layer);
    const std::uint64_t cells = static_cast<std::uint64_t>(n[0] * n[1] * (k_end - k_begin));
    std::vector<std::uint64_t> bits((cells + 63) / 64, 0);
    // Rows of one polytope by the sign of their x coefficient, b + tolerance precomputed.
    struct Row {
      double ax, ay, az, c;
    };
    std::vector<Row> upper, lower, flat;
    std::vector<std::int64_t> layers_in;  // of a polytope whose x intervals do not depend on z
    for (std::size_t p = 0; p < polytopes.size(); ++p) {
      const Extent& e = extents[p];
      const std::int64_t z0 = std::max(e.z0, k_begin), z1 = std::min(e.z1, k_end - 1);
      if (z0 > z1 || e.y0 > e.y1) continue;
      const auto& A = polytopes[p]->A();
      const auto& b = polytopes[p]->b();
      upper.clear();
      lower.clear();
      flat.clear();
      for (int r = 0; r < polytopes[p]->rows(); ++r) {
        const Row row{A(r, 0), A(r, 1), A(r, 2), b[r] + kGeometryTolerance};
        (row.ax > 0.0 ? upper : row.ax < 0.0 ? lower : flat).push_back(row);
      }
      // The interval of x indices of lattice row (j, k), or none.
      const auto interval = [&](double y, double z, std::int64_t& i0, std::int64_t& i1) {
        for (const Row& r : flat) {
          if (r.c - r.ay * y - r.az * z < 0.0) return false;
        }
        double xlo = -std::numeric_limits<double>::infinity();
        double xhi = std::numeric_limits<double>::infinity();
        for (const Row& r : upper)
          xhi = std::min(xhi, (r.c - r.ay * y - r.az * z) / r.ax);
        for (const Row& r : lower)
          xlo = std::max(xlo, (r.c - r.ay * y - r.az * z) / r.ax);
        if (xlo > xhi) return false;
        i0 = firstIndexAtOrAbove(0, xlo);
        i1 = lastIndexAtOrBelow(0, xhi);
        return i0 <= i1;
      };
      const auto setRow = [&](std::int64_t j, std::int64_t k, std::int64_t i0, std::int64_t i1) {
        const std::int64_t base = n[0] * (j + n[1] * (k - k_begin));
        setBits(bits, static_cast<std::uint64_t>(base + i0), static_cast<std::uint64_t>(base + i1));
      };
      std::int64_t i0 = 0, i1 = -1;
      if (isPrism(*polytopes[p])) {
        // Every row with a z coefficient is a plane of constant z: a lattice row's interval
        // depends on y only, and whether a layer is inside on those planes only. The same bits
        // as the loop below: a zero z coefficient times z adds an exact zero.
        layers_in.clear();
        for (std::int64_t k = z0; k <= z1; ++k) {
          const double z = centre(2, k);
          const bool inside = std::all_of(flat.begin(), flat.end(), [&](const Row& r) {
            return r.ay != 0.0 || !(r.c - r.az * z < 0.0);
          });
          if (inside) layers_in.push_back(k);
        }
        if (layers_in.empty()) continue;
        const double z = centre(2, layers_in.front());
        for (std::int64_t j = e.y0; j <= e.y1; ++j) {
          if (!interval(centre(1, j), z, i0, i1)) continue;
          for (const std::int64_t k : layers_in)
            setRow(j, k, i0, i1);
        }
        continue;
      }
      for (std::int64_t k = z0; k <= z1; ++k) {
        const double z = centre(2, k);
        for (std::int64_t j = e.y0; j <= e.y1; ++j) {
          if (interval(centre(1, j), z, i0, i1)) setRow(j, k, i0, i1);
        }
      }
    }
    std::uint64_t count = 0;
    for (std::uint64_t w : bits)
      count += static_cast<std::uint64_t>(__builtin_popcountll(w));
    counts[t] = count;
  });
  std::uint64_t count = 0;
  for (std::uint64_t c : counts)
    count += c;
  return static_cast<double>(count) * cell_m * cell_m * cell_m;
}

}  // namespace voxroad
