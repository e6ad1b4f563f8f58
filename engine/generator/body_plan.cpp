#include "engine/generator/body_plan.h"

#include "engine/humanoid/humanoid.h"

#include <cmath>

namespace tactile::gen {

namespace {

constexpr const char* kFingerNames[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};

// Accumulates primitives into segments.
struct FieldBuilder {
  BodyField& f;
  int segment(const std::string& name, int parent, float blend, float internal,
              bool ground = false) {
    Segment s;
    s.name = name;
    s.parent = parent;
    s.blend = blend;
    s.internal_blend = internal;
    s.ground_cut = ground;
    f.segments.push_back(s);
    return int(f.segments.size()) - 1;
  }
  void add(int seg, const Primitive& p) {
    f.primitives.push_back(p);
    f.segments[seg].primitives.push_back(int(f.primitives.size()) - 1);
  }
};

Mat3 rotation_y(float deg) {
  return Eigen::AngleAxisf(deg * float(M_PI) / 180.0f, Vec3::UnitY()).toRotationMatrix();
}

} // namespace

std::vector<std::string> finger_joint_names(const std::string& side) {
  std::vector<std::string> n;
  for (const char* f : kFingerNames)
    for (int k = 1; k <= 3; ++k)
      n.push_back(side + "Hand" + f + std::to_string(k));
  return n;
}

BodyLayout canonical_layout(const BodyParams& P) {
  BodyLayout L;
  const float legs = 0.90f * P.leg_ratio;
  const float torso = 0.53f * P.torso_ratio;
  const float neck = 0.15f * P.neck_ratio;
  const float head = 0.17f * P.head_size;
  L.legs = legs;
  L.torso = torso;
  L.scale = P.height / (legs + torso + neck + head);
  L.hip_x = 0.088f * (0.55f + 0.45f * std::max(P.hip_girth, P.thigh_girth));
  const float r_ua = 0.046f * P.upper_arm_girth;
  L.shoulder_x = 0.17f * (0.6f + 0.4f * P.chest_girth) + 0.5f * (r_ua - 0.046f);
  L.shoulder_y = legs + 0.955f * torso;
  const float ua = 0.285f * P.arm_ratio, fa = 0.25f * P.arm_ratio;
  L.forearm_length = fa;
  L.forearm_bulge = 0.09f * P.arm_ratio;

  // Joint world positions (left side; the right mirrors x).
  auto& W = L.joints;
  auto J = [&](Canon c) -> Vec3& { return W[ci(c)]; };
  J(Canon::Hips) = Vec3(0, legs + 0.08f * torso, -0.005f);
  J(Canon::Spine) = Vec3(0, legs + 0.25f * torso, -0.01f);
  J(Canon::Spine1) = Vec3(0, legs + 0.45f * torso, -0.01f);
  J(Canon::Spine2) = Vec3(0, legs + 0.65f * torso, -0.005f);
  J(Canon::Neck) = Vec3(0, legs + torso, -0.015f);
  J(Canon::Head) = Vec3(0, legs + torso + neck, 0.0f);
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;
    const bool left = side == 0;
    const float hip_x = L.hip_x, shoulder_y = L.shoulder_y;
    Vec3 hip(sx * hip_x, legs, 0.0f);
    J(left ? Canon::LeftUpLeg : Canon::RightUpLeg) = hip;
    J(left ? Canon::LeftLeg : Canon::RightLeg) = Vec3(sx * hip_x, legs * 0.555f, 0.012f);
    J(left ? Canon::LeftFoot : Canon::RightFoot) = Vec3(sx * hip_x, legs * 0.085f, -0.005f);
    J(left ? Canon::LeftToeBase : Canon::RightToeBase) = Vec3(sx * (hip_x + 0.004f), 0.022f, 0.13f);
    J(left ? Canon::LeftShoulder : Canon::RightShoulder) =
        Vec3(sx * 0.025f, shoulder_y - 0.01f, -0.015f);
    Vec3 sh(sx * L.shoulder_x, shoulder_y, -0.01f);
    J(left ? Canon::LeftArm : Canon::RightArm) = sh;
    J(left ? Canon::LeftForeArm : Canon::RightForeArm) = sh + Vec3(sx * ua, 0, 0);
    J(left ? Canon::LeftHand : Canon::RightHand) = sh + Vec3(sx * (ua + fa), 0, 0);
    L.clavicle_end[side] = {sx * (L.shoulder_x - 0.01f), shoulder_y, -0.015f};
  }
  return L;
}

