// CollisionDetector: one Embree scene of user geometry (triangle boxes), rtcCollide of the scene
// with itself, shared-vertex and group filtering, then the exact tests of triangle_tests.cpp.
#include "engine/geometry/collision.h"

#include "engine/core/error.h"
#include "engine/core/parallel.h"
#include "engine/geometry/geodesic.h"
#include "engine/geometry/triangle_tests.h"

#include <embree3/rtcore.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <deque>
#include <mutex>
#include <string>

namespace tactile {

// ---------------------------------------------------------------------------------------------
// GroupFilter

GroupFilter::GroupFilter(int groups) : groups_(std::max(groups, 0)) {
  bits_.assign(size_t(groups_) * groups_, 0);
}

GroupFilter GroupFilter::all(int groups) {
  GroupFilter f(groups);
  std::fill(f.bits_.begin(), f.bits_.end(), 1);
  return f;
}

void GroupFilter::allow(int a, int b, bool on) {
  if (a < 0 || b < 0 || a >= groups_ || b >= groups_)
    throw Error("GroupFilter: group " + std::to_string(a < 0 || a >= groups_ ? a : b) +
                " out of range 0.." + std::to_string(groups_ - 1));
  bits_[size_t(a) * groups_ + b] = on;
  bits_[size_t(b) * groups_ + a] = on;
}

// ---------------------------------------------------------------------------------------------
// Embree device: one per process, created on first use (devices are thread-safe).

namespace {

RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d)
      throw Error("Embree: rtcNewDevice failed (error " +
                  std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    return d;
  }();
  return device;
}

void check_embree(const char* what) {
  RTCError e = rtcGetDeviceError(shared_device());
  if (e != RTC_ERROR_NONE)
    throw Error(std::string("Embree: ") + what + " failed (error " + std::to_string(int(e)) + ")");
}

// Candidate kinds the callback produces.
enum class Query { Intersect, Near };

} // namespace

// Triangles are grouped into patches of up to kPatch = 8 edge-connected triangles (grown once
// per topology over the welded mesh); the Embree user primitives are the patches, each with the
// box of its triangles' boxes. rtcCollide reports overlapping patch pairs; the callback finds
// the triangle pairs of the two patches whose boxes overlap (8-wide box tests, SSE), removes
// those sharing a vertex with a mask precomputed per adjacent patch pair, and runs the group
// filter and the exact test on the rest; pairs inside one patch are handled the same way.
// Measured on a 14k-triangle character, one Embree primitive per triangle gave ~245k callbacks
// per frame and ~9 ms of CPU in rtcCollide alone; with patches Embree's share is negligible.
constexpr int kPatch = 8;
// The per-patch passes (boxes, pairs inside a patch) are cheap (~0.1 ms at 20k triangles):
// spawning a thread for them cost more than it saved in measurements, so they run on the
// calling thread below this many patches.
constexpr int kParallelPatches = 16384;
// A posed triangle whose area is below this fraction of its reference area (its bone scaled
// below about 1 %) is collapsed: no surface to touch or penetrate. glTF clips scale bones to 0
// to hide parts; a body collapsed to a point would otherwise report every pair of its
// triangles (10k triangles: 5e7 pairs, tens of GB).
constexpr float kCollapsedArea = 1e-4f;

/// The boxes of one patch's triangles, lane x = the patch's x-th triangle (empty lanes never
/// overlap anything: lo = +inf, hi = -inf).
struct alignas(16) PatchBoxes {
  float v[6][kPatch]; // lo x, y, z, hi x, y, z
};

