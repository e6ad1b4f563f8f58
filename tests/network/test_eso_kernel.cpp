// ESO's plain C++ step (retarget/torch/eso_kernel.h) against LibTorch: the decoded local
// rotations and root velocity, and the reverse pass to dE/dz, dE/dd against autograd, for one
// and two decoder layers; and whole ESO runs with plain steps against autograd steps.
#include "retarget/canon/canon_rig.h"
#include "retarget/torch/eso_kernel.h"
#include "retarget/torch/network.h"
#include "tests/support.h"
#include "tests/torch/synthetic.h"

using namespace tactile;
using namespace tactile::test;
using torch::Tensor;

namespace {

float max_abs(const Tensor& t) {
  return t.abs().max().item<float>();
}

} // namespace

TEST_CASE("ESO kernel equals the LibTorch decode and its autograd gradient", "[network]") {
  for (int layers : {1, 2}) {
    NetworkArchitecture a;
    a.encoder_hidden = 24, a.encoder_layers = 1, a.decoder_hidden = 20;
    a.decoder_layers = layers, a.point_hidden = 8, a.geometry_code = 6;
    torch::manual_seed(3 + layers);
    net::RetargetNet model(a);
    {
      // Heads start near zero (copy pose): make them matter.
      torch::NoGradGuard ng;
      model->rotation_head->weight.mul_(60);
      model->rotation_head->bias.normal_(0, 0.3);
      model->root_head->weight.mul_(60);
    }
    std::vector<Tensor> hidden;
    for (int l = 0; l < layers; ++l)
      hidden.push_back(torch::randn({1, a.decoder_hidden}) * 0.5);
    Tensor previous = torch::randn({1, net::kPreviousFeatures});
    Tensor condition = torch::randn({1, model->condition_size()});
    Tensor reference =
        std::get<0>(torch::linalg::qr(torch::randn({1, kCanonCount, 3, 3}))); // orthonormal
    Tensor sv = torch::tensor({{0.01f, -0.002f, 0.02f}});
    Tensor unit = torch::full({1, 1}, 0.05f);
    Tensor z0 = torch::randn({1, a.encoder_hidden});
    Tensor d0 = torch::tensor({{0.003f, 0.001f, -0.002f}});

    Tensor z = z0.clone().requires_grad_(true), d = d0.clone().requires_grad_(true);
    std::vector<Tensor> h = hidden;
    auto [rh, oh] = model->decode(z, condition, previous, h);
    net::FrameOut f = net::finish_frame(model, rh, oh, reference, sv, unit, d);
    Tensor wl = torch::randn({1, kCanonCount, 3, 3}), wo = torch::randn({1, 3});
    ((f.local * wl).sum() + (f.root_velocity * wo).sum()).backward();

    net::EsoKernel k(model);
    k.begin_frame(hidden, previous, condition, reference, sv, unit);
    std::vector<float> zv(z0.data_ptr<float>(), z0.data_ptr<float>() + a.encoder_hidden);
    float local[kCanonCount * 9], o[3];
    k.forward(zv.data(), d0.data_ptr<float>(), local, o);
    Tensor lt = torch::from_blob(local, {1, kCanonCount, 3, 3}).clone();
    Tensor ot = torch::from_blob(o, {1, 3}).clone();
    INFO(layers << " decoder layer(s)");
    CHECK(max_abs(f.local.detach()) > 0.5f);
    CHECK(max_abs(lt - f.local.detach()) < 1e-5f);
    CHECK(max_abs(ot - f.root_velocity.detach()) < 1e-6f);
    // The decode is not the copy pose (the heads matter).
    CHECK(max_abs(lt - reference) > 0.05f);

    std::vector<float> gz(a.encoder_hidden);
    float gd[3];
    Tensor wlc = wl.contiguous(), woc = wo.contiguous();
    k.backward(wlc.data_ptr<float>(), woc.data_ptr<float>(), gz.data(), gd);
    Tensor gzt = torch::from_blob(gz.data(), {1, a.encoder_hidden}).clone();
    Tensor gdt = torch::from_blob(gd, {1, 3}).clone();
    const float scale = max_abs(z.grad());
    CHECK(scale > 1e-3f);
    CHECK(max_abs(gzt - z.grad()) < 1e-4f * std::max(1.0f, scale));
    CHECK(max_abs(gdt - d.grad()) < 1e-5f);
  }
}

