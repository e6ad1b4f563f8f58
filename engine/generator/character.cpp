#include "engine/generator/character.h"

#include "engine/core/error.h"
#include "engine/generator/marching.h"
#include "engine/generator/remesh.h"
#include "engine/generator/skin_weights.h"

#include <cmath>

namespace tactile::gen {

namespace {

// Surface area of the plan's body, from a coarse polygonization (used to pick the grid).
double estimate_area(const BodyField& field, float h) {
  Vec3 lo, hi;
  field.bounds(lo, hi);
  return surface_area(polygonize(field, lo, hi, h));
}

} // namespace

void check_vertex_count(int vertices) {
  if (vertices < 600 || vertices > 200000)
    throw Error("vertex count " + std::to_string(vertices) +
                " is out of range (expected 600 to 200000; 3000 to 50000 recommended)");
}

Character build_character(const BodyPlan& plan, const CharacterOptions& opt, bool shift_to_floor,
                          BuildReport* report) {
  check_vertex_count(opt.vertices);
  const BodyField& field = plan.field;
  Vec3 lo, hi;
  field.bounds(lo, hi);
  const float height = hi.y() - lo.y();
  report_progress(opt.progress, 0.0, "sizing");
  const double area = estimate_area(field, 0.02f * height);
  const float L = float(std::sqrt(2.0 * area / (std::sqrt(3.0) * opt.vertices)));
  float h = std::min(0.9f * L, plan.feature_size);

  // Polygonize; refine the grid until the surface is one closed genus-0 manifold (a too coarse
  // grid can merge or break thin parts).
  Mesh raw;
  int attempts = 0;
  for (;;) {
    ++attempts;
    report_progress(opt.progress, 0.05, "marching tetrahedra");
    raw = largest_component(polygonize(field, lo, hi, h));
    TopologyReport t = analyze_topology(raw);
    if (t.is_closed_sphere()) break;
    if (attempts >= 4)
      throw Error("make-character: the body surface is not one closed genus-0 surface at grid " +
                  millimetres(h) + " (" + t.summary() +
                  "); body parts probably touch: try less extreme girths");
    h *= 0.75f;
  }

  RemeshOptions ro;
  ro.target_vertices = opt.vertices;
  ro.iterations = 6;
  const float max_step = 2.0f * L;
  ro.project = [&field, max_step](Vec3& p) { field.project(p, max_step); };
  // Thin parts (hands, fingers, feet edges) get edges of about 0.8 x their thickness: eight
  // or more edges around a cylinder. Never below a third of the global length.
  const float min_len = L / 3.0f;
  ro.sizing = [&field, min_len](const Vec3& p) {
    return std::max(min_len, 0.8f * field.local_thickness(p));
  };
  ro.progress = [&opt](double f, const std::string& stage) {
    return !opt.progress || opt.progress(0.1 + 0.6 * f, stage);
  };
  Mesh mesh = remesh(raw, ro);
  TopologyReport topo = analyze_topology(mesh);
  if (!topo.is_closed_sphere())
    throw Error("make-character: internal error: remeshing broke the surface (" + topo.summary() +
                ")");

  mesh.compute_normals();
  mesh.part.assign(mesh.positions.size(), 0);
  mesh.part_names = {"body"};

  // Weights are computed in the plan's frame (where the field lives), then the character is
  // moved onto the floor.
  report_progress(opt.progress, 0.75, "skin weights");
  Character c;
  c.name = plan.name;
  c.skeleton = plan.skeleton;
  c.skin = compute_skin_weights(mesh, plan.skeleton, field, opt.max_influences,
                                [&opt](double f, const std::string& s) {
                                  return !opt.progress || opt.progress(0.75 + 0.25 * f, s);
                                });
  if (shift_to_floor) {
    Vec3 mn, mx;
    mesh.bounds(mn, mx);
    const float dy = -mn.y();
    for (auto& p : mesh.positions)
      p.y() += dy;
    for (int j = 0; j < c.skeleton.size(); ++j)
      if (c.skeleton.parents[j] < 0) c.skeleton.rest[j].translation.y() += dy;
  }
  c.mesh = std::move(mesh);
  auto rest = c.skeleton.rest_world();
  for (int j = 0; j < c.skeleton.size(); ++j)
    c.skin.inverse_bind[j] = rest[j].inverse();

  if (report) {
    report->grid_spacing = h;
    report->raw_vertices = raw.vertex_count();
    report->grid_attempts = attempts;
    report->topology = topo;
    Vec3 mn, mx;
    c.mesh.bounds(mn, mx);
    report->height = mx.y() - mn.y();
  }
  report_progress(opt.progress, 1.0, "done");
  return c;
}

Character make_character(const BodyParams& params, const CharacterOptions& options,
                         BuildReport* report) {
  params.validate();
  check_vertex_count(options.vertices);
  BodyPlan plan = plan_canonical_body(params, options.fingers);
  return build_character(plan, options, true, report);
}

} // namespace tactile::gen
