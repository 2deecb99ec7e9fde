#include "voxroad/grid/forest_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

/// xoshiro256** seeded through splitmix64 (Blackman & Vigna). Written out here because the
/// standard distributions differ between standard libraries, and maps must be reproducible.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) {
    for (std::uint64_t& s : state_) {
      s = splitMix64(seed);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) with 53 random bits (like Python's random.random()).
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// a + (b - a) * U[0, 1), as Python's random.uniform.
  double uniform(double a, double b) { return a + (b - a) * uniform01(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitMix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  std::uint64_t state_[4];
};

/// Python's round(): nearest integer, halves to even (the default floating-point rounding mode).
double roundHalfEven(double v) {
  return std::nearbyint(v);
}

const char* axisName(int axis) {
  return axis == 0 ? "x" : axis == 1 ? "y" : "z";
}

}  // namespace

void ForestOptions::validate() const {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    throwInputError("ForestOptions: resolution_m must be positive and finite, got ", resolution_m);
  }
  double total_voxels = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(size_m[a]) || size_m[a] <= 0.0) {
      throwInputError("ForestOptions: size_m.", axisName(a), " must be positive and finite, got ",
                      size_m[a]);
    }
    const double n = roundHalfEven(size_m[a] / resolution_m);
    if (n < 1.0) {
      throwInputError("ForestOptions: size_m.", axisName(a), " = ", size_m[a],
                      " is less than one voxel of resolution_m = ", resolution_m);
    }
    total_voxels *= n;
  }
  if (total_voxels > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throwInputError("ForestOptions: size_m / resolution_m gives ", total_voxels,
                    " voxels, more than the supported 2^31 - 1");
  }
  if (obstacles < 0) throwInputError("ForestOptions: obstacles must be >= 0, got ", obstacles);
  if (!std::isfinite(min_side_m) || min_side_m < 0.0) {
    throwInputError("ForestOptions: min_side_m must be finite and >= 0, got ", min_side_m);
  }
  if (!std::isfinite(max_side_m) || max_side_m < min_side_m) {
    throwInputError("ForestOptions: max_side_m must be finite and >= min_side_m (", min_side_m,
                    "), got ", max_side_m);
  }
  if (max_side_m / resolution_m > 1e9) {
    throwInputError("ForestOptions: max_side_m = ", max_side_m, " is more than 1e9 voxels of ",
                    resolution_m, " m");
  }
  if (!(fill_probability >= 0.0 && fill_probability <= 1.0)) {
    throwInputError("ForestOptions: fill_probability must be in [0, 1], got ", fill_probability);
  }
  for (std::size_t p = 0; p < keep_free_m.size(); ++p) {
    for (int a = 0; a < 3; ++a) {
      const double c = keep_free_m[p][a];
      if (!std::isfinite(c) || c < 0.0 || c > size_m[a]) {
        throwInputError("ForestOptions: keep_free_m[", p, "].", axisName(a), " = ", c,
                        " is outside the map [0, ", size_m[a], "]");
      }
    }
  }
}

OccupancyGrid generateForest(const ForestOptions& options) {
  options.validate();
  const double res = options.resolution_m;
  std::int64_t dims[3];
  for (int a = 0; a < 3; ++a) {
    dims[a] = static_cast<std::int64_t>(roundHalfEven(options.size_m[a] / res));
  }
  OccupancyGrid grid(static_cast<int>(dims[0]), static_cast<int>(dims[1]),
                     static_cast<int>(dims[2]), res);
  Xoshiro256 rng(options.seed);

  for (int o = 0; o < options.obstacles; ++o) {
    // Draw order as in gen_forest_maps.py: side, then centre x, y, z.
    const double side_m = rng.uniform(options.min_side_m, options.max_side_m);
    const auto side = static_cast<std::int64_t>(roundHalfEven(side_m / res));
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double c = rng.uniform(0.0, options.size_m[a]);
      const std::int64_t start = static_cast<std::int64_t>(c / res) - side / 2;
      // Clipping the cube to the map keeps the generator's semantics: a random number is
      // drawn only for the cube's voxels inside the map.
      lo[a] = std::max<std::int64_t>(start, 0);
      hi[a] = std::min<std::int64_t>(start + side, dims[a]);
    }
    for (std::int64_t i = lo[0]; i < hi[0]; ++i) {
      for (std::int64_t j = lo[1]; j < hi[1]; ++j) {
        for (std::int64_t k = lo[2]; k < hi[2]; ++k) {
          if (rng.uniform01() < options.fill_probability) {
            grid.set(
                grid.linearIndex(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)),
                kOccupied);
          }
        }
      }
    }
  }

  for (const Vec3& p : options.keep_free_m) {
    std::int64_t centre[3];
    for (int a = 0; a < 3; ++a) {
      centre[a] = static_cast<std::int64_t>(p[a] / res);
    }
    for (std::int64_t i = centre[0] - 1; i <= centre[0] + 1; ++i) {
      for (std::int64_t j = centre[1] - 1; j <= centre[1] + 1; ++j) {
        for (std::int64_t k = centre[2] - 1; k <= centre[2] + 1; ++k) {
          const int x = static_cast<int>(i), y = static_cast<int>(j), z = static_cast<int>(k);
          if (grid.inside(x, y, z)) grid.set(grid.linearIndex(x, y, z), kFree);
        }
      }
    }
  }
  return grid;
}

}  // namespace voxroad