/// Bit x set when lane x of p overlaps box b (lo x, y, z, hi x, y, z).
inline unsigned overlap_mask(const PatchBoxes& p, const float* b) {
#if defined(__SSE2__)
  unsigned m = 0;
  for (int h = 0; h < kPatch; h += 4) {
    __m128 r = _mm_cmple_ps(_mm_load_ps(&p.v[0][h]), _mm_set1_ps(b[3]));
    r = _mm_and_ps(r, _mm_cmple_ps(_mm_set1_ps(b[0]), _mm_load_ps(&p.v[3][h])));
    r = _mm_and_ps(r, _mm_cmple_ps(_mm_load_ps(&p.v[1][h]), _mm_set1_ps(b[4])));
    r = _mm_and_ps(r, _mm_cmple_ps(_mm_set1_ps(b[1]), _mm_load_ps(&p.v[4][h])));
    r = _mm_and_ps(r, _mm_cmple_ps(_mm_load_ps(&p.v[2][h]), _mm_set1_ps(b[5])));
    r = _mm_and_ps(r, _mm_cmple_ps(_mm_set1_ps(b[2]), _mm_load_ps(&p.v[5][h])));
    m |= unsigned(_mm_movemask_ps(r)) << h;
  }
  return m;
#else
  unsigned m = 0;
  for (int x = 0; x < kPatch; ++x)
    m |= unsigned(p.v[0][x] <= b[3] && b[0] <= p.v[3][x] && p.v[1][x] <= b[4] &&
                  b[1] <= p.v[4][x] && p.v[2][x] <= b[5] && b[2] <= p.v[5][x])
         << x;
  return m;
#endif
}

struct CollisionDetector::Impl {
  int vertex_count = 0;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<std::array<uint32_t, 3>> welded; // canonical vertex ids, for the shared-vertex skip
  std::vector<int> groups;                     // empty: all in group 0
  GroupFilter filter{1};
  bool filter_all = true;             // every pair allowed (fast path)
  std::vector<TrianglePair> excluded; // sorted: never tested nor reported
  // Patch-level group test (when the filter is not `all` and groups are < 64): bit g of
  // patch_groups[p] set when one of p's triangles is in group g; patch_partners[p] the groups
  // allowed against any of them. Patches P, Q with no allowed pair (patch_partners[P] &
  // patch_groups[Q] == 0: e.g. two patches of one bone) are skipped before any box test.
  bool patch_prune = false;
  std::vector<uint64_t> patch_groups, patch_partners;

  // Patches: triangles in patch order (order[k] = triangle index), patch p owning
  // order[patch_start[p] .. patch_start[p + 1]).
  std::vector<uint32_t> order;
  std::vector<uint32_t> patch_start;
  // Shared-vertex masks: for patch p, the patches q >= p sharing a vertex with it, sorted, in
  // share_patch[share_start[p] .. share_start[p + 1]), and share_mask with bit x * 8 + y set
  // when p's x-th and q's y-th triangles share a (welded) vertex.
  std::vector<uint32_t> share_start, share_patch;
  std::vector<uint64_t> share_mask;
  // Per frame: the triangle boxes of each patch (inflated by `inflation`) and the patch boxes.
  std::vector<PatchBoxes> boxes;
  std::vector<std::array<float, 6>> patch_box;

  std::vector<float> positions; // vertex_count * 3
  // Per triangle: kCollapsedArea^2 * |cross|^2 of its reference pose. A posed triangle whose
  // |cross|^2 falls below it is collapsed (compute_boxes) and takes part in no query.
  std::vector<float> collapsed_below;
  bool have_positions = false;
  bool dirty = true;          // positions changed since the last commit
  float built_inflation = -1; // box inflation of the committed BVH
  float inflation = 0;        // requested for the next commit

  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;

  // Per-query collection: one buffer per thread, registered under the mutex.
  Query query = Query::Intersect;
  double near_distance = 0;
  uint64_t generation = 0;
  // Overlapping patch pairs of the current query, against a budget: a triangle soup (every
  // triangle's box across the body) reports almost every pair of patches, and the exact tests
  // would then run for minutes per frame. Over the budget the callbacks stop testing and run()
  // throws.
  std::atomic<size_t> patch_pairs_seen{0};
  size_t patch_pair_budget = 0;
  std::mutex mutex;
  struct Buffer {
    std::vector<NearTrianglePair> pairs;
    CollisionStats stats;
  };
  std::deque<Buffer> buffers;
  CollisionStats stats;

  ~Impl() {
    if (geometry) rtcReleaseGeometry(geometry);
    if (scene) rtcReleaseScene(scene);
  }

  int patch_count() const { return int(patch_start.size()) - 1; }

  tritest::D3 dvertex(uint32_t v) const {
    return {double(positions[3 * size_t(v)]), double(positions[3 * size_t(v) + 1]),
            double(positions[3 * size_t(v) + 2])};
  }

