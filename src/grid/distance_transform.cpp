#include "voxroad/grid/distance_transform.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "dilation.hpp"
#include "internal/run_on_threads.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Lines along y and z are strided in memory; gathering this many neighbouring lines at once
// turns each strided access into a run of contiguous floats (whole cache lines).
constexpr std::size_t kBatch = 32;

/// 1D squared distance transform of Felzenszwalb & Huttenlocher: the lower envelope of the
/// parabolas (q - p)^2 + f(p) over all sites p with finite f. Scratch buffers are sized once.
///
/// All values are integers (squared voxel distances), so the envelope is built and read in
/// 64-bit integer arithmetic, exactly: intersections are compared by cross-multiplication, and
/// each parabola's samples are the integer range from where it overtakes its predecessor
/// (a ceiling division) to where its successor overtakes it, written without a test per
/// sample. Lines are shorter than 2^20 voxels and values below 2^42, so products fit.
class LowerEnvelope {
 public:
  explicit LowerEnvelope(std::size_t max_length)
      : site_(max_length), f_(max_length), lifted_(max_length), from_(max_length + 1) {}

  /// Replaces line[0..n) by its 1D squared distance transform.
  void transform(float* line, std::size_t n) {
    std::size_t k = 0;  // number of parabolas in the envelope
    for (std::size_t q = 0; q < n; ++q) {
      if (line[q] == kInf) continue;
      const auto iq = static_cast<std::int64_t>(q);
      const auto fq = static_cast<std::int64_t>(line[q]);
      const std::int64_t lifted = fq + iq * iq;
      // Drop the last parabola p while q's parabola overtakes it no later than p overtook its
      // predecessor r: (F(q) - F(p)) / (q - p) <= (F(p) - F(r)) / (p - r) with F = f + x^2.
      while (k >= 2) {
        const std::int64_t p = site_[k - 1], r = site_[k - 2];
        if ((lifted - lifted_[k - 1]) * (p - r) > (lifted_[k - 1] - lifted_[k - 2]) * (iq - p)) {
          break;
        }
        --k;
      }
      site_[k] = iq;
      f_[k] = fq;
      lifted_[k] = lifted;
      ++k;
    }
    if (k == 0) return;  // no site on this line: every value stays +infinity
    // Parabola j is the lowest (ties to the later one) on samples [from_[j], from_[j + 1]):
    // j + 1 takes over at the first q >= 0 with 2 q (s_{j+1} - s_j) >= F_{j+1} - F_j.
    const auto length = static_cast<std::int64_t>(n);
    from_[0] = 0;
    for (std::size_t j = 1; j < k; ++j) {
      const std::int64_t num = lifted_[j] - lifted_[j - 1];
      const std::int64_t den = 2 * (site_[j] - site_[j - 1]);
      const std::int64_t q = num > 0 ? (num + den - 1) / den : 0;
      from_[j] = std::clamp(q, from_[j - 1], length);
    }
    from_[k] = length;
    for (std::size_t j = 0; j < k; ++j) {
      for (std::int64_t q = from_[j]; q < from_[j + 1]; ++q) {
        const std::int64_t d = q - site_[j];
        line[q] = static_cast<float>(d * d + f_[j]);
      }
    }
  }

 private:
  // The envelope's parabolas by increasing site: site, f at the site, f + site^2; and the
  // first sample each one is the lowest on.
  std::vector<std::int64_t> site_, f_, lifted_, from_;
};

/// Runs the 1D transform on `count` neighbouring lines of `length` samples: line b starts at
/// data[first + b] and its samples are `stride` apart.
void transformLines(float* data, std::size_t first, std::size_t count, std::size_t length,
                    std::size_t stride, std::vector<float>& batch, LowerEnvelope& envelope) {
  for (std::size_t b0 = 0; b0 < count; b0 += kBatch) {
    const std::size_t nb = std::min(kBatch, count - b0);
    float* base = data + first + b0;
    for (std::size_t t = 0; t < length; ++t) {
      const float* src = base + t * stride;
      for (std::size_t b = 0; b < nb; ++b) {
        batch[b * length + t] = src[b];
      }
    }
    for (std::size_t b = 0; b < nb; ++b) {
      envelope.transform(batch.data() + b * length, length);
    }
    for (std::size_t t = 0; t < length; ++t) {
      float* dst = base + t * stride;
      for (std::size_t b = 0; b < nb; ++b) {
        dst[b] = batch[b * length + t];
      }
    }
  }
}

}  // namespace

std::vector<float> squaredDistanceTransformVoxels(const OccupancyGrid& grid, int threads) {
  return detail::squaredDistanceTransformVoxels(grid, threads, true);
}

