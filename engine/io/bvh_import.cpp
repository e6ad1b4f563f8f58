#include "engine/io/bvh_import.h"

#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/core/quantile.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/bvh_parse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <unordered_set>

namespace tactile {
namespace {

using Vec3d = Eigen::Vector3d;
using Quatd = Eigen::Quaterniond;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// The raw file in its own units with every frame's local rotations evaluated once, and the
/// translation conventions decided per joint.
class Rig {
public:
  explicit Rig(const bvh::File& f) : f_(f), n_(int(f.joints.size())), absolute_(n_, false) {
    rot_.resize(size_t(f.frames) * n_);
    const Vec3d axes[3] = {Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()};
    for (int fr = 0; fr < f.frames; ++fr)
      for (int j = 0; j < n_; ++j) {
        const bvh::Joint& jt = f.joints[j];
        Quatd q = Quatd::Identity();
        for (size_t k = 0; k < jt.channels.size(); ++k) {
          if (!bvh::is_rotation(jt.channels[k])) continue;
          double deg = f.value(fr, jt.first_channel + int(k));
          q = q *
              Quatd(Eigen::AngleAxisd(deg * (M_PI / 180.0), axes[bvh::axis_of(jt.channels[k])]));
        }
        rot_[size_t(fr) * n_ + j] = q.normalized();
      }
    for (int j = 0; j < n_; ++j)
      has_position_.push_back(has_position(f.joints[j]));
  }

  int size() const { return n_; }
  const Quatd& rotation(int fr, int j) const { return rot_[size_t(fr) * n_ + j]; }
  bool has_position(int j) const { return has_position_[j]; }
  void set_absolute(int j, bool a) { absolute_[j] = a; }
  bool absolute(int j) const { return absolute_[j]; }

  /// The turn that stands the figure upright (set_up), applied to every rotation, translation
  /// and offset the rig hands out: R -> U R U^-1, t -> U t.
  void set_up(const Quatd& u) {
    const Quatd change = u * up_.conjugate();
    for (Quatd& q : rot_)
      q = (change * q * change.conjugate()).normalized();
    up_ = u;
  }
  const Quatd& up() const { return up_; }
  Vec3d offset(int j) const { return up_ * f_.joints[j].offset; }
  /// World positions of every joint in the rest pose (no rotations, the OFFSETs; upright).
  std::vector<Vec3d> rest_positions() const {
    std::vector<Vec3d> p(static_cast<size_t>(n_));
    for (int j = 0; j < n_; ++j) {
      const int par = f_.joints[j].parent;
      p[size_t(j)] = (par >= 0 ? p[size_t(par)] : Vec3d::Zero()) + offset(j);
    }
    return p;
  }

  /// Local translation of joint j at frame fr under the joint's convention (upright).
  Vec3d translation(int fr, int j) const { return up_ * raw_translation(fr, j, absolute_[j]); }
  /// The same in the file's axes under a given convention.
  Vec3d raw_translation(int fr, int j, bool absolute) const {
    const bvh::Joint& jt = f_.joints[j];
    Vec3d t = jt.offset;
    if (!has_position_[j]) return t;
    for (size_t k = 0; k < jt.channels.size(); ++k) {
      if (bvh::is_rotation(jt.channels[k])) continue;
      double v = f_.value(fr, jt.first_channel + int(k));
      int a = bvh::axis_of(jt.channels[k]);
      t[a] = absolute ? v : t[a] + v;
    }
    return t;
  }