  bool groups_allowed(uint32_t a, uint32_t b) const {
    if (groups.empty()) return filter_all || filter.allowed(0, 0);
    if (filter_all) return groups[a] >= 0 && groups[b] >= 0;
    return filter.allowed(groups[a], groups[b]);
  }

  uint64_t shared(uint32_t p, uint32_t q) const {
    auto first = share_patch.begin() + share_start[p],
         last = share_patch.begin() + share_start[p + 1];
    auto it = std::lower_bound(first, last, q);
    return it != last && *it == q ? share_mask[size_t(it - share_patch.begin())] : 0;
  }

  Buffer& thread_buffer() {
    struct Slot {
      const Impl* owner = nullptr;
      uint64_t generation = 0;
      Buffer* buffer = nullptr;
    };
    thread_local Slot slot;
    if (slot.owner != this || slot.generation != generation) {
      std::lock_guard<std::mutex> lock(mutex);
      buffers.emplace_back();
      slot = {this, generation, &buffers.back()};
    }
    return *slot.buffer;
  }

  /// Groups the triangles into patches by breadth-first growth over shared welded edges, then
  /// precomputes the shared-vertex masks of the patch pairs.
  void build_patches(std::span<const Vec3> reference) {
    const uint32_t F = uint32_t(triangles.size());
    // Edge -> triangles, by sorting (min, max, triangle) records.
    std::vector<std::array<uint32_t, 3>> edges;
    edges.reserve(size_t(F) * 3);
    for (uint32_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k) {
        uint32_t a = welded[f][k], b = welded[f][(k + 1) % 3];
        if (a != b) edges.push_back({std::min(a, b), std::max(a, b), f});
      }
    std::sort(edges.begin(), edges.end());
    std::vector<uint32_t> adj_start(F + 1, 0), adj;
    auto for_each_neighbour_pair = [&](auto&& fn) {
      for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1])
          ++j;
        for (size_t x = i; x < j; ++x)
          for (size_t y = i; y < j; ++y)
            if (x != y) fn(edges[x][2], edges[y][2]);
        i = j;
      }
    };
    for_each_neighbour_pair([&](uint32_t a, uint32_t) { ++adj_start[a + 1]; });
    for (uint32_t f = 0; f < F; ++f)
      adj_start[f + 1] += adj_start[f];
    adj.resize(adj_start[F]);
    std::vector<uint32_t> fill(adj_start.begin(), adj_start.end() - 1);
    for_each_neighbour_pair([&](uint32_t a, uint32_t b) { adj[fill[a]++] = b; });

    std::vector<uint8_t> taken(F, 0);
    order.clear();
    order.reserve(F);
    patch_start.assign(1, 0);
    std::vector<uint32_t> queue;
    for (uint32_t seed = 0; seed < F; ++seed) {
      if (taken[seed]) continue;
      queue.assign(1, seed);
      taken[seed] = 1;
      for (size_t head = 0; head < queue.size(); ++head) {
        const uint32_t f = queue[head];
        order.push_back(f);
        for (uint32_t i = adj_start[f]; i < adj_start[f + 1] && queue.size() < size_t(kPatch); ++i)
          if (!taken[adj[i]]) {
            taken[adj[i]] = 1;
            queue.push_back(adj[i]);
          }
      }
      patch_start.push_back(uint32_t(order.size()));
    }

    // Patches along a Morton curve of their reference centroids, so patches that meet in space
    // are close in memory (the per-pair box reads were the measured hot spot).
    {
      const int P = patch_count();
      std::vector<Vec3> centre(static_cast<size_t>(P), Vec3::Zero());
      Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
      for (int p = 0; p < P; ++p) {
        for (uint32_t k = patch_start[p]; k < patch_start[p + 1]; ++k)
          for (uint32_t v : triangles[order[k]])
            centre[size_t(p)] += reference[v];
        centre[size_t(p)] /= float(3 * (patch_start[p + 1] - patch_start[p]));
        lo = lo.cwiseMin(centre[size_t(p)]), hi = hi.cwiseMax(centre[size_t(p)]);
      }
      const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-12f));
      std::vector<std::pair<uint64_t, int>> keys(static_cast<size_t>(P));
      for (int p = 0; p < P; ++p) {
        uint64_t code = 0;
        for (int a = 0; a < 3; ++a) {
          float t = std::clamp((centre[size_t(p)][a] - lo[a]) / extent[a], 0.0f, 1.0f);
          if (!std::isfinite(t)) t = 0;
          const uint64_t q = uint64_t(t * 1023.0f);
          for (int bit = 0; bit < 10; ++bit)
            code |= ((q >> bit) & 1u) << (3 * bit + a);
        }
        keys[size_t(p)] = {code, p};
      }
      std::sort(keys.begin(), keys.end());
      std::vector<uint32_t> new_order, new_start(1, 0);
      new_order.reserve(order.size());
      for (const auto& [code, p] : keys) {
        new_order.insert(new_order.end(), order.begin() + patch_start[p],
                         order.begin() + patch_start[p + 1]);
        new_start.push_back(uint32_t(new_order.size()));
      }
      order = std::move(new_order);
      patch_start = std::move(new_start);
    }

    // Shared-vertex masks: every pair of triangles around each welded vertex.
    std::vector<uint32_t> patch_of(F), local(F);
    for (int p = 0; p < patch_count(); ++p)
      for (uint32_t k = patch_start[p]; k < patch_start[p + 1]; ++k)
        patch_of[order[k]] = uint32_t(p), local[order[k]] = k - patch_start[p];
    std::vector<std::pair<uint32_t, uint32_t>> corners; // (welded vertex, triangle)
    corners.reserve(size_t(F) * 3);
    for (uint32_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k)
        if (k == 0 || welded[f][k] != welded[f][k - 1]) corners.push_back({welded[f][k], f});
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    std::vector<std::pair<uint64_t, uint64_t>> masks; // ((p << 32) | q, bit)
    for (size_t i = 0; i < corners.size();) {
      size_t j = i;
      while (j < corners.size() && corners[j].first == corners[i].first)
        ++j;
      for (size_t x = i; x < j; ++x)
        for (size_t y = i; y < j; ++y) {
          uint32_t a = corners[x].second, b = corners[y].second;
          uint32_t p = patch_of[a], q = patch_of[b];
          if (p > q || (p == q && local[a] >= local[b])) continue;
          masks.push_back({(uint64_t(p) << 32) | q, uint64_t(1) << (local[a] * kPatch + local[b])});
        }
      i = j;
    }
    std::sort(masks.begin(), masks.end());
    share_start.assign(size_t(patch_count()) + 1, 0);
    share_patch.clear();
    share_mask.clear();
    for (size_t i = 0; i < masks.size();) {
      uint64_t key = masks[i].first, bits = 0;
      for (; i < masks.size() && masks[i].first == key; ++i)
        bits |= masks[i].second;
      share_patch.push_back(uint32_t(key & 0xffffffffu));
      share_mask.push_back(bits);
      ++share_start[size_t(key >> 32) + 1];
    }
    for (int p = 0; p < patch_count(); ++p)
      share_start[p + 1] += share_start[p];

    boxes.assign(size_t(patch_count()), {});
    patch_box.assign(size_t(patch_count()), {});
  }

  void build_patch_groups() {
    patch_prune = false;
    patch_groups.clear();
    patch_partners.clear();
    if (groups.empty() || filter_all || filter.groups() > 64) return;
    std::vector<uint64_t> partners(size_t(filter.groups()), 0);
    for (int a = 0; a < filter.groups(); ++a)
      for (int b = 0; b < filter.groups(); ++b)
        if (filter.allowed(a, b)) partners[size_t(a)] |= uint64_t(1) << b;
    patch_groups.assign(size_t(patch_count()), 0);
    patch_partners.assign(size_t(patch_count()), 0);
    for (int p = 0; p < patch_count(); ++p)
      for (uint32_t k = patch_start[p]; k < patch_start[p + 1]; ++k) {
        const int g = groups[order[k]];
        if (g < 0) continue;
        patch_groups[size_t(p)] |= uint64_t(1) << g;
        patch_partners[size_t(p)] |= partners[size_t(g)];
      }
    patch_prune = true;
  }

  bool patches_may_pair(uint32_t P, uint32_t Q) const {
    return !patch_prune || (patch_partners[P] & patch_groups[Q]) != 0;
  }

  void compute_boxes() {
    const float e = inflation;
    parallel_for(
        patch_count(),
        [&](int begin, int end) {
          for (int p = begin; p < end; ++p) {
            PatchBoxes& pb = boxes[size_t(p)];
            std::array<float, 6> all = {INFINITY,  INFINITY,  INFINITY,
                                        -INFINITY, -INFINITY, -INFINITY};
            const uint32_t first = patch_start[p], n = patch_start[p + 1] - first;
            for (uint32_t x = 0; x < uint32_t(kPatch); ++x) {
              const float *p0 = nullptr, *p1 = nullptr, *p2 = nullptr;
              if (x < n) {
                const uint32_t f = order[first + x];
                const auto& t = triangles[f];
                p0 = &positions[3 * size_t(t[0])];
                p1 = &positions[3 * size_t(t[1])];
                p2 = &positions[3 * size_t(t[2])];
                if (collapsed(f, p0, p1, p2)) p0 = nullptr;
              }
              if (!p0) { // empty lane (or a collapsed triangle): overlaps nothing
                for (int a = 0; a < 3; ++a)
                  pb.v[a][x] = INFINITY, pb.v[3 + a][x] = -INFINITY;
                continue;
              }
              for (int a = 0; a < 3; ++a) {
                const float lo = std::min({p0[a], p1[a], p2[a]}) - e;
                const float hi = std::max({p0[a], p1[a], p2[a]}) + e;
                pb.v[a][x] = lo;
                pb.v[3 + a][x] = hi;
                all[a] = std::min(all[a], lo);
                all[3 + a] = std::max(all[3 + a], hi);
              }
            }
            if (all[0] > all[3]) { // every triangle collapsed: a point box, its lanes empty
              const float* v = &positions[3 * size_t(triangles[order[first]][0])];
              all = {v[0], v[1], v[2], v[0], v[1], v[2]};
            }
            patch_box[size_t(p)] = all;
          }
        },
        kParallelPatches);
  }

  /// Triangle f, posed at p0 p1 p2, has an area below kCollapsedArea of its reference area.
  bool collapsed(uint32_t f, const float* p0, const float* p1, const float* p2) const {
    const Eigen::Map<const Vec3> a(p0), b(p1), c(p2);
    return (b - a).cross(c - a).squaredNorm() < collapsed_below[f];
  }

  static void bounds_cb(const RTCBoundsFunctionArguments* args) {
    const Impl& s = *static_cast<const Impl*>(args->geometryUserPtr);
    const auto& b = s.patch_box[args->primID];
    RTCBounds* o = args->bounds_o;
    o->lower_x = b[0], o->lower_y = b[1], o->lower_z = b[2];
    o->upper_x = b[3], o->upper_y = b[4], o->upper_z = b[5];
  }

  /// Triangles k, l (patch order) have overlapping boxes and share no vertex: the group filter
  /// and the exact test.
  void test_pair(uint32_t k, uint32_t l, Buffer& out) {
    ++out.stats.box_pairs;
    if (order[k] > order[l]) std::swap(k, l);
    const uint32_t a = order[k], b = order[l];
    if (!groups_allowed(a, b)) return;
    if (!excluded.empty() &&
        std::binary_search(excluded.begin(), excluded.end(), TrianglePair{a, b}))
      return;
    ++out.stats.exact_tests;
    const auto &fa = triangles[a], &fb = triangles[b];
    const tritest::Tri ta = tritest::make_tri(dvertex(fa[0]), dvertex(fa[1]), dvertex(fa[2]));
    const tritest::Tri tb = tritest::make_tri(dvertex(fb[0]), dvertex(fb[1]), dvertex(fb[2]));
    if (query == Query::Intersect) {
      if (tritest::intersect(ta, tb, nullptr))
        out.pairs.push_back({{a, b}, 0, Vec3::Zero(), Vec3::Zero()});
    } else {
      tritest::D3 pa, pb;
      const double d = tritest::distance(ta, tb, pa, pb);
      if (d < near_distance || d == 0)
        out.pairs.push_back({{a, b}, float(d), pa.cast<float>(), pb.cast<float>()});
    }
  }

  /// Lane x of patch p as a box.
  void lane_box(uint32_t p, int x, float* b) const {
    for (int a = 0; a < 6; ++a)
      b[a] = boxes[p].v[a][x];
  }

  void patch_pair(uint32_t P, uint32_t Q, Buffer& out) {
    ++out.stats.patch_pairs;
    if (!patches_may_pair(P, Q)) return;
    const unsigned mp = overlap_mask(boxes[P], patch_box[Q].data());
    if (!mp) return;
    const unsigned mq = overlap_mask(boxes[Q], patch_box[P].data());
    if (!mq) return;
    const uint64_t share = shared(P, Q);
    float b[6];
    for (unsigned bits = mp; bits; bits &= bits - 1) {
      const int x = std::countr_zero(bits);
      lane_box(P, x, b);
      unsigned my = overlap_mask(boxes[Q], b) & mq & ~unsigned((share >> (x * kPatch)) & 0xffu);
      for (; my; my &= my - 1)
        test_pair(patch_start[P] + x, patch_start[Q] + std::countr_zero(my), out);
    }
  }

  void inside_patch(uint32_t P, Buffer& out) {
    if (!patches_may_pair(P, P)) return;
    const uint64_t share = shared(P, P);
    const int n = int(patch_start[P + 1] - patch_start[P]);
    float b[6];
    for (int x = 0; x + 1 < n; ++x) {
      lane_box(P, x, b);
      unsigned my = overlap_mask(boxes[P], b) & ~unsigned((share >> (x * kPatch)) & 0xffu);
      my &= ~((2u << x) - 1); // lanes y > x only
      for (; my; my &= my - 1)
        test_pair(patch_start[P] + x, patch_start[P] + std::countr_zero(my), out);
    }
  }

  static void collide_cb(void* user, RTCCollision* c, unsigned int n) {
    Impl& s = *static_cast<Impl*>(user);
    if (s.patch_pairs_seen.fetch_add(n, std::memory_order_relaxed) + n > 2 * s.patch_pair_budget)
      return; // both orders are reported: twice the budget
    Buffer& out = s.thread_buffer();
    for (unsigned int i = 0; i < n; ++i)
      if (c[i].primID0 < c[i].primID1) // the self-collision reports both orders: keep one
        s.patch_pair(c[i].primID0, c[i].primID1, out);
  }

  void commit() {
    if (!have_positions) throw Error("CollisionDetector: query before update() gave positions");
    if (!dirty && built_inflation == inflation) return;
    compute_boxes();
    rtcCommitGeometry(geometry);
    rtcCommitScene(scene);
    check_embree("rtcCommitScene");
    dirty = false;
    built_inflation = inflation;
  }

  std::vector<NearTrianglePair> run(Query q, float distance) {
    query = q;
    near_distance = distance;
    inflation = q == Query::Near ? 0.5f * distance * 1.0001f + 1e-30f : 0.0f;
    // An inflated BVH also serves exact intersection queries (more candidates, same answer):
    // reuse it when positions did not change rather than rebuilding.
    if (q == Query::Intersect && !dirty && built_inflation >= 0) inflation = built_inflation;
    commit();
    static std::atomic<uint64_t> counter{0};
    generation = ++counter; // unique across detectors: stale thread slots never match
    buffers.clear();
    if (!triangles.empty()) {
      patch_pairs_seen = 0;
      patch_pair_budget = 200 * size_t(patch_count()) + 20000;
      rtcCollide(scene, scene, &Impl::collide_cb, this);
      check_embree("rtcCollide");
      if (patch_pairs_seen > 2 * patch_pair_budget) {
        buffers.clear();
        throw Error("the mesh's triangles overlap far more than a body surface's (over " +
                    std::to_string(patch_pair_budget * kPatch * kPatch) +
                    " candidate pairs of its " + std::to_string(triangles.size()) +
                    " triangles: a triangle soup, or parts scaled far beyond the body?)");
      }
      // Pairs inside one patch (Embree does not pair a primitive with itself).
      parallel_for(
          patch_count(),
          [&](int begin, int end) {
            Buffer& out = thread_buffer();
            for (int p = begin; p < end; ++p)
              inside_patch(uint32_t(p), out);
          },
          kParallelPatches);
    }
    std::vector<NearTrianglePair> out;
    stats = {};
    size_t total = 0;
    for (auto& b : buffers) {
      stats.patch_pairs += b.stats.patch_pairs;
      stats.box_pairs += b.stats.box_pairs;
      stats.exact_tests += b.stats.exact_tests;
      total += b.pairs.size();
    }
    out.reserve(total);
    for (auto& b : buffers)
      out.insert(out.end(), b.pairs.begin(), b.pairs.end());
    buffers.clear();
    std::sort(out.begin(), out.end(),
              [](const NearTrianglePair& x, const NearTrianglePair& y) { return x.pair < y.pair; });
    stats.found = out.size();
    return out;
  }
};

