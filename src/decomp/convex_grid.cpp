// Convex-grid expansion (legacy rules L1-L6 and shape-aware checks S1-S4).
//
// The rule numbers in the comments refer to docs/convex-grid.md. The implementation keeps
// the reference behaviour's data layout (border cell lists in insertion order, edge lines grown
// cyclically) because the order of those lists decides which 2D seed a layer starts from, but
// replaces its per-attempt allocations: edge lines are contiguous runs stored as (front cell,
// length), grid membership is a per-voxel stamp, and every buffer lives in the scratch.
#include "voxroad/decomp/convex_grid.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr int kFaces = 6;
constexpr int kEdges = 12;

// Face f expands along direction kFaceAxis[f] with sign kFaceSign[f]: -y, +x, +y, -x, +z, -z.
constexpr int kFaceAxis[kFaces] = {1, 0, 1, 0, 2, 2};
constexpr int kFaceSign[kFaces] = {-1, 1, 1, -1, 1, -1};
// In-plane directions d_j of face f, j = 0..3 (X_f, Y_f, -X_f, -Y_f), each given as the face
// whose expansion direction it equals (adjFace of the spec).
constexpr int kAdjFace[kFaces][4] = {{1, 4, 3, 5}, {2, 4, 0, 5}, {3, 4, 1, 5},
                                     {0, 4, 2, 5}, {0, 1, 2, 3}, {0, 3, 2, 1}};
// Bounding-box edge shared by face f and face kAdjFace[f][j].
constexpr int kAdjEdge[kFaces][4] = {{0, 1, 2, 3},  {8, 5, 0, 4}, {10, 9, 8, 11},
                                     {2, 6, 10, 7}, {1, 5, 9, 6}, {3, 7, 11, 4}};
// Index, in the adjacent face's own j numbering, of the direction pointing back to face f.
constexpr int kAdjLimit[kFaces][4] = {{2, 0, 0, 0}, {2, 1, 0, 3}, {2, 2, 0, 2},
                                      {2, 3, 0, 1}, {1, 1, 1, 1}, {3, 3, 3, 3}};
// The two faces of each edge, in polytope row order.
constexpr int kEdgeFaces[kEdges][2] = {{0, 1}, {0, 4}, {0, 3}, {0, 5}, {1, 5}, {1, 4},
                                       {3, 4}, {3, 5}, {1, 2}, {2, 4}, {2, 3}, {2, 5}};
// The first six attempts belong to the first cycle (rule S2).
constexpr int kFirstCycleAttempts = kFaces;

// A voxel with its coordinates and linear index (16 bytes; grids have < 2^31 voxels).
struct Cell {
  std::int32_t c[3];
  std::int32_t lin;
};

struct Corner {
  int slope = 0;
  int direction = -1;  // -1: undetermined, else a face index
  bool fixed = false;
  int steps = 0;
  int creator = -1;  // the face whose layer made the chamfer
  Voxel anchor;      // that layer's extreme cell: the chamfer plane passes by its corner
};

// A growable array of cells written in place (no value-initialisation, no per-call allocation
// once warm), reused across calls.
class CellBuffer {
 public:
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Cell* begin() const { return data_.get(); }
  const Cell* end() const { return data_.get() + size_; }
  const Cell& front() const { return data_[0]; }
  void clear() { size_ = 0; }
  void truncate(std::size_t n) { size_ = n; }
  /// Makes room for `extra` more cells; appendUnchecked may then be called that many times.
  void reserveExtra(std::size_t extra) {
    if (size_ + extra <= capacity_) return;
    const std::size_t capacity = std::max(2 * capacity_, size_ + extra);
    std::unique_ptr<Cell[]> data(new Cell[capacity]);
    std::copy(begin(), end(), data.get());
    data_.swap(data);
    capacity_ = capacity;
  }
  Cell& appendUnchecked() { return data_[size_++]; }
  void pushBack(const Cell& c) {
    reserveExtra(1);
    appendUnchecked() = c;
  }
  void append(const Cell* first, const Cell* last) {
    reserveExtra(static_cast<std::size_t>(last - first));
    for (; first != last; ++first)
      appendUnchecked() = *first;
  }
  void swap(CellBuffer& other) noexcept {
    data_.swap(other.data_);
    std::swap(size_, other.size_);
    std::swap(capacity_, other.capacity_);
  }