BodyPlan plan_canonical_body(const BodyParams& P, bool fingers) {
  P.validate();
  BodyPlan plan;
  plan.name = P.name;
  const BodyLayout L = canonical_layout(P);
  Skeleton& sk = plan.skeleton;
  for (int j = 0; j < kCanonCount; ++j) {
    sk.names.push_back(kCanonName[j]);
    sk.parents.push_back(kCanonParent[j]);
  }
  std::array<int, kCanonCount> owner;
  for (int j = 0; j < kCanonCount; ++j)
    owner[j] = j;
  std::vector<Vec3> joints(L.joints.begin(), L.joints.end());
  add_body_field(P, L, owner, plan.field, fingers ? &sk : nullptr, fingers ? &joints : nullptr);
  const float s = L.scale;
  for (auto& p : joints)
    p *= s;
  scale_body_field(plan.field, s);
  plan.field.floor_y = 0.0f;
  plan.field.finalize();
  sk.rest.resize(sk.names.size());
  for (size_t j = 0; j < sk.names.size(); ++j) {
    int p = sk.parents[j];
    sk.rest[j].translation = p < 0 ? joints[j] : Vec3(joints[j] - joints[p]);
  }
  sk.validate();
  plan.feature_size = (fingers ? 0.0042f : 0.0085f) * s * P.hand_size;
  return plan;
}

void scale_body_field(BodyField& field, float s) {
  for (auto& pr : field.primitives) {
    pr.a *= s;
    pr.b *= s;
    pr.ra *= s;
    pr.rb *= s;
    pr.center *= s;
    pr.radii *= s;
  }
  for (auto& seg : field.segments) {
    seg.blend *= s;
    seg.internal_blend *= s;
  }
  field.ground_blend *= s;
}