TEST_CASE("ESO with plain steps equals ESO with autograd steps", "[network]") {
  TempDir dir;
  const std::string w = dir.file("net.bin");
  NetworkArchitecture a;
  a.encoder_hidden = 32, a.encoder_layers = 2, a.decoder_hidden = 32, a.decoder_layers = 1;
  a.point_hidden = 16, a.geometry_code = 8;
  write_initial_network(w, a, 9);
  Character source = synthetic_character(1.0f), target = synthetic_character(0.9f);
  CanonRig srig = build_canon_rig(source, synthetic_map());
  CanonRig trig = build_canon_rig(target, synthetic_map());
  std::vector<CanonPose> poses = synthetic_wave_poses(srig, 10);
  std::vector<FrameInputs> in;
  for (const SourceFrame& f : source_frames(srig, trig, poses)) {
    FrameInputs fi;
    fi.source = f;
    fi.foot_contact = {true, true, false, false};
    in.push_back(fi);
  }
  uint32_t lh = box_vertex(side_box(0, kBoxHand), 0), rh = box_vertex(side_box(1, kBoxHand), 0);
  for (int t = 4; t < 10; ++t)
    in[t].contacts = {{lh, rh}, {lh + 1, rh + 1}};
  RetargetSettings st;
  st.method = Method::NetworkEso;
  st.iterations = 20;
  st.step = 0.05;
  for (EsoSolver solver : {EsoSolver::Adam, EsoSolver::GradientDescent}) {
    EsoOptions plain_o, torch_o;
    plain_o.solver = torch_o.solver = solver;
    torch_o.plain_steps = false;
    plain_o.keep_best = false; // autograd steps decode the last iterate
    // Plain gradient descent needs a small alpha (the foot term oscillates at 0.05).
    st.step = solver == EsoSolver::Adam ? 0.05 : 0.002;
    NetworkRetargeter plain(w, srig, target, trig, nullptr, plain_o);
    NetworkRetargeter autograd(w, srig, target, trig, nullptr, torch_o);
    std::vector<CanonPose> p = plain.run(poses, in, 30.0f, st);
    std::vector<CanonPose> q = autograd.run(poses, in, 30.0f, st);
    REQUIRE(p.size() == q.size());
    double worst_angle = 0, worst_hips = 0, moved = 0;
    std::vector<CanonPose> no_eso;
    {
      RetargetSettings ns = st;
      ns.method = Method::Network;
      no_eso = plain.run(poses, in, 30.0f, ns);
    }
    for (size_t t = 0; t < p.size(); ++t) {
      for (int c = 0; c < kCanonCount; ++c) {
        worst_angle = std::max(worst_angle, double(p[t].local[c].angularDistance(q[t].local[c])));
        moved = std::max(moved, double(p[t].local[c].angularDistance(no_eso[t].local[c])));
      }
      worst_hips = std::max(worst_hips, double((p[t].hips - q[t].hips).norm()));
    }
    INFO((solver == EsoSolver::Adam ? "Adam" : "gradient descent")
         << ": largest joint angle difference " << worst_angle << " rad, hips " << worst_hips
         << " m; ESO moved joints up to " << moved << " rad");
    CHECK(moved > (solver == EsoSolver::Adam ? 1e-3 : 1e-5));
    CHECK(worst_angle < 0.05 * moved);
    CHECK(worst_hips < 1e-4);
  }
}
