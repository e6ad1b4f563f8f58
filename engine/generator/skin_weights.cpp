#include "engine/generator/skin_weights.h"

#include "engine/core/error.h"
#include "engine/core/parallel.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace tactile::gen {

namespace {

float point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  Vec3 ab = b - a;
  float l2 = ab.squaredNorm();
  float t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0f, 1.0f) : 0.0f;
  return (p - (a + t * ab)).norm();
}

} // namespace

Skin compute_skin_weights(const Mesh& mesh, const Skeleton& skeleton, const BodyField& field,
                          int max_influences, const ProgressFn& progress) {
  const int nv = mesh.vertex_count();
  const int nj = skeleton.size();
  max_influences = std::clamp(max_influences, 1, Skin::kMaxInfluences);

  // Owner joint and heat strength per vertex.
  std::vector<int> owner(nv);
  std::vector<double> heat(nv);
  Vec3 lo, hi;
  field.bounds(lo, hi);
  const float dmin = 0.002f * (hi - lo).maxCoeff();
  parallel_for(
      nv,
      [&](int b, int e) {
        for (int v = b; v < e; ++v) {
          const Vec3& p = mesh.positions[v];
          const Primitive& pr = field.primitives[field.dominant_primitive(p)];
          Vec3 a, c;
          pr.axis_segment(a, c);
          float d = std::max(point_segment_distance(p, a, c), dmin);
          owner[v] = pr.joint;
          heat[v] = 1.0 / (double(d) * d);
        }
      },
      512);
  report_progress(progress, 0.1, "skin weights: system");

  // Cotangent stiffness and lumped mass.
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(mesh.triangles.size() * 12);
  std::vector<double> mass(nv, 0.0);
  for (const auto& t : mesh.triangles) {
    const Vec3 P[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    double area = 0.5 * double((P[1] - P[0]).cross(P[2] - P[0]).norm());
    for (int k = 0; k < 3; ++k)
      mass[t[k]] += area / 3.0;
    for (int k = 0; k < 3; ++k) {
      // Angle at vertex k, opposite edge (k+1, k+2).
      int i = (k + 1) % 3, j = (k + 2) % 3;
      Eigen::Vector3d u = (P[i] - P[k]).cast<double>(), w = (P[j] - P[k]).cast<double>();
      double cr = u.cross(w).norm();
      double cot = cr > 1e-20 ? u.dot(w) / cr : 0.0;
      cot = std::clamp(cot, -1e3, 1e3);
      double c = 0.5 * cot;
      trip.emplace_back(t[i], t[j], -c);
      trip.emplace_back(t[j], t[i], -c);
      trip.emplace_back(t[i], t[i], c);
      trip.emplace_back(t[j], t[j], c);
    }
  }
  for (int v = 0; v < nv; ++v)
    trip.emplace_back(v, v, mass[v] * heat[v]);
  Eigen::SparseMatrix<double> A(nv, nv);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  solver.compute(A);
  if (solver.info() != Eigen::Success)
    throw Error("skin weights: the heat system could not be factorised (degenerate mesh)");
  report_progress(progress, 0.4, "skin weights: solving");

  // Joints that own vertices, in index order.
  std::vector<int> used;
  {
    std::vector<char> u(nj, 0);
    for (int o : owner)
      u[o] = 1;
    for (int j = 0; j < nj; ++j)
      if (u[j]) used.push_back(j);
  }
  std::vector<std::vector<float>> w(used.size(), std::vector<float>(nv));
  Eigen::VectorXd rhs(nv);
  for (size_t q = 0; q < used.size(); ++q) {
    for (int v = 0; v < nv; ++v)
      rhs[v] = owner[v] == used[q] ? mass[v] * heat[v] : 0.0;
    Eigen::VectorXd x = solver.solve(rhs);
    for (int v = 0; v < nv; ++v)
      w[q][v] = float(std::max(0.0, x[v]));
    report_progress(progress, 0.4 + 0.55 * double(q + 1) / used.size(), "skin weights: solving");
  }

  Skin skin;
  skin.joints.assign(nv, {});
  skin.weights.assign(nv, {});
  // Continuous truncation: keep the largest `max_influences` weights minus the first dropped
  // one (and minus a 2 % floor), so a weight fades to zero exactly where it leaves the top
  // set; a hard cut would make the weights (and the skinned surface) jump there.
  std::vector<int> order(used.size());
  const int keep = std::min<int>(max_influences, int(order.size()));
  for (int v = 0; v < nv; ++v) {
    std::iota(order.begin(), order.end(), 0);
    const int sorted = std::min<int>(keep + 1, int(order.size()));
    std::partial_sort(order.begin(), order.begin() + sorted, order.end(),
                      [&](int a, int b) { return w[a][v] != w[b][v] ? w[a][v] > w[b][v] : a < b; });
    const float cut = std::max(0.02f, sorted > keep ? w[order[keep]][v] : 0.0f);
    auto& jv = skin.joints[v];
    auto& wv = skin.weights[v];
    jv.fill(0);
    wv.fill(0.0f);
    float sum = 0;
    for (int k = 0; k < keep; ++k) {
      float x = w[order[k]][v] - cut;
      if (x <= 0) break;
      jv[k] = used[order[k]];
      wv[k] = x;
      sum += x;
    }
    if (!(sum > 0)) {
      jv[0] = owner[v];
      wv[0] = 1.0f;
    }
  }
  skin.normalize();
  auto rest = skeleton.rest_world();
  skin.inverse_bind.resize(nj);
  for (int j = 0; j < nj; ++j)
    skin.inverse_bind[j] = rest[j].inverse();
  return skin;
}

} // namespace tactile::gen