 private:
  std::unique_ptr<Cell[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

struct Border {
  CellBuffer cells;
  int limits[4] = {0, 0, 0, 0};
};

// Working state of one 2D layer growth (rule 3.3). Edge line j is a contiguous run of cells;
// its real cells (those above the grid) are exactly the reference's real[j] list, in the same
// order, because grid membership does not change during a growth. So only their number is
// tracked while growing, and the cells are read back from the line when a rule needs them.
struct LayerWork {
  CellBuffer layer;    // real cells in insertion order (the new border)
  Cell line_front[4];  // edge line j: contiguous run starting here ...
  int line_length[4];  // ... of this many cells, running along d_{j+1}
  int line_coord[4];   // coordinate of edge line j along d_j
  int real_count[4];   // real cells of edge line j
  int extent[4];       // largest coordinate along d_j of the layer's cells (Part A.2)
};

}  // namespace

struct ConvexGridScratch::Impl {
  std::vector<std::uint32_t> stamp;  // stamp[v] == current: v is in the convex grid
  std::uint32_t current = 0;
  std::int32_t stride[3] = {1, 1, 1};
  int dims[3] = {0, 0, 0};
  Border borders[kFaces];
  Corner corners[kEdges];
  bool valid[kFaces];
  Cell face_voxel[kFaces];
  LayerWork main_work;
  LayerWork dry_work;
  std::vector<Cell> side_cells;
  CellBuffer real_cells;
  std::size_t grid_voxels = 0;  // voxels in the convex grid so far

  void prepare(const OccupancyGrid& grid);
  bool inGrid(std::int32_t lin) const { return stamp[static_cast<std::size_t>(lin)] == current; }
};

void ConvexGridScratch::Impl::prepare(const OccupancyGrid& grid) {
  if (stamp.size() != grid.size()) {
    stamp.assign(grid.size(), 0);
    current = 0;
  }
  if (current == UINT32_MAX) {
    std::fill(stamp.begin(), stamp.end(), 0);
    current = 0;
  }
  ++current;  // stamp 0 never marks a voxel
  dims[0] = grid.nx();
  dims[1] = grid.ny();
  dims[2] = grid.nz();
  stride[0] = 1;
  stride[1] = grid.nx();
  stride[2] = grid.nx() * grid.ny();  // < 2^31: OccupancyGrid limits its size
}

ConvexGridScratch::ConvexGridScratch() : impl_(std::make_unique<Impl>()) {}
ConvexGridScratch::~ConvexGridScratch() = default;
ConvexGridScratch::ConvexGridScratch(ConvexGridScratch&&) noexcept = default;
ConvexGridScratch& ConvexGridScratch::operator=(ConvexGridScratch&&) noexcept = default;

ExpansionMode parseExpansionMode(const std::string& name) {
  if (name == "legacy") return ExpansionMode::kLegacy;
  if (name == "shape_aware" || name == "shape-aware") return ExpansionMode::kShapeAware;
  throwInputError("mode: expected 'legacy' or 'shape_aware', got '", name, "'");
}

const char* toString(ExpansionMode mode) {
  return mode == ExpansionMode::kLegacy ? "legacy" : "shape_aware";
}

void DecompositionOptions::validate() const {
  if (mode != ExpansionMode::kLegacy && mode != ExpansionMode::kShapeAware) {
    throwInputError("DecompositionOptions.mode: unknown value ", static_cast<int>(mode));
  }
  if (max_expansions < 0) {
    throwInputError("DecompositionOptions.max_expansions: must be >= 0, got ", max_expansions);
  }
}

namespace {

// The expansion of one seed. Holds references into the scratch.
class Expander {
 public:
  Expander(const OccupancyGrid& grid, const DecompositionOptions& options,
           ConvexGridScratch::Impl& s)
      : grid_(grid), cells_(grid.cells().data()), options_(options), s_(s) {}

  Region run(const Voxel& seed, ExpansionStats* stats);

 private:
  struct DryRun {
    bool valid = true;
    int slopes[4] = {0, 0, 0, 0};
  };

  std::int32_t step(int face) const { return kFaceSign[face] * s_.stride[kFaceAxis[face]]; }
  static int coord(const Cell& c, int face) { return kFaceSign[face] * c.c[kFaceAxis[face]]; }
  Cell moved(const Cell& c, int face) const {
    Cell out = c;
    out.c[kFaceAxis[face]] += kFaceSign[face];
    out.lin += step(face);
    return out;
  }
  bool inMap(const Cell& c) const {
    return c.c[0] >= 0 && c.c[1] >= 0 && c.c[2] >= 0 && c.c[0] < s_.dims[0] &&
           c.c[1] < s_.dims[1] && c.c[2] < s_.dims[2];
  }
  bool freeAt(std::int32_t lin) const { return cells_[lin] == kFree; }
  // Shape-aware "empty": inside the map and free (other regions do not exist for a growth).
  bool emptyAt(const Cell& c) const { return inMap(c) && freeAt(c.lin); }
  bool sideIsEmpty(const Cell* begin, const Cell* end, int face) const;

