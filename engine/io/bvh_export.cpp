#include "engine/io/bvh_export.h"

#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/io/io.h"

#include <charconv>
#include <cmath>
#include <unordered_set>

namespace tactile {
namespace {

using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;
using Quatd = Eigen::Quaterniond;

constexpr double kCm = 100.0;             // file units per metre
constexpr double kOffsetChangeTol = 1e-7; // metres: an offset that moves less is fixed

/// World rotations (rest-relative comes later) and positions of every joint, in double.
struct Pose {
  std::vector<Quatd> rotation; ///< G_j: rotation part of the world matrix
  std::vector<Vec3d> position;
};

Quatd polar_rotation(const Mat3d& a) {
  Eigen::JacobiSVD<Mat3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d u = svd.matrixU();
  Mat3d r = u * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    u.col(2) = -u.col(2);
    r = u * svd.matrixV().transpose();
  }
  return Quatd(r).normalized();
}

/// FK in double from local transforms given by `local(j)`.
template <class Local> void world_pose(const Skeleton& s, bool scaled, Local local, Pose& out) {
  const int n = s.size();
  out.rotation.resize(n);
  out.position.resize(n);
  std::vector<Mat3d> linear(scaled ? n : 0);
  for (int j = 0; j < n; ++j) {
    const Transform t = local(j);
    const Quatd q = t.rotation.cast<double>().normalized();
    const Vec3d tr = t.translation.cast<double>();
    const int p = s.parents[j];
    if (!scaled) {
      out.rotation[j] = p < 0 ? q : Quatd(out.rotation[p] * q);
      out.position[j] = p < 0 ? tr : Vec3d(out.position[p] + out.rotation[p] * tr);
    } else {
      Mat3d l = q.toRotationMatrix() * t.scale.cast<double>().asDiagonal();
      linear[j] = p < 0 ? l : Mat3d(linear[p] * l);
      out.position[j] = p < 0 ? tr : Vec3d(out.position[p] + linear[p] * tr);
      out.rotation[j] = polar_rotation(linear[j]);
    }
  }
}

double wrap_near(double angle, double ref) {
  return angle - 2 * M_PI * std::round((angle - ref) / (2 * M_PI));
}

/// Z, X, Y angles (radians) with R = Rz(a) Rx(b) Ry(c), the solution nearest to `prev`.
Vec3d euler_zxy(const Mat3d& r, const Vec3d& prev) {
  const double cb = std::hypot(r(0, 1), r(1, 1));
  if (cb < 1e-12) { // gimbal lock: only a + c (b = 90) or a - c (b = -90) is defined
    const double theta = std::atan2(r(1, 0), r(0, 0));
    const double c = prev.z();
    const double b = r(2, 1) > 0 ? M_PI / 2 : -M_PI / 2;
    const double a = r(2, 1) > 0 ? theta - c : theta + c;
    return Vec3d(wrap_near(a, prev.x()), wrap_near(b, prev.y()), c);
  }
  const double b = std::atan2(r(2, 1), cb);
  const double a = std::atan2(-r(0, 1), r(1, 1));
  const double c = std::atan2(-r(2, 0), r(2, 2));
  Vec3d s1(wrap_near(a, prev.x()), wrap_near(b, prev.y()), wrap_near(c, prev.z()));
  Vec3d s2(wrap_near(a + M_PI, prev.x()), wrap_near(M_PI - b, prev.y()),
           wrap_near(c + M_PI, prev.z()));
  return (s1 - prev).squaredNorm() <= (s2 - prev).squaredNorm() ? s1 : s2;
}

void put(std::string& out, double v) {
  if (std::abs(v) < 5e-7) v = 0; // no "-0.000000"
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  out.append(buf, r.ptr);
}

std::string clean_name(std::string n, int index) {
  for (char& ch : n)
    if (ch == '{' || ch == '}' || static_cast<unsigned char>(ch) < 32) ch = '_';
  size_t b = n.find_first_not_of(' '), e = n.find_last_not_of(' ');
  n = b == std::string::npos ? std::string() : n.substr(b, e - b + 1);
  return n.empty() ? "joint" + std::to_string(index) : n;
}

struct Node {
  int joint = -1; ///< Tactile joint, -1 for the synthetic root
  std::vector<int> children;
  std::string name;
  bool root = false;      ///< written with OFFSET 0 and 6 channels (world position)
  bool positions = false; ///< non-root with position channels
  bool end_site = false;
  Vec3d offset = Vec3d::Zero(); ///< metres
};

} // namespace