  /// World positions of every joint at frame fr.
  void positions(int fr, std::vector<Vec3d>& p) const {
    p.resize(n_);
    std::vector<Quatd> r(n_);
    for (int j = 0; j < n_; ++j) {
      int par = f_.joints[j].parent;
      Vec3d t = translation(fr, j);
      if (par < 0) {
        p[j] = t;
        r[j] = rotation(fr, j);
      } else {
        p[j] = p[par] + r[par] * t;
        r[j] = r[par] * rotation(fr, j);
      }
    }
  }

private:
  static bool has_position(const bvh::Joint& j) {
    for (auto c : j.channels)
      if (!bvh::is_rotation(c)) return true;
    return false;
  }
  const bvh::File& f_;
  int n_;
  std::vector<Quatd> rot_;
  std::vector<bool> has_position_;
  std::vector<bool> absolute_;
  Quatd up_ = Quatd::Identity();
};

/// The floor level a convention implies: per frame the lowest y of any non-root joint (an extra
/// root such as RL_BoneRoot sits on the floor whatever the feet do), and over the clip the 5 %
/// quantile of those, so that a few glitched frames do not set it (cmu_16_36 dips 10 cm under
/// its floor at frame 1); the lowest of all for clips under 20 frames.
double lowest_y(const bvh::File& f, const Rig& rig) {
  std::vector<Vec3d> p;
  std::vector<double> low;
  low.reserve(size_t(f.frames));
  for (int fr = 0; fr < f.frames; ++fr) {
    rig.positions(fr, p);
    double lo = std::numeric_limits<double>::max();
    for (int j = 0; j < rig.size(); ++j)
      if (f.joints[j].parent >= 0 || rig.size() == 1) lo = std::min(lo, p[j].y());
    low.push_back(lo);
  }
  return low_quantile(low, 0.05);
}

/// Non-root joints' position-channel convention (bvh_import.h): absolute when the channel values
/// stay nearer to the OFFSET than to zero. Decided before the units and the up axis, which
/// measure the figure (an OFFSET counted twice makes it taller).
void decide_joint_conventions(const bvh::File& f, Rig& rig) {
  for (int j = 0; j < rig.size(); ++j) {
    if (f.joints[j].parent < 0 || !rig.has_position(j)) continue;
    double to_offset = 0, to_zero = 0;
    for (int fr = 0; fr < f.frames; ++fr) {
      Vec3d a = rig.raw_translation(fr, j, true);
      to_offset += (a - f.joints[j].offset).norm();
      to_zero += a.norm();
    }
    rig.set_absolute(j, to_offset <= to_zero);
  }
}

/// Picks the roots' position-channel convention (see bvh_import.h). Returns the warning that
/// says what was assumed.
std::string decide_root_conventions(const bvh::File& f, Rig& rig, double unit_guess) {
  bool ambiguous = false;
  for (int j = 0; j < rig.size(); ++j)
    if (f.joints[j].parent < 0 && rig.has_position(j) && f.joints[j].offset.norm() > 0)
      ambiguous = true;
  if (!ambiguous) {
    for (int j = 0; j < rig.size(); ++j)
      if (f.joints[j].parent < 0) rig.set_absolute(j, true);
    return "BVH root position: the root OFFSET is zero (or there are no root position "
           "channels), so the channels are the root position; no convention to choose";
  }
  auto set_roots = [&](bool a) {
    for (int j = 0; j < rig.size(); ++j)
      if (f.joints[j].parent < 0) rig.set_absolute(j, a);
  };
  set_roots(true);
  double low_abs = lowest_y(f, rig);
  set_roots(false);
  double low_rel = lowest_y(f, rig);
  bool absolute = std::abs(low_abs) < std::abs(low_rel);
  set_roots(absolute);
  // Heights in metres with the unit guess, for a readable message.
  auto m = [&](double v) { return fmt("%.2f m", v * unit_guess); };
  if (absolute)
    return "BVH root position: absolute channels assumed (root OFFSET is the rest position; "
           "the feet reach down to y = " +
           m(low_abs) +
           " over the clip, OFFSET + channels "
           "would put them at " +
           m(low_rel) + ")";
  return "BVH root position: OFFSET + channels assumed (the feet reach down to y = " + m(low_rel) +
         " over the clip, absolute channels would put them at " + m(low_abs) + ")";
}

/// The height to add to the rest translation of the roots so that the rest pose stands on the
/// floor the clip stands on (bvh_import.h, "Rest height"), in file units; 0 when no lift applies.
/// `why` receives the warning.
double rest_lift(const bvh::File& f, const Rig& rig, double clip_height, double unit,
                 std::string& why) {
  for (size_t j = 0; j < f.joints.size(); ++j)
    if (f.joints[j].parent < 0 && (f.joints[j].offset.norm() > 0 || !rig.has_position(int(j))))
      return 0;
  const std::vector<Vec3d> rest = rig.rest_positions();
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (size_t j = 0; j < f.joints.size(); ++j) {
    hi = std::max(hi, rest[j].y());
    if (f.joints[j].parent >= 0 || f.joints.size() == 1) lo = std::min(lo, rest[j].y());
  }
  // Only an upright rest pose (not the lying CC_Base ones) whose feet miss the clip's floor by
  // more than a tenth of the figure.
  if (!(clip_height > 0) || hi - lo < 0.5 * clip_height) return 0;
  const double floor = lowest_y(f, rig);
  const double lift = floor - lo;
  if (std::abs(lift) <= 0.1 * clip_height) return 0;
  why = "BVH rest pose: the root OFFSET is zero, which put the rest pose's feet " +
        fmt("%.2f m", std::abs(lift) * unit) + (lift > 0 ? " below" : " above") +
        " the floor the clip stands on (its lowest joints over the frames, y = " +
        fmt("%.2f m", floor * unit) + "); the rest pose's root was moved to stand on it";
  return lift;
}

/// The frames a measure samples: up to 64 spread over the clip.
std::vector<int> sampled_frames(const bvh::File& f) {
  const int samples = std::min(f.frames, 64);
  std::vector<int> out;
  for (int s = 0; s < samples; ++s)
    out.push_back(samples > 1 ? int(std::lround(double(s) * (f.frames - 1) / (samples - 1))) : 0);
  return out;
}

struct Extent {
  double height = 0;   ///< largest vertical joint extent over the sampled frames
  double z_extent = 0; ///< Z extent on that frame
  int frame = 0;
  double longest = 0;    ///< largest joint extent along any axis over the sampled frames
  int longest_axis = 1;  ///< its axis (0 X, 1 Y, 2 Z)
  int longest_frame = 0; ///< and frame
};

Extent tallest_frame(const bvh::File& f, const Rig& rig) {
  Extent e;
  std::vector<Vec3d> p;
  bool first = true;
  for (int fr : sampled_frames(f)) {
    rig.positions(fr, p);
    Vec3d lo = p[0], hi = p[0];
    for (const auto& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    if (hi.y() - lo.y() > e.height || first) {
      first = false;
      e.height = hi.y() - lo.y();
      e.z_extent = hi.z() - lo.z();
      e.frame = fr;
    }
    // Below the roots (a marker root left at the origin while the figure travels is no part of
    // the figure).
    Vec3d blo = Vec3d::Constant(std::numeric_limits<double>::max()), bhi = -blo;
    for (int j = 0; j < int(p.size()); ++j)
      if (f.joints[j].parent >= 0 || p.size() == 1) {
        blo = blo.cwiseMin(p[j]);
        bhi = bhi.cwiseMax(p[j]);
      }
    for (int a = 0; a < 3; ++a)
      if (bhi[a] - blo[a] > e.longest) {
        e.longest = bhi[a] - blo[a];
        e.longest_axis = a;
        e.longest_frame = fr;
      }
  }
  return e;
}

/// The axis a vector points along (0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z), or -1 when no axis
/// carries at least 70 % of its length.
int dominant_axis(const Vec3d& v) {
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(v[k]) > std::abs(v[a])) a = k;
  if (!(std::abs(v[a]) >= 0.7 * v.norm()) || v.norm() == 0) return -1;
  return 2 * a + (v[a] < 0 ? 1 : 0);
}

const char* axis_name(int a) {
  static const char* names[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return a >= 0 && a < 6 ? names[a] : "?";
}

struct Upright {
  std::string warning; ///< what was done, or ""
  bool lying = false;  ///< the figure lies in most frames (kept as it is)
};

/// A file whose figure stands along another axis than +Y (bvh_import.h, "Up axis"): turns the
/// rig so that the head is above the feet along +Y.
Upright stand_upright(const bvh::File& f, Rig& rig) {
  // The head and the feet by the humanoid map of the file's names and hierarchy.
  Skeleton s;
  for (const bvh::Joint& jt : f.joints) {
    s.names.push_back(jt.end_site ? f.joints[size_t(jt.parent)].name + "_End" : jt.name);
    s.parents.push_back(jt.parent);
    Transform t;
    t.translation = jt.offset.cast<float>();
    s.rest.push_back(t);
  }
  const std::vector<Vec3d> rest = rig.rest_positions(); // not turned yet: the file's axes
  HumanoidMap map;
  try {
    map = map_humanoid_partial(s);
  } catch (const std::exception&) {
    return {};
  }
  const int head = map.joint[ci(Canon::Head)];
  const int feet[2] = {map.joint[ci(Canon::LeftFoot)], map.joint[ci(Canon::RightFoot)]};
  if (head < 0 || (feet[0] < 0 && feet[1] < 0)) return {}; // no figure to judge by
  auto up_of = [&](const std::vector<Vec3d>& p) {
    Vec3d base = Vec3d::Zero();
    int n = 0;
    for (int ft : feet)
      if (ft >= 0) base += p[size_t(ft)], ++n;
    return Vec3d(p[size_t(head)] - base / n);
  };
  // The motion: the median of the head-over-feet vector per axis over the sampled frames.
  std::vector<double> comp[3];
  std::vector<Vec3d> p;
  for (int fr : sampled_frames(f)) {
    rig.positions(fr, p);
    const Vec3d u = up_of(p);
    for (int k = 0; k < 3; ++k)
      comp[k].push_back(u[k]);
  }
  Vec3d motion_up;
  for (int k = 0; k < 3; ++k) {
    std::nth_element(comp[k].begin(), comp[k].begin() + comp[k].size() / 2, comp[k].end());
    motion_up[k] = comp[k][comp[k].size() / 2];
  }
  const int motion_along = dominant_axis(motion_up), rest_along = dominant_axis(up_of(rest));
  if (motion_along < 0 || motion_along == 2) return {};
  // A rest standing along +Y (the BVH convention's T-pose) with a motion that lies: a clip of
  // someone lying down, not a turned file.
  if (rest_along == 2)
    return {std::string("BVH up axis: the head is ") + axis_name(motion_along) +
                " of the feet in most frames while the rest pose stands along +Y: kept as it is "
                "(a figure lying down)",
            true};
  // The rest's axis where it has one on another line than the motion's (a Z-up file's clip
  // lying down); on the same line the motion's sign (the iClone CC_Base rests point the other
  // way along Z from their motion).
  const int along =
      rest_along >= 0 && rest_along / 2 != motion_along / 2 ? rest_along : motion_along;
  static const Quatd turns[6] = {
      Quatd(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitZ())),  // +X -> +Y
      Quatd(Eigen::AngleAxisd(-M_PI / 2, Vec3d::UnitZ())), // -X -> +Y
      Quatd::Identity(),
      Quatd(Eigen::AngleAxisd(M_PI, Vec3d::UnitX())),      // -Y -> +Y
      Quatd(Eigen::AngleAxisd(-M_PI / 2, Vec3d::UnitX())), // +Z -> +Y (-Y forward -> +Z)
      Quatd(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitX())),  // -Z -> +Y
  };
  rig.set_up(turns[along]);
  return {std::string("BVH up axis: the figure stands along ") + axis_name(along) +
              " (the head over the feet along " + axis_name(motion_along) +
              " in most frames, rest pose along " +
              (rest_along >= 0 ? axis_name(rest_along) : "no axis") + "): turned upright (" +
              axis_name(along) + " -> +Y)",
          along != motion_along}; // turned by its rest, the clip still lies
}

struct Unit {
  double metres;
  const char* name;
};
constexpr Unit kUnits[] = {{0.001, "millimetres"},
                           {0.01, "centimetres"},
                           {0.0254, "inches"},
                           {0.0254 / 0.45, "CMU units"},
                           {1.0, "metres"}};
constexpr double kTypicalExtent = 1.6; // metres, vertical joint extent of a standing adult

const Unit& guess_unit(double extent) {
  const Unit* best = &kUnits[1];
  double best_d = 1e300;
  for (const Unit& u : kUnits) {
    double d = std::abs(std::log(extent * u.metres / kTypicalExtent));
    if (d < best_d) best_d = d, best = &u;
  }
  return *best;
}

/// Frame 0 as a T-pose reference frame: wide horizontal span and unlike frame 1.
std::string tpose_warning(const bvh::File& f, const Rig& rig) {
  std::vector<Vec3d> p0, p1;
  rig.positions(0, p0);
  double lo = p0[0].y(), hi = lo, span = 0;
  for (size_t a = 0; a < p0.size(); ++a) {
    lo = std::min(lo, p0[a].y());
    hi = std::max(hi, p0[a].y());
    for (size_t b = a + 1; b < p0.size(); ++b) {
      Eigen::Vector2d d(p0[a].x() - p0[b].x(), p0[a].z() - p0[b].z());
      span = std::max(span, d.norm());
    }
  }
  double h = hi - lo;
  if (!(h > 0) || span < 0.8 * h) return {};
  double change = 0;
  if (f.frames > 1) {
    // Mean joint displacement from frame 0 to 1, root motion removed.
    rig.positions(1, p1);
    for (size_t a = 0; a < p0.size(); ++a)
      change += ((p1[a] - p1[0]) - (p0[a] - p0[0])).norm();
    change /= double(p0.size());
    if (change < 0.02 * h) return {};
  }
  return "frame 0 looks like a T-pose reference frame (horizontal span " + fmt("%.2f", span / h) +
         " x height" +
         (f.frames > 1 ? ", joints move " + fmt("%.1f", 100 * change / h) +
                             "% of the height on average to frame 1"
                       : std::string()) +
         "); it is kept as frame 0 of the motion";
}

double snapped_fps(double frame_time) {
  double fps = 1.0 / frame_time;
  double r = std::round(fps);
  if (r >= 1 && std::abs(frame_time - 1.0 / r) <= 1e-5) return r;
  return fps;
}

} // namespace

