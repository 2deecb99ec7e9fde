#include "voxroad/geometry/lattice_volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {

namespace {
constexpr double kMaxLatticeCells = 17179869184.0;  // 2^34: 2 GiB of bits

/// Sets bits first..last (inclusive) of a bit array, a word at a time.
void setBits(std::vector<std::uint64_t>& bits, std::uint64_t first, std::uint64_t last) {
  const std::uint64_t w0 = first >> 6;
  const std::uint64_t w1 = last >> 6;
  const std::uint64_t head = ~std::uint64_t{0} << (first & 63);
  const std::uint64_t tail = ~std::uint64_t{0} >> (63 - (last & 63));
  if (w0 == w1) {
    bits[w0] |= head & tail;
    return;
  }
  bits[w0] |= head;
  for (std::uint64_t w = w0 + 1; w < w1; ++w)
    bits[w] = ~std::uint64_t{0};
  bits[w1] |= tail;
}

}  // namespace

double unionVolumeOnLattice(const std::vector<const HPolytope*>& polytopes, const AlignedBox& clip,
                            double cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) {
    throwInputError("unionVolumeOnLattice: cell_m must be positive, got ", cell_m);
  }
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
  std::vector<std::uint64_t> bits((static_cast<std::size_t>(total) + 63) / 64, 0);
  auto centre = [&](int axis, std::int64_t i) { return clip.lo[axis] + (i + 0.5) * cell_m; };
  auto firstIndexAtOrAbove = [&](int axis, double v) {
    return std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::ceil((v - clip.lo[axis]) / cell_m - 0.5)), 0, n[axis]);
  };
  auto lastIndexAtOrBelow = [&](int axis, double v) {
    return std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((v - clip.lo[axis]) / cell_m - 0.5)), -1, n[axis] - 1);
  };
  for (const HPolytope* poly : polytopes) {
    const std::vector<Eigen::Vector3d> verts = poly->vertices();
    if (verts.empty()) continue;
    Eigen::Vector3d lo = verts.front(), hi = verts.front();
    for (const auto& v : verts) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const auto& A = poly->A();
    const auto& b = poly->b();
    const std::int64_t z0 = firstIndexAtOrAbove(2, lo.z() - kGeometryTolerance);
    const std::int64_t z1 = lastIndexAtOrBelow(2, hi.z() + kGeometryTolerance);
    const std::int64_t y0 = firstIndexAtOrAbove(1, lo.y() - kGeometryTolerance);
    const std::int64_t y1 = lastIndexAtOrBelow(1, hi.y() + kGeometryTolerance);
    for (std::int64_t k = z0; k <= z1; ++k) {
      const double z = centre(2, k);
      for (std::int64_t j = y0; j <= y1; ++j) {
        const double y = centre(1, j);
        double xlo = -std::numeric_limits<double>::infinity();
        double xhi = std::numeric_limits<double>::infinity();
        bool empty = false;
        for (int r = 0; r < poly->rows() && !empty; ++r) {
          const double rhs = b[r] + kGeometryTolerance - A(r, 1) * y - A(r, 2) * z;
          const double ax = A(r, 0);
          if (ax > 0.0) {
            xhi = std::min(xhi, rhs / ax);
          } else if (ax < 0.0) {
            xlo = std::max(xlo, rhs / ax);
          } else if (rhs < 0.0) {
            empty = true;
          }
        }
        if (empty || xlo > xhi) continue;
        const std::int64_t i0 = firstIndexAtOrAbove(0, xlo);
        const std::int64_t i1 = lastIndexAtOrBelow(0, xhi);
        if (i0 > i1) continue;
        const std::int64_t base = n[0] * (j + n[1] * k);
        setBits(bits, static_cast<std::uint64_t>(base + i0), static_cast<std::uint64_t>(base + i1));
      }
    }
  }
  std::uint64_t count = 0;
  for (std::uint64_t w : bits)
    count += static_cast<std::uint64_t>(__builtin_popcountll(w));
  return static_cast<double>(count) * cell_m * cell_m * cell_m;
}

}  // namespace voxroad