void add_body_field(const BodyParams& P, const BodyLayout& L,
                    const std::array<int, kCanonCount>& owner, BodyField& field, Skeleton* sk,
                    std::vector<Vec3>* joints) {
  const bool fingers = sk != nullptr;
  const float legs = L.legs;
  const float shoulder_x = L.shoulder_x, shoulder_y = L.shoulder_y;
  const float r_ua = 0.046f * P.upper_arm_girth;
  const float fa = L.forearm_length;
  const float hand = P.hand_size, hs = P.head_size;
  auto J = [&](Canon c) -> const Vec3& { return L.joints[ci(c)]; };
  auto oi = [&](Canon c) { return owner[ci(c)]; };
  FieldBuilder fb{field};

  // ---- Torso (root segment). ----
  const float hg = P.hip_girth, bg = P.belly_girth, cg = P.chest_girth, ng = P.neck_girth;
  const float ts = L.torso_stretch;
  int torso_seg = fb.segment("torso", -1, 0, 0.06f);
  const Vec3 hips = J(Canon::Hips), spine = J(Canon::Spine), spine1 = J(Canon::Spine1),
             spine2 = J(Canon::Spine2);
  fb.add(torso_seg, Primitive::ellipsoid(Vec3(0, hips.y() - 0.015f, -0.01f),
                                         Vec3(0.16f * hg, 0.105f * ts, 0.105f * (0.5f + 0.5f * hg)),
                                         oi(Canon::Hips)));
  for (float sx : {1.0f, -1.0f})
    fb.add(torso_seg,
           Primitive::ellipsoid(Vec3(sx * 0.065f * hg, legs - 0.005f, -0.055f * (0.6f + 0.4f * hg)),
                                Vec3(0.075f, 0.085f, 0.07f) * hg, oi(Canon::Hips)));
  fb.add(torso_seg, Primitive::ellipsoid({0, spine.y() + 0.02f, 0.01f + 0.045f * (bg - 1.0f)},
                                         {0.142f * (0.6f + 0.4f * bg), 0.115f * ts, 0.098f * bg},
                                         oi(Canon::Spine)));
  const float cb = 0.5f * (cg + bg);
  fb.add(torso_seg, Primitive::ellipsoid(Vec3(0, spine1.y() + 0.03f, 0.0f + 0.02f * (bg - 1.0f)),
                                         Vec3(0.15f * (0.6f + 0.4f * cb), 0.11f * ts, 0.105f * cb),
                                         oi(Canon::Spine1)));
  fb.add(torso_seg,
         Primitive::ellipsoid(Vec3(0, spine2.y() + 0.055f, 0.01f),
                              Vec3(0.163f * cg, 0.13f * ts, 0.112f * cg), oi(Canon::Spine2)));
  fb.add(torso_seg,
         Primitive::ellipsoid(Vec3(0, shoulder_y - 0.04f, -0.015f),
                              Vec3(shoulder_x - 0.01f, 0.065f, 0.085f * cg), oi(Canon::Spine2)));

  // ---- Neck and head. ----
  int neck_seg = fb.segment("neck", torso_seg, 0.05f, 0.0f);
  const Vec3 nk = J(Canon::Neck), hd = J(Canon::Head);
  fb.add(neck_seg,
         Primitive::round_cone(Vec3(0, nk.y() - 0.04f, -0.02f), 0.06f * ng,
                               Vec3(0, hd.y() + 0.01f, 0.0f), 0.052f * ng, oi(Canon::Neck)));
  int head_seg = fb.segment("head", neck_seg, 0.025f, 0.02f);
  fb.add(head_seg, Primitive::ellipsoid(Vec3(0, hd.y() + 0.065f * hs, 0.012f * hs),
                                        Vec3(0.078f, 0.105f, 0.097f) * hs, oi(Canon::Head)));
  fb.add(head_seg, Primitive::ellipsoid(Vec3(0, hd.y() - 0.005f * hs, 0.04f * hs),
                                        Vec3(0.057f, 0.048f, 0.058f) * hs, oi(Canon::Head)));
  fb.add(head_seg, Primitive::ellipsoid(Vec3(0, hd.y() + 0.045f * hs, 0.098f * hs),
                                        Vec3(0.012f, 0.02f, 0.016f) * hs, oi(Canon::Head)));

  // ---- Arms and hands. ----
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const float sx = left ? 1.0f : -1.0f;
    const std::string sn = left ? "Left" : "Right";
    const Canon clav = left ? Canon::LeftShoulder : Canon::RightShoulder;
    const Canon arm = left ? Canon::LeftArm : Canon::RightArm;
    const Canon fore = left ? Canon::LeftForeArm : Canon::RightForeArm;
    const Canon hnd = left ? Canon::LeftHand : Canon::RightHand;
    const float uag = P.upper_arm_girth, fag = P.forearm_girth;

    int clav_seg = fb.segment(sn + "Shoulder", neck_seg, 0.04f, 0.0f);
    fb.add(clav_seg,
           Primitive::round_cone(Vec3(sx * 0.02f, shoulder_y - 0.005f, -0.02f), 0.05f * ng,
                                 L.clavicle_end[side], 0.045f * (0.5f + 0.5f * uag), oi(clav)));
    int ua_seg = fb.segment(sn + "Arm", clav_seg, 0.035f, 0.03f);
    const Vec3 a0 = J(arm), a1 = J(fore), a2 = J(hnd);
    fb.add(ua_seg, Primitive::ellipsoid(a0 + Vec3(sx * 0.02f, 0.003f, 0.0f),
                                        Vec3(0.07f, 0.052f * uag, 0.056f * uag), oi(arm)));
    fb.add(ua_seg, Primitive::round_cone(a0, r_ua, a1, 0.035f * uag, oi(arm)));
    int fa_seg = fb.segment(sn + "ForeArm", ua_seg, 0.025f, 0.02f);
    fb.add(fa_seg, Primitive::round_cone(a1, 0.037f * fag, a2, 0.026f * fag, oi(fore)));
    fb.add(fa_seg,
           Primitive::ellipsoid(a1 + Vec3(sx * 0.3f * fa, 0, 0),
                                Vec3(L.forearm_bulge, 0.038f * fag, 0.041f * fag), oi(fore)));

    // Hand frame: x along the fingers (sx), y up (palm faces -y), z forward (thumb side).
    int hand_seg = fb.segment(sn + "Hand", fa_seg, 0.015f, 0.012f);
    auto H = [&](float x, float y, float z) -> Vec3 { return a2 + Vec3(sx * x, y, z) * hand; };
    fb.add(hand_seg, Primitive::ellipsoid(H(0.05f, -0.002f, 0.0f),
                                          Vec3(0.053f, 0.0165f, 0.042f) * hand, oi(hnd)));
    if (!fingers) {
      fb.add(hand_seg, Primitive::ellipsoid(H(0.125f, -0.004f, -0.004f),
                                            Vec3(0.06f, 0.011f, 0.038f) * hand, oi(hnd)));
      // The thumb stays above the palm's lowest point, so a flat palm touches first.
      fb.add(hand_seg, Primitive::round_cone(H(0.025f, -0.003f, 0.028f), 0.013f * hand,
                                             H(0.085f, -0.006f, 0.058f), 0.0095f * hand, oi(hnd)));
      continue;
    }
    // Fingers: three phalanges each, one joint per phalanx, one segment per finger so that
    // neighbouring fingers never blend into each other.
    struct FingerSpec {
      Vec3 base;
      Vec3 dir;
      float len[3];
      float r0, r1;
    };
    const float spread[4] = {9.0f, 0.0f, -9.0f, -18.0f};
    const float zs[4] = {0.0315f, 0.0105f, -0.0105f, -0.0315f};
    const float lens[4][3] = {{0.045f, 0.027f, 0.022f},
                              {0.05f, 0.03f, 0.024f},
                              {0.047f, 0.028f, 0.023f},
                              {0.037f, 0.022f, 0.02f}};
    std::vector<FingerSpec> specs;
    {
      Vec3 d = Vec3(sx * 0.62f, -0.12f, 0.78f).normalized();
      specs.push_back({H(0.02f, -0.008f, 0.022f), d, {0.04f, 0.032f, 0.027f}, 0.0115f, 0.008f});
    }
    for (int f = 0; f < 4; ++f) {
      // Positive spread turns a finger towards the thumb (+z) on both hands.
      Vec3 d = rotation_y(-sx * spread[f]) * Vec3(sx, 0, 0);
      specs.push_back(
          {H(0.095f, -0.003f, zs[f]), d, {lens[f][0], lens[f][1], lens[f][2]}, 0.0075f, 0.0059f});
    }
    const int parent_hand = oi(hnd);
    for (int f = 0; f < 5; ++f) {
      const auto& sp = specs[f];
      int seg = fb.segment(sn + "Hand" + kFingerNames[f], hand_seg, 0.005f, 0.003f);
      Vec3 p = sp.base;
      int parent = parent_hand;
      float total = sp.len[0] + sp.len[1] + sp.len[2], done = 0;
      for (int k = 0; k < 3; ++k) {
        int j = int(sk->names.size());
        sk->names.push_back(sn + "Hand" + kFingerNames[f] + std::to_string(k + 1));
        sk->parents.push_back(parent);
        joints->push_back(p);
        Vec3 q = p + sp.dir * (sp.len[k] * hand);
        float ra = sp.r0 + (sp.r1 - sp.r0) * done / total;
        done += sp.len[k];
        float rb = sp.r0 + (sp.r1 - sp.r0) * done / total;
        fb.add(seg, Primitive::round_cone(p, ra * hand, q, rb * hand, j));
        p = q;
        parent = j;
      }
    }
  }

  // ---- Legs and feet. ----
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const float sx = left ? 1.0f : -1.0f;
    const std::string sn = left ? "Left" : "Right";
    const Canon up = left ? Canon::LeftUpLeg : Canon::RightUpLeg;
    const Canon knee = left ? Canon::LeftLeg : Canon::RightLeg;
    const Canon ankle = left ? Canon::LeftFoot : Canon::RightFoot;
    const Canon toe = left ? Canon::LeftToeBase : Canon::RightToeBase;
    const float tg = P.thigh_girth, kg = P.calf_girth;
    const Vec3 h0 = J(up), k0 = J(knee), a0 = J(ankle), t0 = J(toe);
    int thigh = fb.segment(sn + "UpLeg", torso_seg, 0.045f, 0.0f);
    fb.add(thigh,
           Primitive::round_cone(h0, 0.083f * tg, k0, 0.052f * (0.5f * tg + 0.5f * kg), oi(up)));
    int shank = fb.segment(sn + "Leg", thigh, 0.03f, 0.03f);
    fb.add(shank, Primitive::round_cone(k0, 0.05f * (0.5f * tg + 0.5f * kg), a0,
                                        0.033f * (0.6f + 0.4f * kg), oi(knee)));
    fb.add(shank, Primitive::ellipsoid(k0 + 0.32f * (a0 - k0) + Vec3(0, 0, -0.018f),
                                       Vec3(0.046f * kg, 0.10f, 0.047f * kg), oi(knee)));
    int foot = fb.segment(sn + "Foot", shank, 0.025f, 0.02f, true);
    fb.add(foot, Primitive::ellipsoid(Vec3(a0.x(), 0.035f, a0.z() + 0.045f),
                                      Vec3(0.043f, 0.045f, 0.105f), oi(ankle)));
    fb.add(foot, Primitive::round_cone(a0, 0.032f, Vec3(a0.x(), 0.03f, a0.z() - 0.04f), 0.03f,
                                       oi(ankle)));
    int toes = fb.segment(sn + "ToeBase", foot, 0.02f, 0.0f, true);
    fb.add(toes, Primitive::ellipsoid(Vec3(t0.x() - sx * 0.001f, 0.022f, t0.z() + 0.035f),
                                      Vec3(0.042f, 0.022f, 0.045f), oi(toe)));
  }
}

} // namespace tactile::gen