CollisionDetector::CollisionDetector(std::span<const Vec3> reference_positions,
                                     std::span<const std::array<uint32_t, 3>> triangles,
                                     std::vector<int> triangle_groups,
                                     std::optional<GroupFilter> filter)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.vertex_count = int(reference_positions.size());
  s.triangles.assign(triangles.begin(), triangles.end());
  for (size_t f = 0; f < s.triangles.size(); ++f)
    for (uint32_t v : s.triangles[f])
      if (v >= uint32_t(s.vertex_count))
        throw Error("CollisionDetector: triangle " + std::to_string(f) + " uses vertex " +
                    std::to_string(v) + " of " + std::to_string(s.vertex_count));
  if (!triangle_groups.empty() && triangle_groups.size() != s.triangles.size())
    throw Error("CollisionDetector: " + std::to_string(triangle_groups.size()) +
                " triangle groups for " + std::to_string(s.triangles.size()) + " triangles");
  s.groups = std::move(triangle_groups);
  int max_group = 0;
  for (int g : s.groups)
    max_group = std::max(max_group, g);
  if (filter) {
    if (filter->groups() <= max_group)
      throw Error("CollisionDetector: group filter has " + std::to_string(filter->groups()) +
                  " groups, triangles use group " + std::to_string(max_group));
    s.filter = *filter;
    s.filter_all = false;
  } else {
    s.filter = GroupFilter::all(max_group + 1);
    s.filter_all = true;
  }
  std::vector<uint32_t> weld =
      weld_vertices(reference_positions, default_weld_tolerance(reference_positions));
  s.welded.resize(s.triangles.size());
  for (size_t f = 0; f < s.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      s.welded[f][k] = weld[s.triangles[f][k]];
  s.positions.assign(size_t(s.vertex_count) * 3, 0.0f);
  s.collapsed_below.resize(s.triangles.size());
  for (size_t f = 0; f < s.triangles.size(); ++f) {
    const auto& t = s.triangles[f];
    const Vec3 a = reference_positions[t[1]] - reference_positions[t[0]];
    const Vec3 b = reference_positions[t[2]] - reference_positions[t[0]];
    s.collapsed_below[f] = kCollapsedArea * kCollapsedArea * a.cross(b).squaredNorm();
  }
  s.build_patches(reference_positions);
  s.build_patch_groups();

  RTCDevice device = shared_device();
  s.scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_LOW);
  s.geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(s.geometry, unsigned(s.patch_count()));
  rtcSetGeometryUserData(s.geometry, &s);
  rtcSetGeometryBoundsFunction(s.geometry, &Impl::bounds_cb, nullptr);
  rtcSetGeometryBuildQuality(s.geometry, RTC_BUILD_QUALITY_LOW);
  rtcCommitGeometry(s.geometry);
  rtcAttachGeometry(s.scene, s.geometry);
  check_embree("scene setup");
}