  void permittedLimits(int face, const int limits[4], const Corner* corners, int lim[4]) const;
  bool findSeed(int face, const CellBuffer& cells, const int lim[4], Cell* seed) const;
  void growLayer(int face, const Cell& seed, const int lim[4], LayerWork& w) const;
  void appendRealCells(int face, const LayerWork& w, int j, CellBuffer& out) const;
  void measureExtents(int face, LayerWork& w) const;
  void appendExtremeCells(int face, const LayerWork& w, const CellBuffer& layer, int j,
                          CellBuffer& out) const;
  static std::int64_t area(const int lim[4]) {
    return static_cast<std::int64_t>(lim[0] + lim[2]) * (lim[1] + lim[3]);
  }
  static std::int64_t layerArea(const LayerWork& w) {
    return static_cast<std::int64_t>(w.extent[0] + w.extent[2]) * (w.extent[1] + w.extent[3]);
  }
  DryRun dryRun(int face, const CellBuffer& cells, const int limits[4], const Corner* corners12);
  AttemptOutcome attempt(int face, int iteration);
  void commit(int face, const Corner tmp[4]);
  Region buildRegion(const Voxel& seed) const;

  const OccupancyGrid& grid_;
  const std::uint8_t* cells_;
  const DecompositionOptions& options_;
  ConvexGridScratch::Impl& s_;
};

bool Expander::sideIsEmpty(const Cell* begin, const Cell* end, int face) const {
  if (begin == end) return false;
  for (const Cell* c = begin; c != end; ++c) {
    if (!emptyAt(moved(*c, face))) return false;
  }
  return true;
}

// Rule 3.1: the layer's permitted rectangle, shrunk by the chamfers of its four edges.
void Expander::permittedLimits(int face, const int limits[4], const Corner* corners12,
                               int lim[4]) const {
  for (int j = 0; j < 4; ++j) {
    const Corner& c = corners12[kAdjEdge[face][j]];
    lim[j] = limits[j];
    if (c.slope <= 0) continue;
    if (c.fixed) {
      if (c.direction != face) {
        if (c.steps >= c.slope) lim[j] -= 1;
      } else {
        lim[j] -= c.slope;
      }
    } else if (c.direction == face) {
      lim[j] -= c.slope;
    }
  }
}

// Rule 3.2: the first border cell (in list order) whose outer neighbour is a free in-map voxel
// inside the permitted rectangle. Every in-map voxel may join (Part A.4).
bool Expander::findSeed(int face, const CellBuffer& cells, const int lim[4], Cell* seed) const {
  for (const Cell& c : cells) {
    const Cell q = moved(c, face);
    if (!inMap(q) || !freeAt(q.lin)) continue;
    bool ok = true;
    for (int j = 0; j < 4 && ok; ++j)
      ok = coord(q, kAdjFace[face][j]) <= lim[j];
    if (ok) {
      *seed = q;
      return true;
    }
  }
  return false;
}

// Rule 3.3: grow the new layer as a rectangle from its 2D seed, cycling over d_0..d_3. A cell is
// real when the voxel under it belongs to the grid; a real occupied cell stops that direction.
void Expander::growLayer(int face, const Cell& seed, const int lim[4], LayerWork& w) const {
  const std::int32_t under = -step(face);
  w.layer.clear();
  w.layer.pushBack(seed);
  for (int j = 0; j < 4; ++j) {
    w.line_front[j] = seed;
    w.line_length[j] = 1;
    w.line_coord[j] = coord(seed, kAdjFace[face][j]);
    w.real_count[j] = 1;  // the 2D seed lies above the grid
  }
  bool active[4] = {true, true, true, true};
  int remaining = 4;
  for (int k = 0; remaining > 0; k = (k + 1) & 3) {
    if (!active[k]) continue;
    if (w.line_coord[k] + 1 > lim[k]) {
      active[k] = false;
      --remaining;
      continue;
    }
    const int dir = kAdjFace[face][k];              // d_k
    const int along = kAdjFace[face][(k + 1) & 3];  // lines run along d_{k+1}
    // Shift edge line k by d_k and classify its cells. Cells are handled as scalars and written
    // field by field: building a Cell on the stack and copying it stalls on store forwarding in
    // this hot loop.
    const Cell& old_front = w.line_front[k];
    int along_delta[3] = {0, 0, 0};
    along_delta[kFaceAxis[along]] = kFaceSign[along];
    int f[3] = {old_front.c[0], old_front.c[1], old_front.c[2]};
    f[kFaceAxis[dir]] += kFaceSign[dir];
    const std::int32_t first_lin = old_front.lin + step(dir);
    const std::int32_t along_step = step(along);
    const int n = w.line_length[k];
    const std::size_t layer_size = w.layer.size();
    w.layer.reserveExtra(static_cast<std::size_t>(n));
    bool blocked = false;
    bool first_real = false, last_real = false;
    int cx = f[0], cy = f[1], cz = f[2];
    std::int32_t lin = first_lin;
    for (int t = 0; t < n; ++t) {
      if (s_.inGrid(lin + under)) {
        if (!freeAt(lin)) {
          blocked = true;
          break;
        }
        Cell& kept = w.layer.appendUnchecked();
        kept.c[0] = cx;
        kept.c[1] = cy;
        kept.c[2] = cz;
        kept.lin = lin;
        first_real |= t == 0;
        last_real = t == n - 1;
      }
      cx += along_delta[0];
      cy += along_delta[1];
      cz += along_delta[2];
      lin += along_step;
    }
    if (blocked) {
      w.layer.truncate(layer_size);
      active[k] = false;
      --remaining;
      continue;
    }
    const int back = n - 1;
    Cell& front = w.line_front[k];
    front.c[0] = f[0];
    front.c[1] = f[1];
    front.c[2] = f[2];
    front.lin = first_lin;
    w.line_coord[k] += 1;
    w.real_count[k] = static_cast<int>(w.layer.size() - layer_size);
    // The side lines gain the corner cells: line k-1 at its back, line k+1 at its front.
    const int before = (k + 3) & 3, after = (k + 1) & 3;
    w.line_length[before] += 1;
    w.line_length[after] += 1;
    Cell& after_front = w.line_front[after];
    after_front.c[0] = f[0] + along_delta[0] * back;
    after_front.c[1] = f[1] + along_delta[1] * back;
    after_front.c[2] = f[2] + along_delta[2] * back;
    after_front.lin = first_lin + along_step * back;
    w.real_count[before] += first_real ? 1 : 0;
    w.real_count[after] += last_real ? 1 : 0;
  }
  measureExtents(face, w);
}

// The layer's extent along each d_j: the coordinate of edge line j when it holds real cells.
// When it holds none, cells that the perpendicular lines added after line j last had real cells
// can lie beyond that coordinate, so the extent is measured over the layer's cells. (The
// reference takes the last non-empty line's coordinate: the recorded border then ends short of
// the layer, the next layer's shrink goes unseen and the polytope leaves its grid.)
void Expander::measureExtents(int face, LayerWork& w) const {
  for (int j = 0; j < 4; ++j) {
    if (w.real_count[j] > 0) {
      w.extent[j] = w.line_coord[j];
      continue;
    }
    const int dir = kAdjFace[face][j];
    int extent = coord(w.layer.front(), dir);
    for (const Cell& c : w.layer)
      extent = std::max(extent, coord(c, dir));
    w.extent[j] = extent;
  }
}

// Appends the layer's cells at its extent along d_j: the real cells of edge line j, in line
// order, when it has any; else the cells of `layer` (w's layer, wherever it is held now) at that
// coordinate, in layer order.
void Expander::appendExtremeCells(int face, const LayerWork& w, const CellBuffer& layer, int j,
                                  CellBuffer& out) const {
  if (w.real_count[j] > 0) {
    appendRealCells(face, w, j, out);
    return;
  }
  const int dir = kAdjFace[face][j];
  for (const Cell& c : layer) {
    if (coord(c, dir) == w.extent[j]) out.pushBack(c);
  }
}

// Appends the real cells of edge line j (those above the grid), in line order, to `out`.
void Expander::appendRealCells(int face, const LayerWork& w, int j, CellBuffer& out) const {
  const std::int32_t under = -step(face);
  const int along = kAdjFace[face][(j + 1) & 3];
  const int axis = kFaceAxis[along], sign = kFaceSign[along];
  const std::int32_t along_step = step(along);
  const Cell& front = w.line_front[j];
  out.reserveExtra(static_cast<std::size_t>(w.real_count[j]));
  std::int32_t lin = front.lin;
  int a = front.c[axis];
  for (int t = 0; t < w.line_length[j]; ++t, lin += along_step, a += sign) {
    if (!s_.inGrid(lin + under)) continue;
    Cell& c = out.appendUnchecked();
    c.c[0] = front.c[0];
    c.c[1] = front.c[1];
    c.c[2] = front.c[2];
    c.c[axis] = a;
    c.lin = lin;
  }
}

// The dry runs E1/E2 of rule S4: limits, 2D seed, growth, area test and the slopes that new
// corners would get; the legacy rules L2-L6 are not applied (as in the reference).
Expander::DryRun Expander::dryRun(int face, const CellBuffer& cells, const int limits[4],
                                  const Corner* corners12) {
  DryRun out;
  if (!s_.valid[face]) {
    out.valid = false;
    return out;
  }
  int lim[4];
  permittedLimits(face, limits, corners12, lim);
  for (int j = 0; j < 4; ++j)
    out.slopes[j] = corners12[kAdjEdge[face][j]].slope;
  Cell seed2d;
  if (!findSeed(face, cells, lim, &seed2d)) return out;  // no layer: counts as valid
  LayerWork& w = s_.dry_work;
  growLayer(face, seed2d, lim, w);
  if (2 * layerArea(w) < area(lim)) out.valid = false;
  for (int j = 0; j < 4; ++j) {
    if (out.slopes[j] != 0) continue;
    const int d = limits[j] - w.extent[j];
    if (d > 0) out.slopes[j] = d;
  }
  return out;
}

AttemptOutcome Expander::attempt(int face, int iteration) {
  if (!s_.valid[face]) return AttemptOutcome::kFaceInactive;
  const bool shape_aware = options_.mode == ExpansionMode::kShapeAware;
  Border& border = s_.borders[face];
  int lim[4];
  permittedLimits(face, border.limits, s_.corners, lim);
  Cell seed2d;
  if (!findSeed(face, border.cells, lim, &seed2d)) return AttemptOutcome::kNoSeed;
  LayerWork& w = s_.main_work;
  growLayer(face, seed2d, lim, w);

  // S1: soft rejection when the new layer's rectangle is below half of the permitted one. The
  // extents are the layer's own (never an empty edge line's, Part A.2).
  const bool soft_area = shape_aware && 2 * layerArea(w) < area(lim);

  // Rules L1-L6 on temporary copies of the four edge corners.
  Corner tmp[4];
  int new_state[4] = {0, 0, 0, 0};  // 1: C2 (direction unknown), 2: C1 (direction fixed)
  bool soft_first_cycle = false;
  for (int j = 0; j < 4; ++j)
    tmp[j] = s_.corners[kAdjEdge[face][j]];
  for (int j = 0; j < 4; ++j) {
    Corner& c = tmp[j];
    const int d = border.limits[j] - w.extent[j];
    VOXROAD_ASSERT(d >= 0, "a layer can only shrink");
    const int other = kAdjFace[face][j];
    if (c.slope == 0) {
      if (d > 0) {  // L1: a new chamfer at this edge
        s_.real_cells.clear();
        appendExtremeCells(face, w, w.layer, j, s_.real_cells);
        const Cell& extreme = s_.real_cells.front();
        c.creator = face;
        c.anchor = Voxel{extreme.c[0], extreme.c[1], extreme.c[2]};
        c.slope = c.steps = d;
        if (d > 1) c.direction = face;
        new_state[j] = d > 1 ? 2 : 1;
        if (shape_aware && iteration < kFirstCycleAttempts) soft_first_cycle = true;  // S2
      }
    } else if (c.fixed) {
      if (c.direction == face || c.direction == -1) {
        // L2 (in both modes the layer is invalid: Part A.2).
        if (d > c.slope) {
          s_.valid[face] = false;
          return AttemptOutcome::kHardL2;
        }
      } else if (c.steps >= c.slope) {  // L3
        if (d > 1) {
          s_.valid[face] = false;
          return AttemptOutcome::kHardL3;
        }
        c.steps = 1;
      } else {
        if (d != 0) {
          s_.valid[face] = false;
          return AttemptOutcome::kHardL3;
        }
        c.steps += 1;
      }
    } else if (c.direction == -1) {  // L4
      if (d == 0) {
        c.direction = other;
        c.steps += 1;
        c.slope += 1;
      } else if (d == 1) {
        c.fixed = true;
      } else {
        s_.valid[face] = false;
        return AttemptOutcome::kHardL4;
      }
    } else if (c.direction == face) {  // L5
      c.slope = d;
      c.fixed = true;
    } else {  // L6
      if (d == 0) {
        c.slope += 1;
        c.steps += 1;
      } else if (d == 1) {
        c.fixed = true;
        c.steps = 1;
      } else {
        s_.valid[face] = false;
        return AttemptOutcome::kHardL6;
      }
    }
  }
  if (soft_area) return AttemptOutcome::kSoftArea;
  if (soft_first_cycle) return AttemptOutcome::kSoftFirstCycle;

  const bool any_new = new_state[0] || new_state[1] || new_state[2] || new_state[3];
  if (shape_aware && any_new) {
    // S3, first check: the cells beyond the new corner's side are all empty (C1), and for C2
    // also the adjacent face's border row next to this face.
    for (int j = 0; j < 4; ++j) {
      if (!new_state[j]) continue;
      s_.real_cells.clear();
      appendExtremeCells(face, w, w.layer, j, s_.real_cells);
      const bool first = sideIsEmpty(s_.real_cells.begin(), s_.real_cells.end(), face);
      bool second = true;
      if (new_state[j] == 1) {
        const int g = kAdjFace[face][j];
        const int back = kAdjLimit[face][j];
        const Border& gb = s_.borders[g];
        s_.side_cells.clear();
        for (const Cell& c : gb.cells) {
          if (coord(c, kAdjFace[g][back]) == gb.limits[back]) s_.side_cells.push_back(c);
        }
        second = sideIsEmpty(s_.side_cells.data(), s_.side_cells.data() + s_.side_cells.size(), g);
      }
      if (first && second) {
        s_.valid[face] = false;
        return AttemptOutcome::kHardFirstCheck;
      }
    }

    // S4, second check. E1: a dry run of the same face as if the new corners did not exist,
    // with the new layer tentatively in the grid.
    int new_limits[4];
    for (int j = 0; j < 4; ++j)
      new_limits[j] = w.extent[j];
    Corner corners_e1[kEdges];
    std::copy(std::begin(s_.corners), std::end(s_.corners), corners_e1);
    for (int j = 0; j < 4; ++j) {
      if (!new_state[j]) corners_e1[kAdjEdge[face][j]] = tmp[j];
    }
    for (const Cell& c : w.layer)
      s_.stamp[static_cast<std::size_t>(c.lin)] = s_.current;
    const DryRun e1 = dryRun(face, w.layer, new_limits, corners_e1);
    for (const Cell& c : w.layer)
      s_.stamp[static_cast<std::size_t>(c.lin)] = 0;
    if (e1.valid) {
      for (int j = 0; j < 4; ++j) {
        if (new_state[j] == 2 && e1.slopes[j] < tmp[j].slope) {
          s_.valid[face] = false;
          return AttemptOutcome::kHardSecondCheckE1;
        }
      }
      // E2: a dry run of the adjacent face without the new layer; if the corner vanishes in
      // both dry runs, the layer is rejected (softly, as in the reference).
      for (int j = 0; j < 4; ++j) {
        if (new_state[j] != 1) continue;
        const int g = kAdjFace[face][j];
        const DryRun e2 = dryRun(g, s_.borders[g].cells, s_.borders[g].limits, s_.corners);
        if (e2.valid && e2.slopes[kAdjLimit[face][j]] == 0 && e1.slopes[j] == 0) {
          return AttemptOutcome::kSoftSecondCheckE2;
        }
      }
    }
  }
  commit(face, tmp);
  return AttemptOutcome::kAccepted;
}

// Rule 3.5: the layer becomes the face's border; corners are stored; faces beside an edge
// without chamfer gain the layer's edge cells (lateral insertion); the layer joins the grid.
void Expander::commit(int face, const Corner tmp[4]) {
  LayerWork& w = s_.main_work;
  Border& border = s_.borders[face];
  border.cells.swap(w.layer);
  for (int j = 0; j < 4; ++j) {
    border.limits[j] = w.extent[j];
    s_.corners[kAdjEdge[face][j]] = tmp[j];
    if (tmp[j].slope == 0) {  // the layer kept its extent (d = 0)
      Border& side = s_.borders[kAdjFace[face][j]];
      appendExtremeCells(face, w, border.cells, j, side.cells);
      side.limits[kAdjLimit[face][j]] += 1;
    }
  }
  s_.face_voxel[face] = border.cells.front();
  s_.grid_voxels += border.cells.size();
  for (const Cell& c : border.cells)
    s_.stamp[static_cast<std::size_t>(c.lin)] = s_.current;
}

Region Expander::buildRegion(const Voxel& seed) const {
  Region region;
  region.seed = seed;
  // Box from the face voxels: each face plane bounds the outermost layer.
  Voxel lo{s_.face_voxel[3].c[0], s_.face_voxel[0].c[1], s_.face_voxel[5].c[2]};
  Voxel hi{s_.face_voxel[1].c[0], s_.face_voxel[2].c[1], s_.face_voxel[4].c[2]};
  region.box = VoxelBox{lo, hi};
  // The runs by scanning the box in linear order.
  for (int z = lo.z; z <= hi.z; ++z) {
    for (int y = lo.y; y <= hi.y; ++y) {
      const std::size_t row = grid_.linearIndex(lo.x, y, z);
      for (int x = 0; x <= hi.x - lo.x; ++x) {
        if (s_.stamp[row + x] == s_.current) {
          region.voxels.push_back(static_cast<std::uint32_t>(row + x));
        }
      }
    }
  }
  region.voxels.shrink_to_fit();
  RegionShape shape;
  for (int e = 0; e < kEdges; ++e) {
    const Corner& c = s_.corners[e];
    if (c.slope <= 0) continue;
    const int fa = kEdgeFaces[e][0], fb = kEdgeFaces[e][1];
    RegionShape::Chamfer& chamfer = shape.chamfers[static_cast<std::size_t>(e)];
    chamfer.slope = c.slope;
    chamfer.steep = c.direction == fa ? 0 : 1;
    chamfer.creator = c.creator == fa ? 0 : 1;
    const int anchor[3] = {c.anchor.x, c.anchor.y, c.anchor.z};
    chamfer.anchor = {anchor[kFaceAxis[fa]], anchor[kFaceAxis[fb]]};
  }
  region.polytope_raw = rawPolytopeOf(grid_.frame(), region.box, shape);
  region.shape = shape;
  region.polytope =
      options_.remove_redundant ? region.polytope_raw.removeRedundant() : region.polytope_raw;
  if (options_.compute_interior_point) {
    const ChebyshevBall ball = interiorBall(region.polytope, grid_.frame());
    region.interior_point_m = ball.centre;
    region.inscribed_radius_m = ball.radius_m;
  } else {
    region.interior_point_m = grid_.centreOf(seed);
    region.inscribed_radius_m = 0.0;
  }
  return region;
}

Region Expander::run(const Voxel& seed, ExpansionStats* stats) {
  const Cell s{{seed.x, seed.y, seed.z}, static_cast<std::int32_t>(grid_.linearIndex(seed))};
  for (int f = 0; f < kFaces; ++f) {
    Border& b = s_.borders[f];
    b.cells.clear();
    b.cells.pushBack(s);
    b.limits[0] = coord(s, kAdjFace[f][0]);
    b.limits[1] = coord(s, kAdjFace[f][1]);
    b.limits[2] = coord(s, kAdjFace[f][2]);
    b.limits[3] = coord(s, kAdjFace[f][3]);
    s_.valid[f] = true;
    s_.face_voxel[f] = s;
  }
  for (Corner& c : s_.corners)
    c = Corner{};
  s_.stamp[static_cast<std::size_t>(s.lin)] = s_.current;
  s_.grid_voxels = 1;
  // An attempt reads only the state that commits and stopped faces change (borders, limits,
  // corners, grid membership, active faces) plus, in the first cycle, the attempt number (S2).
  // So a later attempt of a face with no commit and no stopped face since its last rejection
  // would repeat that rejection: it is not run again. Saturated regions spend most of their
  // attempts there.
  constexpr std::int64_t kNever = -1;
  std::int64_t changes = 0;  // commits and stopped faces so far
  std::int64_t rejected_at[kFaces] = {kNever, kNever, kNever, kNever, kNever, kNever};
  AttemptOutcome rejection[kFaces] = {};
  for (int i = 0; i < options_.max_expansions; ++i) {
    const int face = i % kFaces;
    AttemptOutcome outcome;
    if (rejected_at[face] == changes) {
      outcome = rejection[face];
    } else {
      const bool was_active = s_.valid[face];
      outcome = attempt(face, i);
      if (outcome == AttemptOutcome::kAccepted || was_active != s_.valid[face]) {
        ++changes;
      } else if (i >= kFirstCycleAttempts) {
        rejected_at[face] = changes;
        rejection[face] = outcome;
      }
    }
    if (stats) (*stats)[outcome] += 1;
  }
  return buildRegion(seed);
}

}  // namespace

HPolytope rawPolytopeOf(const VoxelFrame& frame, const VoxelBox& box, const RegionShape& shape) {
  const double half = 0.5 * frame.resolutionM();
  const int lo[3] = {box.lo.x, box.lo.y, box.lo.z};
  const int hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  // At most one row per edge and per face: fixed-capacity storage, no allocation.
  Eigen::Matrix<double, kEdges + kFaces, 3, Eigen::RowMajor> A;
  Eigen::Matrix<double, kEdges + kFaces, 1> b;
  int rows = 0;
  for (int e = 0; e < kEdges; ++e) {
    const RegionShape::Chamfer& c = shape.chamfers[static_cast<std::size_t>(e)];
    if (c.slope <= 0) continue;
    const int faces[2] = {kEdgeFaces[e][0], kEdgeFaces[e][1]};
    const int steep = faces[c.steep], flat = faces[1 - c.steep];
    const int creator = faces[c.creator], other = faces[1 - c.creator];
    // The anchor cell's corner where the creating layer meets the other face: the cell's outer
    // side towards `other`, its inner side towards `creator`. The edge's own axis does not
    // enter the plane.
    int anchor[3] = {lo[0], lo[1], lo[2]};
    anchor[kFaceAxis[faces[0]]] = c.anchor[0];
    anchor[kFaceAxis[faces[1]]] = c.anchor[1];
    Vec3 offset = Vec3::Zero();
    offset[kFaceAxis[other]] += kFaceSign[other] * half;
    offset[kFaceAxis[creator]] -= kFaceSign[creator] * half;
    const Vec3 position = frame.centreOf(Voxel{anchor[0], anchor[1], anchor[2]}) + offset;
    Vec3 n = Vec3::Zero();
    n[kFaceAxis[steep]] += c.slope * kFaceSign[steep];
    n[kFaceAxis[flat]] += kFaceSign[flat];
    A.row(rows) = n.transpose();
    b[rows] = n.dot(position);
    ++rows;
  }
  for (int f = 0; f < kFaces; ++f) {
    int face_voxel[3] = {lo[0], lo[1], lo[2]};
    face_voxel[kFaceAxis[f]] = kFaceSign[f] > 0 ? hi[kFaceAxis[f]] : lo[kFaceAxis[f]];
    Vec3 n = Vec3::Zero();
    n[kFaceAxis[f]] = kFaceSign[f];
    const Vec3 p = frame.centreOf(Voxel{face_voxel[0], face_voxel[1], face_voxel[2]}) + half * n;
    A.row(rows) = n.transpose();
    b[rows] = n.dot(p);
    ++rows;
  }
  return HPolytope(A.topRows(rows), b.head(rows));
}

int chamferAxis(int edge, int k) {
  VOXROAD_ASSERT(edge >= 0 && edge < kEdges && (k == 0 || k == 1), "chamferAxis: no such edge");
  return kFaceAxis[kEdgeFaces[edge][k]];
}

std::string shapeProblem(const RegionShape& shape, const VoxelBox& box) {
  constexpr std::int32_t kMaxSlope = 1 << 20;
  const int lo[3] = {box.lo.x, box.lo.y, box.lo.z};
  const int hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  for (int e = 0; e < kEdges; ++e) {
    const RegionShape::Chamfer& c = shape.chamfers[static_cast<std::size_t>(e)];
    if (c.slope < 0 || c.slope > kMaxSlope) {
      return detail::concat("chamfer ", e, " has slope ", c.slope, ", outside [0, ", kMaxSlope,
                            "]");
    }
    if (c.steep > 1 || c.creator > 1) {
      return detail::concat("chamfer ", e, " names a face other than 0 or 1");
    }
    if (c.slope == 0) {
      if (!(c == RegionShape::Chamfer{})) {
        return detail::concat("chamfer ", e, " has slope 0 but other fields set");
      }
      continue;
    }
    for (int k = 0; k < 2; ++k) {
      const int axis = kFaceAxis[kEdgeFaces[e][k]];
      if (c.anchor[static_cast<std::size_t>(k)] < lo[axis] ||
          c.anchor[static_cast<std::size_t>(k)] > hi[axis]) {
        return detail::concat("chamfer ", e, " has its anchor outside the region's box");
      }
    }
  }
  return {};
}

Region growRegion(const OccupancyGrid& grid, const Voxel& seed, const DecompositionOptions& options,
                  ConvexGridScratch& scratch, ExpansionStats* stats) {
  options.validate();
  if (!grid.inside(seed)) {
    throwInputError("growRegion: seed voxel (", seed.x, ", ", seed.y, ", ", seed.z,
                    ") is outside the map of ", grid.nx(), " x ", grid.ny(), " x ", grid.nz(),
                    " voxels");
  }
  if (!grid.isFree(seed)) {
    throwInputError("growRegion: seed voxel (", seed.x, ", ", seed.y, ", ", seed.z,
                    ") is occupied");
  }
  ConvexGridScratch::Impl& s = *scratch.impl_;
  s.prepare(grid);
  return Expander(grid, options, s).run(seed, stats);
}

Region growRegion(const OccupancyGrid& grid, const Voxel& seed,
                  const DecompositionOptions& options) {
  ConvexGridScratch scratch;
  return growRegion(grid, seed, options, scratch);
}

}  // namespace voxroad