std::vector<float> detail::squaredDistanceTransformVoxels(const OccupancyGrid& grid, int threads,
                                                          bool along_z) {
  const std::size_t nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  constexpr std::size_t kMaxAxisVoxels = std::size_t{1} << 20;  // exact integer envelopes
  if (std::max({nx, ny, nz}) > kMaxAxisVoxels) {
    throwInputError("squaredDistanceTransformVoxels: the grid has ", nx, " x ", ny, " x ", nz,
                    " voxels; at most ", kMaxAxisVoxels, " per axis are supported");
  }
  if (threads < 1) {
    throwInputError("squaredDistanceTransformVoxels: threads must be >= 1, got ", threads);
  }
  std::vector<float> out(grid.size());
  if (out.empty()) return out;
  const std::uint8_t* cells = grid.cells().data();
  // Each pass transforms independent lines; every thread takes a contiguous share of them, so
  // the result does not depend on the thread count.

  // Pass 1 (x): along a row the sites are binary, so two sweeps give the nearest occupied voxel.
  runOnRanges(threads, ny * nz, [&](int, std::size_t first_row, std::size_t end_row) {
    for (std::size_t row = first_row; row < end_row; ++row) {
      const std::uint8_t* c = cells + row * nx;
      float* d = out.data() + row * nx;
      std::size_t last = nx;  // index of the last occupied voxel seen; nx = none yet
      for (std::size_t i = 0; i < nx; ++i) {
        if (c[i] != kFree) last = i;
        d[i] = last == nx ? kInf : static_cast<float>(i - last);
      }
      last = nx;
      for (std::size_t i = nx; i-- > 0;) {
        if (c[i] != kFree) last = i;
        if (last != nx) d[i] = std::min(d[i], static_cast<float>(last - i));
        d[i] *= d[i];
      }
    }
  });

  // Pass 2 (y): for each z slice, nx lines of ny samples with stride nx.
  if (ny > 1) {
    runOnRanges(threads, nz, [&](int, std::size_t first_z, std::size_t end_z) {
      std::vector<float> batch(kBatch * ny);
      LowerEnvelope envelope(ny);
      for (std::size_t z = first_z; z < end_z; ++z)
        transformLines(out.data(), z * nx * ny, nx, ny, nx, batch, envelope);
    });
  }
  // Pass 3 (z): for each y row, nx lines of nz samples with stride nx * ny.
  if (along_z && nz > 1) {
    runOnRanges(threads, ny, [&](int, std::size_t first_y, std::size_t end_y) {
      std::vector<float> batch(kBatch * nz);
      LowerEnvelope envelope(nz);
      for (std::size_t y = first_y; y < end_y; ++y)
        transformLines(out.data(), y * nx, nx, nz, nx * ny, batch, envelope);
    });
  }
  return out;
}

std::vector<float> distanceTransformM(const OccupancyGrid& grid) {
  std::vector<float> d = squaredDistanceTransformVoxels(grid);
  const double res = grid.resolutionM();
  for (float& v : d) {
    v = static_cast<float>(std::sqrt(static_cast<double>(v)) * res);
  }
  return d;
}

namespace {

/// 1D dilation along one axis: cell a becomes occupied when any cell of [a - window.before,
/// a + window.after] is. The array is viewed as [outer][length][inner] (inner = product of the
/// faster axes); a running count of occupied cells per inner position over the window makes
/// the pass O(size) for any window.
void dilateAxis(const std::uint8_t* src, std::uint8_t* dst, std::size_t outer, std::size_t length,
                std::size_t inner, detail::AxisWindow window, std::vector<std::uint32_t>& counts) {
  counts.assign(inner, 0);
  const std::size_t before = window.before, after = window.after;
  for (std::size_t o = 0; o < outer; ++o) {
    const std::uint8_t* s = src + o * length * inner;
    std::uint8_t* d = dst + o * length * inner;
    std::fill(counts.begin(), counts.end(), 0u);
    const std::size_t initial = after < length ? after + 1 : length;
    for (std::size_t a = 0; a < initial; ++a) {
      for (std::size_t i = 0; i < inner; ++i) {
        counts[i] += s[a * inner + i] != kFree;
      }
    }
    for (std::size_t a = 0; a < length; ++a) {
      for (std::size_t i = 0; i < inner; ++i) {
        d[a * inner + i] = counts[i] ? kOccupied : kFree;
      }
      if (after < length && a < length - after - 1) {
        const std::uint8_t* add = s + (a + after + 1) * inner;
        for (std::size_t i = 0; i < inner; ++i) {
          counts[i] += add[i] != kFree;
        }
      }
      if (a >= before) {
        const std::uint8_t* remove = s + (a - before) * inner;
        for (std::size_t i = 0; i < inner; ++i) {
          counts[i] -= remove[i] != kFree;
        }
      }
    }
  }
}

}  // namespace

void detail::dilate(OccupancyGrid& grid, const std::array<AxisWindow, 3>& windows) {
  if (grid.size() == 0) return;
  const std::size_t nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  std::vector<std::uint8_t> tmp(grid.size());
  std::vector<std::uint32_t> counts;
  std::uint8_t* cells = grid.cells().data();
  dilateAxis(cells, tmp.data(), ny * nz, nx, 1, windows[0], counts);
  dilateAxis(tmp.data(), cells, nz, ny, nx, windows[1], counts);
  dilateAxis(cells, tmp.data(), 1, nz, nx * ny, windows[2], counts);
  grid.cells().swap(tmp);
}

OccupancyGrid inflateVoxels26(const OccupancyGrid& grid, int voxels) {
  if (voxels < 0) throwInputError("inflateVoxels26: voxels must be non-negative, got ", voxels);
  if (voxels == 0 || grid.size() == 0) return grid;
  // A Chebyshev ball is a cube, so the 3D dilation is three 1D dilations.
  const auto r = static_cast<std::size_t>(voxels);
  OccupancyGrid out = grid;
  detail::dilate(out,
                 {detail::AxisWindow{r, r}, detail::AxisWindow{r, r}, detail::AxisWindow{r, r}});
  return out;
}

}  // namespace voxroad