CollisionDetector::CollisionDetector(const Mesh& mesh)
    : CollisionDetector(mesh.positions, mesh.triangles) {}

CollisionDetector::~CollisionDetector() = default;
CollisionDetector::CollisionDetector(CollisionDetector&&) noexcept = default;
CollisionDetector& CollisionDetector::operator=(CollisionDetector&&) noexcept = default;

int CollisionDetector::vertex_count() const {
  return impl_->vertex_count;
}
int CollisionDetector::triangle_count() const {
  return int(impl_->triangles.size());
}
int CollisionDetector::patch_count() const {
  return impl_->patch_count();
}
const CollisionStats& CollisionDetector::last_stats() const {
  return impl_->stats;
}

void CollisionDetector::set_filter(const GroupFilter& filter) {
  int max_group = 0;
  for (int g : impl_->groups)
    max_group = std::max(max_group, g);
  if (filter.groups() <= max_group)
    throw Error("CollisionDetector: group filter has " + std::to_string(filter.groups()) +
                " groups, triangles use group " + std::to_string(max_group));
  impl_->filter = filter;
  impl_->filter_all = false;
  impl_->build_patch_groups();
}

void CollisionDetector::set_excluded_pairs(std::vector<TrianglePair> pairs) {
  const uint32_t n = uint32_t(impl_->triangles.size());
  for (TrianglePair& p : pairs) {
    if (p.first >= n || p.second >= n)
      throw Error("CollisionDetector: excluded pair (" + std::to_string(p.first) + ", " +
                  std::to_string(p.second) + ") out of range (" + std::to_string(n) +
                  " triangles)");
    if (p.first > p.second) std::swap(p.first, p.second);
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  impl_->excluded = std::move(pairs);
}

size_t CollisionDetector::excluded_pair_count() const {
  return impl_->excluded.size();
}

void CollisionDetector::update(const float* positions) {
  Impl& s = *impl_;
  const size_t n = size_t(s.vertex_count) * 3;
  if (n && !positions) throw Error("CollisionDetector::update: null positions");
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(positions[i]))
      throw Error("CollisionDetector::update: vertex " + std::to_string(i / 3) +
                  " has a non-finite coordinate");
  std::copy(positions, positions + n, s.positions.begin());
  s.have_positions = true;
  s.dirty = true;
}

