#include "engine/generator/locomotion.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cmath>

namespace tactile::gen {

namespace {

constexpr float kDeg = float(M_PI) / 180.0f;

// Foot geometry in the bind pose: the ankle, the heel pivot (the rearmost sole vertex, so the
// heel's own skin stays put while the foot rolls over it) and the ball pivot (the toe joint, so
// the toes stay exactly still while the heel rises).
struct FootGeom {
  Vec3 ankle, heel, ball;
  int foot = -1, toe = -1;
};

FootGeom foot_geometry(const Author& a, Side side) {
  const Rig& rig = a.rig();
  const bool L = side == Side::Left;
  FootGeom g;
  g.foot = rig.need(L ? Canon::LeftFoot : Canon::RightFoot);
  g.toe = rig.joint(L ? Canon::LeftToeBase : Canon::RightToeBase);
  g.ankle = rig.rest_position(g.foot);
  const Character& c = a.character();
  const std::vector<Vec3>& rest = rig.rest_mesh();
  float floor = 1e9f;
  for (int v = 0; v < c.mesh.vertex_count(); ++v)
    if (c.skin.joints[v][0] == g.foot) floor = std::min(floor, rest[v].y());
  int heel = -1;
  for (int v = 0; v < c.mesh.vertex_count(); ++v) {
    const Vec3& p = rest[v];
    if (c.skin.joints[v][0] != g.foot || p.y() > floor + 0.004f * a.scale()) continue;
    if (heel < 0 || p.z() < rest[heel].z()) heel = v;
  }
  if (heel < 0) throw Error(c.source_path, "cannot find the heel of the foot");
  g.heel = rest[heel];
  g.ball = g.toe >= 0 ? rig.rest_position(g.toe)
                      : Vec3(g.ankle.x(), floor, g.ankle.z() + 0.13f * a.scale());
  return g;
}

// Foot pitch (positive = toes up) as a world delta, walking along +Z.
Quat pitch_delta(float deg) {
  return axis_angle(Vec3::UnitX(), -deg);
}

// Ankle position when the foot, pitched by `deg`, pivots about `pivot_rest` moved by `shift`.
Vec3 ankle_about(const FootGeom& g, const Vec3& pivot_rest, const Vec3& shift, float deg) {
  return pivot_rest + shift + pitch_delta(deg) * (g.ankle - pivot_rest);
}

// One planted interval of a foot and the swing that ends it.
struct Stance {
  double land = 0, flat = 0, heel_off = 0, lift = 0; // lift = +inf for the last stance
  float z = 0;                                       // forward shift of this placement
  float land_pitch = 0, lift_pitch = 0;
};

struct FootState {
  Vec3 ankle;
  float pitch = 0;
  bool heel = true, toe = true;
  bool toes_flat = false; // toes held flat on the ground (heel-off phase)
  float toe_relax = 1.0f; // 0: toes still flat (just after toe off) .. 1: toes in line
  float z = 0;            // current forward shift (interpolated in swing)
};

FootState foot_state(const FootGeom& g, const std::vector<Stance>& st, double t, float lift_h) {
  FootState s;
  for (size_t k = 0; k < st.size(); ++k) {
    const Stance& a = st[k];
    if (t < a.land) {
      // Swing from the previous stance to this one.
      const Stance& b = st[k - 1];
      double u = (t - b.lift) / (a.land - b.lift);
      float e = ease(float(std::clamp(u, 0.0, 1.0)));
      Vec3 from = ankle_about(g, g.ball, Vec3(0, 0, b.z), b.lift_pitch);
      Vec3 to = ankle_about(g, g.heel, Vec3(0, 0, a.z), a.land_pitch);
      s.ankle = from + e * (to - from);
      s.ankle.y() += lift_h * float(std::sin(M_PI * std::clamp(u, 0.0, 1.0)));
      s.pitch = b.lift_pitch + e * (a.land_pitch - b.lift_pitch);
      s.heel = s.toe = false;
      s.toe_relax = ease(float(std::clamp(u / 0.35, 0.0, 1.0)));
      s.z = b.z + e * (a.z - b.z);
      return s;
    }
    if (t < a.lift || k + 1 == st.size()) {
      s.z = a.z;
      const Vec3 shift(0, 0, a.z);
      if (t < a.flat) { // heel strike -> foot flat, about the heel
        float u = float((t - a.land) / std::max(1e-6, a.flat - a.land));
        s.pitch = a.land_pitch * (1 - ease(u));
        s.ankle = ankle_about(g, g.heel, shift, s.pitch);
        s.heel = true;
        s.toe = false;
      } else if (t < a.heel_off || k + 1 == st.size()) {
        s.pitch = 0;
        s.ankle = g.ankle + shift;
      } else { // heel off -> toe off, about the ball, toes flat
        float u = float((t - a.heel_off) / std::max(1e-6, a.lift - a.heel_off));
        s.pitch = a.lift_pitch * ease(std::clamp(u, 0.0f, 1.0f));
        s.ankle = ankle_about(g, g.ball, shift, s.pitch);
        s.heel = false;
        s.toe = true;
        s.toes_flat = true;
      }
      return s;
    }
  }
  return s;
}

// Gaussian smoothing of a sampled signal (edges clamped).
std::vector<float> smooth(const std::vector<float>& x, float sigma_frames) {
  if (sigma_frames <= 0) return x;
  const int r = int(std::ceil(3 * sigma_frames));
  std::vector<float> y(x.size());
  for (int i = 0; i < int(x.size()); ++i) {
    double s = 0, w = 0;
    for (int k = -r; k <= r; ++k) {
      int j = std::clamp(i + k, 0, int(x.size()) - 1);
      double g = std::exp(-0.5 * k * k / (sigma_frames * sigma_frames));
      s += g * x[j];
      w += g;
    }
    y[i] = float(s / w);
  }
  return y;
}

// Sets the legs for the given ankle targets and foot pitches, toes flat when asked.
void pose_legs(const Author& a, Pose& p, const FootGeom g[2], const FootState f[2]) {
  const Rig& rig = a.rig();
  for (int k = 0; k < 2; ++k) {
    const Side side = k == 0 ? Side::Left : Side::Right;
    const Vec3 pole(k == 0 ? 0.1f : -0.1f, 0, 1);
    rig.solve_leg(p, side, f[k].ankle, pole, pitch_delta(f[k].pitch));
    if (g[k].toe >= 0) {
      std::vector<Mat4> w;
      rig.world(p, w);
      Quat foot = pitch_delta(f[k].pitch);
      // Flat toes, or toes coming back in line with the foot after toe off.
      Quat toe_delta =
          f[k].toes_flat ? Quat::Identity() : Quat::Identity().slerp(f[k].toe_relax, foot);
      rig.set_world_rotation(p, g[k].toe, (toe_delta * rig.rest_rotation(g[k].toe)).normalized(),
                             w);
    }
  }
}

// Hip height (as a hips offset) at which both ankles are within `reach` of their hip joints.
float max_hips_drop(const Author& a, const Pose& p, const Vec3 ankles[2], float reach) {
  const Rig& rig = a.rig();
  std::vector<Mat4> w;
  rig.world(p, w);
  float limit = 1e9f;
  for (int k = 0; k < 2; ++k) {
    Vec3 hip = w[rig.need(k == 0 ? Canon::LeftUpLeg : Canon::RightUpLeg)].block<3, 1>(0, 3);
    Vec3 d = ankles[k] - hip;
    float horiz2 = d.x() * d.x() + d.z() * d.z();
    if (horiz2 >= reach * reach) return -1e9f;
    float need_y = ankles[k].y() + std::sqrt(reach * reach - horiz2); // highest allowed hip y
    limit = std::min(limit, need_y - hip.y());
  }
  return limit; // how much the hips may still rise (negative: must drop)
}

Quat arm_swing(const Quat& idle_delta, float deg) {
  return axis_angle(Vec3::UnitX(), -deg) * idle_delta;
}

} // namespace

void author_walk(const Author& a, float fps, std::vector<Pose>& poses,
                 std::vector<FrameAnnotation>& frames) {
  const Rig& rig = a.rig();
  const float s = a.scale();
  const FootGeom g[2] = {foot_geometry(a, Side::Left), foot_geometry(a, Side::Right)};
  const float leg = rig.bone_length(Canon::LeftUpLeg, Canon::LeftLeg) +
                    rig.bone_length(Canon::LeftLeg, Canon::LeftFoot);
  const float step = 0.74f * leg;               // distance between successive foot strikes
  const double T = 0.55 * std::sqrt(double(s)); // step period
  const double t0 = 0.5;                        // standing before the first step
  const float hs = 14.0f, to = 32.0f;           // heel-strike and toe-off pitch (degrees)

  // Stances: the right foot leads with a half step; five steps, the last closes the feet.
  std::vector<Stance> st[2];
  st[0].push_back({0, 0, 0, 0, 0, 0, 0}); // left starts planted
  st[1].push_back({0, 0, 0, 0, 0, 0, 0});
  const int steps = 5;
  const float zs[steps] = {0.5f * step, 1.5f * step, 2.5f * step, 3.5f * step, 3.5f * step};
  double end_time = 0;
  for (int i = 0; i < steps; ++i) {
    const int k = i % 2 == 0 ? 1 : 0; // right, left, right, left, right
    const bool first = i == 0, last = i == steps - 1;
    const double land = t0 + (i + 1) * T;
    const double lift = land - 0.8 * T;
    Stance& prev = st[k].back();
    prev.lift = lift;
    prev.heel_off = std::max(prev.flat, lift - (first ? 0.3 : 0.55) * T);
    prev.lift_pitch = -(first || last ? 0.6f * to : to);
    Stance next;
    next.land = land;
    next.flat = land + 0.12 * T;
    next.heel_off = 1e9;
    next.lift = 1e9;
    next.z = zs[i];
    next.land_pitch = last ? 0.5f * hs : hs;
    st[k].push_back(next);
    end_time = land + 0.12 * T;
  }
  const double total = end_time + 0.6;
  const int n = int(std::lround(total * fps)) + 1;
  const float lift_h = 0.06f * s;

  // Foot states and pelvis targets per frame.
  std::vector<FootState> fs[2];
  std::vector<float> pz(n), px(n), yaw(n);
  for (int f = 0; f < n; ++f) {
    double t = f / double(fps);
    for (int k = 0; k < 2; ++k)
      fs[k].push_back(foot_state(g[k], st[k], t, lift_h));
    pz[f] = 0.5f * (fs[0][f].z + fs[1][f].z);
    // Sway towards the foot that carries the body.
    bool l = fs[0][f].heel || fs[0][f].toe, r = fs[1][f].heel || fs[1][f].toe;
    px[f] = (l && !r ? 1.0f : (r && !l ? -1.0f : 0.0f)) * 0.02f * s;
    yaw[f] = 6.0f * std::clamp((fs[1][f].z - fs[0][f].z) / step, -1.0f, 1.0f);
  }
  pz = smooth(pz, float(0.18 * T * fps));
  px = smooth(px, float(0.2 * T * fps));
  yaw = smooth(yaw, float(0.15 * T * fps));

  // Idle arm deltas, to swing from.
  const Pose& idle = a.idle();
  const auto wi = a.world(idle);
  const Canon arm_j[2][3] = {{Canon::LeftArm, Canon::LeftForeArm, Canon::LeftHand},
                             {Canon::RightArm, Canon::RightForeArm, Canon::RightHand}};
  Quat idle_d[2][3];
  for (int k = 0; k < 2; ++k)
    for (int q = 0; q < 3; ++q)
      idle_d[k][q] = rig.delta(idle, rig.need(arm_j[k][q]), wi);

  poses.assign(n, idle);
  frames.assign(n, FrameAnnotation{});
  std::vector<float> drop(n, 0.0f);
  const float reach = 0.985f * leg;
  for (int pass = 0; pass < 2; ++pass) {
    for (int f = 0; f < n; ++f) {
      double t = f / double(fps);
      // Walking ramps in and out over the first and last step.
      float walking = float(std::clamp(
          std::min((t - t0 + 0.2 * T) / (0.6 * T), (end_time - t) / (0.6 * T)), 0.0, 1.0));
      walking = ease(walking);
      Pose p = idle;
      const float bob =
          walking * 0.012f * s * float(std::cos(2 * M_PI * (t - t0) / T)); // two bumps per stride
      p.hips_offset = Vec3(px[f], -walking * 0.02f * s + bob + drop[f], pz[f]);
      const float y = yaw[f];
      const float swing = -16.0f * std::clamp((fs[1][f].z - fs[0][f].z) / step, -1.0f, 1.0f);
      std::vector<std::pair<Canon, Quat>> d = {
          {Canon::Hips, axis_angle(Vec3::UnitY(), y)},
          {Canon::Spine, axis_angle(Vec3::UnitY(), 0.5f * y)},
          {Canon::Spine1, axis_angle(Vec3::UnitY(), 0.0f)},
          {Canon::Spine2,
           axis_angle(Vec3::UnitY(), -0.4f * y) * axis_angle(Vec3::UnitX(), 3.0f * walking)},
          {Canon::Neck, Quat::Identity()},
          {Canon::Head, Quat::Identity()}};
      for (int k = 0; k < 2; ++k) {
        float sw = (k == 0 ? swing : -swing) * walking; // left arm forward with the right leg
        Quat arm = arm_swing(idle_d[k][0], sw);
        Vec3 hinge = arm * Vec3(0, k == 0 ? -1.0f : 1.0f, 0); // elbow hinge, world
        float flex = 8.0f * std::max(0.0f, sw / 16.0f) + 4.0f * walking;
        Quat fore = axis_angle(hinge, flex) * arm_swing(idle_d[k][1], sw);
        d.push_back({arm_j[k][0], arm});
        d.push_back({arm_j[k][1], fore});
        d.push_back({arm_j[k][2], fore * idle_d[k][1].conjugate() * idle_d[k][2]});
      }
      rig.set_deltas(p, d);
      FootState ff[2] = {fs[0][f], fs[1][f]};
      if (pass == 0) {
        Vec3 ankles[2] = {ff[0].ankle, ff[1].ankle};
        float room = max_hips_drop(a, p, ankles, reach);
        drop[f] = std::min(0.0f, room);
        continue;
      }
      pose_legs(a, p, g, ff);
      poses[f] = p;
      frames[f].feet = {ff[0].heel, ff[0].toe, ff[1].heel, ff[1].toe};
    }
    if (pass == 0) {
      // Lower the hips where a leg would overstretch, smoothly (never less than needed).
      std::vector<float> sm = smooth(drop, float(0.12 * T * fps));
      for (int f = 0; f < n; ++f)
        drop[f] = std::min(drop[f], sm[f]);
    }
  }
}

void author_jump(const Author& a, float fps, std::vector<Pose>& poses,
                 std::vector<FrameAnnotation>& frames) {
  const Rig& rig = a.rig();
  const float s = a.scale();
  const FootGeom g[2] = {foot_geometry(a, Side::Left), foot_geometry(a, Side::Right)};
  const float leg = rig.bone_length(Canon::LeftUpLeg, Canon::LeftLeg) +
                    rig.bone_length(Canon::LeftLeg, Canon::LeftFoot);
  const double grav = 9.81;
  const double t_crouch = 0.5, t_bottom = 1.05, t_rise = 1.15, t_off = 1.35;
  const float takeoff_pitch = -32.0f, landing_pitch = -22.0f;
  const float forward = 0.2f * s;
  const float apex = 0.2f * s;

  const Pose& idle = a.idle();
  const auto wi = a.world(idle);
  const float hip_rest_y = wi[rig.need(Canon::LeftUpLeg)](1, 3);
  // Hips height (offset) with the legs at 97 % of full length above an ankle.
  auto hips_for = [&](const Vec3& ankle, int k) {
    Vec3 hip = wi[rig.need(k == 0 ? Canon::LeftUpLeg : Canon::RightUpLeg)].block<3, 1>(0, 3);
    float r = 0.97f * leg;
    float dx = ankle.x() - hip.x();
    return ankle.y() + std::sqrt(std::max(0.0f, r * r - dx * dx)) - hip_rest_y;
  };
  Vec3 a_off[2], a_land[2];
  for (int k = 0; k < 2; ++k) {
    a_off[k] = ankle_about(g[k], g[k].ball, Vec3::Zero(), takeoff_pitch);
    a_land[k] = ankle_about(g[k], g[k].ball, Vec3(0, 0, forward), landing_pitch);
  }
  const float y_off = std::min(hips_for(a_off[0], 0), hips_for(a_off[1], 1));
  const float y_land = std::min(hips_for(a_land[0], 0), hips_for(a_land[1], 1));
  const double v0 = std::sqrt(2 * grav * apex);
  // Flight time: y_off + v0 t - g t^2 / 2 = y_land.
  const double dy = double(y_land) - y_off;
  const double tf = (v0 + std::sqrt(v0 * v0 - 2 * grav * dy)) / grav;
  const double t_land = t_off + tf, t_heel = t_land + 0.08, t_absorb = t_land + 0.3,
               t_stand = t_land + 0.95;
  const double total = t_stand + 0.45;
  const float y_crouch = -0.17f * leg, y_absorb = -0.13f * leg;
  const double v_land = v0 - grav * tf;

  auto hermite = [](double t, double t0, double t1, double y0, double v0_, double y1, double v1) {
    double h = t1 - t0, u = std::clamp((t - t0) / h, 0.0, 1.0);
    double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u,
           h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
    return h00 * y0 + h10 * h * v0_ + h01 * y1 + h11 * h * v1;
  };

  const int n = int(std::lround(total * fps)) + 1;
  poses.assign(n, idle);
  frames.assign(n, FrameAnnotation{});
  const Canon arm_j[2][3] = {{Canon::LeftArm, Canon::LeftForeArm, Canon::LeftHand},
                             {Canon::RightArm, Canon::RightForeArm, Canon::RightHand}};
  Quat idle_d[2][3];
  for (int k = 0; k < 2; ++k)
    for (int q = 0; q < 3; ++q)
      idle_d[k][q] = rig.delta(idle, rig.need(arm_j[k][q]), wi);

  for (int f = 0; f < n; ++f) {
    const double t = f / double(fps);
    double y, z = 0, bend = 0, arms = 0;
    FootState fs[2];
    float pitch = 0;
    bool grounded = true, heel = true;
    if (t < t_crouch) {
      y = 0;
    } else if (t < t_bottom) {
      double u = ease(float((t - t_crouch) / (t_bottom - t_crouch)));
      y = u * y_crouch;
      bend = 28 * u;
      arms = -40 * u;
      z = -0.03 * s * u;
    } else if (t < t_off) {
      y = hermite(t, t_bottom, t_off, y_crouch, 0, y_off, v0);
      double u = (t - t_bottom) / (t_off - t_bottom);
      bend = 28 * (1 - ease(float(u)));
      arms = -40 + 190 * ease(float(u));
      z = -0.03 * s * (1 - u);
      if (t >= t_rise) {
        double r = (t - t_rise) / (t_off - t_rise);
        pitch = takeoff_pitch * ease(float(r));
        heel = false;
      }
    } else if (t < t_land) {
      double tau = t - t_off;
      y = y_off + v0 * tau - 0.5 * grav * tau * tau;
      z = forward * tau / tf;
      grounded = false;
      heel = false;
      arms = 150 - 60 * tau / tf;
    } else {
      heel = t >= t_heel;
      if (t < t_absorb) {
        y = hermite(t, t_land, t_absorb, y_land, v_land, y_absorb, 0);
      } else if (t < t_stand) {
        y = y_absorb * (1 - ease(float((t - t_absorb) / (t_stand - t_absorb))));
      } else {
        y = 0;
      }
      z = forward;
      double u = std::clamp((t - t_land) / (t_stand - t_land), 0.0, 1.0);
      bend = 20 * std::sin(M_PI * std::min(1.0, u * 1.6));
      arms = 90 * (1 - ease(float(u)));
      if (t < t_heel) pitch = landing_pitch * (1 - ease(float((t - t_land) / (t_heel - t_land))));
    }
    for (int k = 0; k < 2; ++k) {
      if (!grounded) {
        double tau = t - t_off, u = tau / tf;
        Vec3 base = a_off[k] + Vec3(0, float(y - y_off), float(z));
        Vec3 corr = (a_land[k] - (a_off[k] + Vec3(0, y_land - y_off, forward))) * ease(float(u));
        fs[k].ankle = base + corr + Vec3(0, 0.1f * s * float(std::sin(M_PI * u)), 0);
        fs[k].pitch = takeoff_pitch + (landing_pitch - takeoff_pitch) * ease(float(u)) +
                      12.0f * float(std::sin(M_PI * u));
        fs[k].heel = fs[k].toe = false;
        // Toes leave the ground flat, come in line, and are flat again for the landing.
        fs[k].toe_relax = std::min(ease(float(std::clamp(u / 0.3, 0.0, 1.0))),
                                   ease(float(std::clamp((1 - u) / 0.3, 0.0, 1.0))));
      } else {
        const float zz = t >= t_land ? forward : 0.0f;
        fs[k].pitch = pitch;
        fs[k].ankle = pitch < 0 ? ankle_about(g[k], g[k].ball, Vec3(0, 0, zz), pitch)
                                : g[k].ankle + Vec3(0, 0, zz);
        fs[k].heel = heel;
        fs[k].toe = true;
        fs[k].toes_flat = pitch < 0;
      }
    }
    Pose p = idle;
    p.hips_offset = Vec3(0, float(y), float(z) + 0.0f);
    std::vector<std::pair<Canon, Quat>> d = {
        {Canon::Hips, axis_angle(Vec3::UnitX(), float(0.6 * bend))},
        {Canon::Spine, axis_angle(Vec3::UnitX(), float(0.8 * bend))},
        {Canon::Spine1, axis_angle(Vec3::UnitX(), float(0.9 * bend))},
        {Canon::Spine2, axis_angle(Vec3::UnitX(), float(bend))},
        {Canon::Neck, axis_angle(Vec3::UnitX(), float(0.4 * bend))},
        {Canon::Head, axis_angle(Vec3::UnitX(), float(0.1 * bend))}};
    for (int k = 0; k < 2; ++k) {
      Quat arm = arm_swing(idle_d[k][0], float(arms));
      Quat fore = arm_swing(idle_d[k][1], float(arms));
      d.push_back({arm_j[k][0], arm});
      d.push_back({arm_j[k][1], fore});
      d.push_back({arm_j[k][2], fore * idle_d[k][1].conjugate() * idle_d[k][2]});
    }
    rig.set_deltas(p, d);
    pose_legs(a, p, g, fs);
    poses[f] = p;
    frames[f].feet = {fs[0].heel, fs[0].toe, fs[1].heel, fs[1].toe};
  }
}

} // namespace tactile::gen