Asset load_bvh_text(std::string_view text, const std::string& path, const LoadOptions& options) {
  bvh::File f = bvh::parse(text, path);
  if (f.frames <= 0) throw Error(path, "the motion has zero frames");
  if (!(options.bvh_scale >= 0) || !std::isfinite(options.bvh_scale))
    throw Error(path, "the BVH scale must be a positive number of metres per file unit");

  Asset asset;
  asset.warnings = f.warnings;
  Rig rig(f);

  // The joints' conventions and the up axis first, then the units (the extent does not depend
  // on the roots' convention), then the roots' convention.
  decide_joint_conventions(f, rig);
  const Upright upright = stand_upright(f, rig);
  if (!upright.warning.empty()) asset.warnings.push_back(upright.warning);
  Extent ext = tallest_frame(f, rig);
  double unit = options.bvh_scale;
  std::string unit_msg;
  if (unit > 0) {
    unit_msg = "BVH units: " + fmt("%g", unit) + " m per file unit (given); the figure is " +
               fmt("%.2f", ext.height * unit) + " m tall (vertical joint extent)";
  } else {
    // The height, unless the figure lies (its head beside its feet in most frames, a rest
    // standing along +Y): then its longest extent along any axis.
    if (!upright.lying) {
      ext.longest = ext.height;
      ext.longest_axis = 1;
      ext.longest_frame = ext.frame;
    }
    if (!(ext.longest > 0)) {
      unit = 0.01;
      unit_msg = "BVH units: centimetres assumed (the figure has no vertical extent to judge by)";
    } else {
      const Unit& u = guess_unit(ext.longest);
      unit = u.metres;
      unit_msg = std::string("BVH units: ") + u.name + " assumed (1 unit = " + fmt("%.5g", unit) +
                 " m; " +
                 (ext.longest_axis == 1 ? "vertical joint extent " : "joint extent along ") +
                 (ext.longest_axis == 1   ? ""
                  : ext.longest_axis == 0 ? "X "
                                          : "Z ") +
                 fmt("%.4g", ext.longest) + " units = " + fmt("%.2f", ext.longest * unit) +
                 " m on frame " + std::to_string(ext.longest_frame) + "; --bvh-scale M overrides)";
    }
  }
  asset.warnings.push_back(decide_root_conventions(f, rig, unit));
  asset.warnings.push_back(unit_msg);
  if (ext.height > 0 && ext.height < 0.5 * ext.z_extent && upright.warning.empty())
    asset.warnings.push_back("the figure is " + fmt("%.2f", ext.z_extent / ext.height) +
                             " times longer along Z than along Y on its tallest frame: the "
                             "file may be Z-up (it was not rotated)");
  if (std::string w = tpose_warning(f, rig); !w.empty()) asset.warnings.push_back(w);
  std::string lift_msg;
  const double lift = rest_lift(f, rig, ext.height, unit, lift_msg);
  if (lift != 0) asset.warnings.push_back(lift_msg);

  // Tactile joints: every ROOT/JOINT, End Sites with a non-zero OFFSET.
  const std::string stem = std::filesystem::path(path).stem().string();
  Character& c = asset.character;
  c.name = stem;
  c.source_path = path;
  Skeleton& s = c.skeleton;
  std::vector<int> to_file; // tactile joint -> file joint
  std::vector<int> to_tactile(f.joints.size(), -1);
  std::unordered_set<std::string> used;
  auto unique = [&](const std::string& want) {
    std::string n = want;
    for (int k = 2; used.count(n); ++k)
      n = want + "_" + std::to_string(k);
    used.insert(n);
    return n;
  };
  for (size_t j = 0; j < f.joints.size(); ++j) {
    const bvh::Joint& jt = f.joints[j];
    if (jt.end_site && jt.offset.norm() == 0) continue;
    const bvh::Joint* par = jt.parent >= 0 ? &f.joints[jt.parent] : nullptr;
    std::string want = jt.end_site ? s.names[to_tactile[jt.parent]] + "_End" : jt.name;
    std::string name = unique(want);
    if (!jt.end_site && name != want)
      asset.warnings.push_back("line " + std::to_string(jt.line) + ": duplicate joint name '" +
                               want + "' renamed '" + name + "'");
    to_tactile[j] = s.size();
    to_file.push_back(int(j));
    s.names.push_back(name);
    s.parents.push_back(par ? to_tactile[jt.parent] : -1);
    Transform t;
    t.translation = (rig.offset(int(j)) * unit).cast<float>();
    if (!par) t.translation.y() += float(lift * unit);
    s.rest.push_back(t);
  }
  s.validate();

  Motion& m = asset.clips.emplace_back();
  m.name = stem;
  m.fps = float(snapped_fps(f.frame_time));
  m.frames = f.frames;
  m.joints = s.size();
  m.rotations.resize(size_t(m.frames) * m.joints);
  m.translations.resize(size_t(m.frames) * m.joints);
  for (int fr = 0; fr < m.frames; ++fr)
    for (int j = 0; j < m.joints; ++j) {
      int fj = to_file[j];
      m.rotation(fr, j) = rig.rotation(fr, fj).cast<float>();
      m.translation(fr, j) = (rig.translation(fr, fj) * unit).cast<float>();
    }
  m.validate(s);
  return asset;
}

Asset load_bvh(const std::string& path, const LoadOptions& options) {
  std::string text = read_file_text(path);
  return load_bvh_text(text, path, options);
}

} // namespace tactile