void CollisionDetector::intersecting(std::vector<TrianglePair>& out) const {
  std::vector<NearTrianglePair> r = impl_->run(Query::Intersect, 0.0f);
  out.resize(r.size());
  for (size_t i = 0; i < r.size(); ++i)
    out[i] = r[i].pair;
}

std::vector<TrianglePair> CollisionDetector::intersecting() const {
  std::vector<TrianglePair> out;
  intersecting(out);
  return out;
}

std::vector<NearTrianglePair> CollisionDetector::near_triangles(float max_distance) const {
  if (!(max_distance >= 0) || !std::isfinite(max_distance))
    throw Error("CollisionDetector::near_triangles: distance must be finite and >= 0, got " +
                std::to_string(max_distance));
  return impl_->run(Query::Near, max_distance);
}

std::vector<NearVertexPair> CollisionDetector::near_vertices(float max_distance) const {
  std::vector<NearTrianglePair> tris = near_triangles(max_distance);
  const Impl& s = *impl_;
  const double d2max = double(max_distance) * max_distance;
  std::vector<NearVertexPair> out;
  for (const NearTrianglePair& t : tris) {
    uint32_t a = t.pair.first, b = t.pair.second;
    int ga = s.groups.empty() ? 0 : s.groups[a], gb = s.groups.empty() ? 0 : s.groups[b];
    if (gb < ga) std::swap(a, b);
    for (uint32_t u : s.triangles[a])
      for (uint32_t v : s.triangles[b]) {
        double d2 = (s.dvertex(u) - s.dvertex(v)).squaredNorm();
        if (d2 < d2max || (max_distance == 0 && d2 == 0)) {
          NearVertexPair p{u, v, float(std::sqrt(d2))};
          if (ga == gb && p.first > p.second) std::swap(p.first, p.second);
          out.push_back(p);
        }
      }
  }
  std::sort(out.begin(), out.end(), [](const NearVertexPair& x, const NearVertexPair& y) {
    return std::tie(x.first, x.second) < std::tie(y.first, y.second);
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const NearVertexPair& x, const NearVertexPair& y) {
                          return x.first == y.first && x.second == y.second;
                        }),
            out.end());
  return out;
}

} // namespace tactile
