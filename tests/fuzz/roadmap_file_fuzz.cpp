// Fuzz target: the roadmap file loader, both ways of loading; a version 5-8 input is also loaded
// with its deflated sections inflated and its checksums recomputed, so that mutations reach
// the section decoders behind the checksums.
#include <zlib.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "fuzz/fuzz_input.hpp"
#include "roadmap/file_codec.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

std::uint64_t getLe(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void putLe(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// The input as a version 5-8 file with every section stored and every checksum right; nullopt
// when its header or section table does not have the layout of those versions (6-8 share it).
std::optional<Bytes> resealed(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kMaxSections = 64;
  constexpr std::uint64_t kMaxDecoded = 1 << 20;
  if (size < 72) return std::nullopt;
  const std::uint64_t version = getLe(data + 8, 4);
  if (version < 5 || version > 8) return std::nullopt;
  std::size_t at = 68;
  for (int s = 0; s < 3; ++s) {
    if (at + 4 > size) return std::nullopt;
    at += 4 + getLe(data + at, 4);
  }
  at += version == 5 ? 68 : 84;
  if (at + 4 > size) return std::nullopt;
  const std::uint64_t count = getLe(data + at, 4);
  if (count > kMaxSections || at + 4 + 40 * count + 8 > size) return std::nullopt;
  Bytes out(data, data + at + 4 + 40 * count + 8);
  std::vector<Bytes> bodies;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint8_t* e = data + at + 4 + 40 * i;
    const std::uint64_t offset = getLe(e + 8, 8), stored = getLe(e + 16, 8);
    const std::uint64_t decoded = getLe(e + 24, 8);
    if (offset > size || stored > size - offset) return std::nullopt;
    Bytes body(data + offset, data + offset + stored);
    if (e[1] == 1 && decoded <= kMaxDecoded) {
      Bytes inflated(static_cast<std::size_t>(decoded));
      uLongf n = static_cast<uLongf>(decoded);
      if (uncompress(inflated.data(), &n, body.data(), static_cast<uLong>(body.size())) == Z_OK &&
          n == decoded) {
        body = std::move(inflated);
        out[at + 4 + 40 * i + 1] = 0;
      }
    }
    bodies.push_back(std::move(body));
  }
  std::uint64_t next = out.size();
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint8_t* e = out.data() + at + 4 + 40 * i;
    putLe(e + 8, next, 8);
    putLe(e + 16, bodies[i].size(), 8);
    if (e[1] == 0) putLe(e + 24, bodies[i].size(), 8);
    putLe(e + 32, voxroad::file_codec::fnv1a64(bodies[i].data(), bodies[i].size()), 8);
    next += bodies[i].size();
  }
  putLe(out.data() + out.size() - 8, voxroad::file_codec::fnv1a64(out.data(), out.size() - 8), 8);
  for (const Bytes& body : bodies)
    out.insert(out.end(), body.begin(), body.end());
  return out;
}

// Loads the file with and without its grids; without them, also asks for the regions at a few
// seeds, which decodes kept grid blocks.
void loadBothWays(const std::string& path) {
  for (const bool keep : {true, false}) {
    voxroad::RoadmapLoadOptions options;
    options.keep_voxels = keep;
    voxroad::fuzz::expectOnlyInputErrors([&] {
      const voxroad::Roadmap roadmap = voxroad::loadRoadmap(path, nullptr, options);
      if (keep) return;
      const std::vector<voxroad::Region>& regions = roadmap.regions();
      const std::size_t asked = std::min<std::size_t>(regions.size(), 8);
      for (std::size_t k = 0; k < asked; ++k) {
        const voxroad::Voxel& seed = regions[k * regions.size() / asked].seed;
        (void)roadmap.regionsHolding(roadmap.frame().linearIndex(seed));
      }
    });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  loadBothWays(voxroad::fuzz::writeInput("input.vrm", data, size));
  if (const std::optional<Bytes> sealed = resealed(data, size))
    loadBothWays(voxroad::fuzz::writeInput("resealed.vrm", sealed->data(), sealed->size()));
  return 0;
}