std::string bvh_text(const Skeleton& s, const Motion& m, const std::string& file) {
  try {
    s.validate();
    m.validate(s);
  } catch (const Error& e) {
    throw Error(file, std::string("cannot write BVH: ") + e.what());
  }
  const int n = s.size(), frames = m.frames;
  bool scaled = false;
  for (const auto& t : s.rest)
    scaled |= t.scale != Vec3::Ones();
  for (const auto& sc : m.scales)
    scaled |= sc != Vec3::Ones();

  Pose rest;
  world_pose(
      s, scaled, [&](int j) { return s.rest[j]; }, rest);
  std::vector<Quatd> rest_inv(n);
  for (int j = 0; j < n; ++j)
    rest_inv[j] = rest.rotation[j].conjugate();

  // B_j(f) = G_j(f) G_j(rest)^-1 and p_j(f) for every frame.
  std::vector<Quatd> b(size_t(frames) * n);
  std::vector<Vec3d> p(size_t(frames) * n);
  {
    Pose pose;
    for (int f = 0; f < frames; ++f) {
      world_pose(
          s, scaled, [&](int j) { return m.local(f, j); }, pose);
      for (int j = 0; j < n; ++j) {
        b[size_t(f) * n + j] = (pose.rotation[j] * rest_inv[j]).normalized();
        p[size_t(f) * n + j] = pose.position[j];
      }
    }
  }
  auto offset_at = [&](int f, int j) -> Vec3d {
    const int par = s.parents[j];
    const size_t i = size_t(f) * n;
    return b[i + par].conjugate() * (p[i + j] - p[i + par]);
  };

  // The BVH tree.
  std::vector<Node> nodes;
  std::vector<int> node_of(n, -1);
  std::unordered_set<std::string> used;
  for (int j = 0; j < n; ++j)
    used.insert(clean_name(s.names[j], j));
  std::vector<int> roots;
  for (int j = 0; j < n; ++j)
    if (s.parents[j] < 0) roots.push_back(j);
  if (roots.size() > 1) {
    Node syn;
    syn.name = "Root";
    for (int k = 2; used.count(syn.name); ++k)
      syn.name = "Root_" + std::to_string(k);
    syn.root = true;
    nodes.push_back(syn);
  }
  for (int j = 0; j < n; ++j) {
    Node nd;
    nd.joint = j;
    nd.name = clean_name(s.names[j], j);
    const int par = s.parents[j];
    if (par < 0) {
      nd.root = true;
    } else {
      nd.offset = rest.position[j] - rest.position[par];
      for (int f = 0; f < frames && !nd.positions; ++f)
        nd.positions = (offset_at(f, j) - nd.offset).norm() > kOffsetChangeTol;
    }
    node_of[j] = int(nodes.size());
    nodes.push_back(nd);
    if (par < 0 && roots.size() > 1) nodes[0].children.push_back(node_of[j]);
    if (par >= 0) nodes[node_of[par]].children.push_back(node_of[j]);
  }
  for (Node& nd : nodes) {
    if (nd.joint < 0 || nd.root || !nd.children.empty() || nd.positions) continue;
    // Only the importer's own name for it comes back: "HeadTop_End" under "Head" stays a joint.
    const bool named_end = s.names[nd.joint] == s.names[s.parents[nd.joint]] + "_End";
    if (named_end && nodes[node_of[s.parents[nd.joint]]].children.size() == 1) nd.end_site = true;
  }

  // HIERARCHY, depth first; `order` lists the nodes that carry channels, in file order.
  std::string out;
  out.reserve(size_t(frames) * n * 30 + size_t(n) * 200);
  out += "HIERARCHY\n";
  std::vector<int> order;
  auto vec = [&](const Vec3d& v) {
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      put(out, v[k] * kCm);
    }
    out += '\n';
  };
  auto write = [&](auto&& self, int id, int depth) -> void {
    const Node& nd = nodes[id];
    const std::string ind(size_t(depth), '\t');
    if (nd.end_site) {
      out += ind + "End Site\n" + ind + "{\n" + ind + "\tOFFSET";
      vec(nd.offset);
      out += ind + "}\n";
      return;
    }
    out +=
        ind + (depth == 0 ? "ROOT " : "JOINT ") + nd.name + "\n" + ind + "{\n" + ind + "\tOFFSET";
    vec(nd.root ? Vec3d::Zero() : nd.offset);
    out += ind + "\tCHANNELS ";
    out += nd.root || nd.positions ? "6 Xposition Yposition Zposition " : "3 ";
    out += "Zrotation Xrotation Yrotation\n";
    order.push_back(id);
    for (int c : nd.children)
      self(self, c, depth + 1);
    if (nd.children.empty())
      out += ind + "\tEnd Site\n" + ind + "\t{\n" + ind +
             "\t\tOFFSET 0.000000 0.000000 0.000000\n" + ind + "\t}\n";
    out += ind + "}\n";
  };
  write(write, 0, 0);

  // MOTION.
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
  {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, 1.0 / double(m.fps), std::chars_format::fixed, 8);
    out.append(buf, r.ptr);
  }
  out += '\n';
  std::vector<Vec3d> prev(nodes.size(), Vec3d::Zero());
  for (int f = 0; f < frames; ++f) {
    const size_t i = size_t(f) * n;
    bool first = true;
    for (int id : order) {
      const Node& nd = nodes[id];
      Quatd local = Quatd::Identity();
      Vec3d pos = Vec3d::Zero();
      if (nd.joint >= 0) {
        const int j = nd.joint, par = s.parents[j];
        local = par < 0 ? b[i + j] : Quatd(b[i + par].conjugate() * b[i + j]);
        if (nd.root)
          pos = p[i + j];
        else if (nd.positions)
          pos = offset_at(f, j);
      }
      if (nd.root || nd.positions)
        for (int k = 0; k < 3; ++k) {
          if (!first) out += ' ';
          first = false;
          put(out, pos[k] * kCm);
        }
      prev[id] = euler_zxy(local.normalized().toRotationMatrix(), prev[id]);
      for (int k = 0; k < 3; ++k) {
        if (!first) out += ' ';
        first = false;
        put(out, prev[id][k] * (180.0 / M_PI));
      }
    }
    out += '\n';
  }
  return out;
}

void save_bvh(const std::string& path, const Skeleton& s, const Motion& m) {
  check_writable(path);
  write_file_atomic(path, bvh_text(s, m, path));
}

} // namespace tactile
