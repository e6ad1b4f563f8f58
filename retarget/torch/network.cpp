// The RNN module and its weights file.
//
// File layout (little-endian):
//   8 bytes  "TACTNETW"
//   uint32   format version (kNetworkFormatVersion)
//   uint64   header size H
//   H bytes  JSON header: {"architecture": name, "sizes": {...}, "features": {...},
//            "tensors": [{"name", "shape", "offset"}], "blobs": [{"name", "offset", "size"}],
//            "training": {...}}
//   payload  float32 tensors and blobs at the header's offsets (relative to the payload start)
#include "retarget/torch/network_model.h"

#include "engine/core/error.h"
#include "engine/core/files.h"

#include <cstring>

// OpenBLAS's own thread count (LibTorch's BLAS here); weak so that another BLAS links too.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace tactile {

namespace {

constexpr char kMagic[8] = {'T', 'A', 'C', 'T', 'N', 'E', 'T', 'W'};

nlohmann::json sizes_json(const NetworkArchitecture& a) {
  return {{"encoder_hidden", a.encoder_hidden}, {"encoder_layers", a.encoder_layers},
          {"decoder_hidden", a.decoder_hidden}, {"decoder_layers", a.decoder_layers},
          {"point_hidden", a.point_hidden},     {"geometry_code", a.geometry_code}};
}

nlohmann::json features_json() {
  return {{"source", net::kSourceFeatures},
          {"previous", net::kPreviousFeatures},
          {"skeleton", net::kSkeletonFeatures},
          {"point", net::kPointFeatures},
          {"joints", kCanonCount}};
}

struct ParsedHeader {
  NetworkInfo info;
  nlohmann::json header;
  size_t payload = 0; // offset of the payload in the file
};

ParsedHeader parse_header(const std::string& path, const std::vector<unsigned char>& bytes) {
  auto fail = [&](const std::string& why) { return Error(path, why); };
  if (bytes.size() < 20 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw fail("not a Tactile network weights file (bad magic)");
  uint32_t version;
  uint64_t hsize;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&hsize, bytes.data() + 12, 8);
  if (version != uint32_t(kNetworkFormatVersion))
    throw fail("network weights format version " + std::to_string(version) +
               "; this build reads version " + std::to_string(kNetworkFormatVersion) +
               " (retrain with `tactile train` or use weights of this version)");
  if (hsize > bytes.size() - 20) throw fail("truncated network weights file (header)");
  ParsedHeader p;
  try {
    p.header = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + hsize);
  } catch (const std::exception& e) {
    throw fail(std::string("corrupt network weights header: ") + e.what());
  }
  p.payload = 20 + hsize;
  try {
    NetworkInfo& info = p.info;
    info.path = path;
    info.format_version = int(version);
    info.architecture_name = p.header.at("architecture").get<std::string>();
    if (info.architecture_name != kNetworkArchitectureName)
      throw fail("network architecture '" + info.architecture_name + "'; this build implements '" +
                 kNetworkArchitectureName + "'");
    if (p.header.at("features") != features_json())
      throw fail("network feature layout " + p.header.at("features").dump() +
                 " differs from this build's " + features_json().dump());
    const auto& s = p.header.at("sizes");
    NetworkArchitecture& a = info.architecture;
    a.encoder_hidden = s.at("encoder_hidden").get<int>();
    a.encoder_layers = s.at("encoder_layers").get<int>();
    a.decoder_hidden = s.at("decoder_hidden").get<int>();
    a.decoder_layers = s.at("decoder_layers").get<int>();
    a.point_hidden = s.at("point_hidden").get<int>();
    a.geometry_code = s.at("geometry_code").get<int>();
    try {
      a.validate();
    } catch (const Error& e) {
      throw fail(std::string("network sizes: ") + e.what());
    }
    for (const auto& t : p.header.at("tensors")) {
      int64_t n = 1;
      for (const auto& d : t.at("shape"))
        n *= d.get<int64_t>();
      info.parameters += n;
    }
    info.training_json = p.header.value("training", nlohmann::json::object()).dump();
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("corrupt network weights header: ") + e.what());
  }
  return p;
}

std::string shape_string(const std::vector<int64_t>& s) {
  std::string r = "[";
  for (size_t i = 0; i < s.size(); ++i)
    r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

} // namespace

void NetworkArchitecture::validate() const {
  auto check = [](int v, int lo, int hi, const char* name) {
    if (v < lo || v > hi)
      throw Error(std::string("network ") + name + " must be in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "], got " + std::to_string(v));
  };
  check(encoder_hidden, 1, 4096, "encoder_hidden");
  check(encoder_layers, 1, 8, "encoder_layers");
  check(decoder_hidden, 1, 4096, "decoder_hidden");
  check(decoder_layers, 1, 8, "decoder_layers");
  check(point_hidden, 1, 4096, "point_hidden");
  check(geometry_code, 1, 4096, "geometry_code");
}

std::string NetworkArchitecture::describe() const {
  return "encoder GRU " + std::to_string(encoder_layers) + "x" + std::to_string(encoder_hidden) +
         ", decoder GRU " + std::to_string(decoder_layers) + "x" + std::to_string(decoder_hidden) +
         ", PointNet 25-64-" + std::to_string(point_hidden) + "-" +
         std::to_string(2 * point_hidden) + " -> code " + std::to_string(geometry_code);
}

NetworkInfo read_network_info(const std::string& path) {
  return parse_header(path, read_file_bytes(path)).info;
}

std::string default_network_weights() {
  return std::string(TACTILE_SOURCE_DIR) + "/assets/network/tactile-net.bin";
}

namespace net {

RetargetNetImpl::RetargetNetImpl(const NetworkArchitecture& a) : arch(a) {
  arch.validate();
  encoder = register_module(
      "encoder", torch::nn::GRU(torch::nn::GRUOptions(kSourceFeatures, arch.encoder_hidden)
                                    .num_layers(arch.encoder_layers)
                                    .batch_first(true)));
  int in = arch.encoder_hidden + kPreviousFeatures + condition_size();
  for (int l = 0; l < arch.decoder_layers; ++l) {
    decoder.push_back(register_module("decoder" + std::to_string(l),
                                      torch::nn::GRUCell(in, arch.decoder_hidden)));
    in = arch.decoder_hidden;
  }
  point1 = register_module("point1", torch::nn::Linear(kPointFeatures, 64));
  point2 = register_module("point2", torch::nn::Linear(64, arch.point_hidden));
  point3 = register_module("point3", torch::nn::Linear(arch.point_hidden, 2 * arch.point_hidden));
  geometry =
      register_module("geometry", torch::nn::Linear(2 * arch.point_hidden, arch.geometry_code));
  rotation_head =
      register_module("rotation_head", torch::nn::Linear(arch.decoder_hidden, kRotationFeatures));
  root_head = register_module("root_head", torch::nn::Linear(arch.decoder_hidden, 3));
  {
    // Heads start near zero: the untrained network outputs the copy pose.
    torch::NoGradGuard ng;
    rotation_head->weight.mul_(0.01);
    rotation_head->bias.zero_();
    root_head->weight.mul_(0.01);
    root_head->bias.zero_();
  }
  source_mean = register_buffer("source_mean", torch::zeros({kSourceFeatures}));
  source_std = register_buffer("source_std", torch::ones({kSourceFeatures}));
}

Tensor RetargetNetImpl::normalize_source(const Tensor& x) const {
  return (x - source_mean) / source_std;
}

Tensor RetargetNetImpl::normalize_previous(const Tensor& x) const {
  return (x - source_mean.narrow(0, 0, kPreviousFeatures)) /
         source_std.narrow(0, 0, kPreviousFeatures);
}

Tensor RetargetNetImpl::geometry_code(const Tensor& points) {
  Tensor x = torch::relu(point1(points));
  x = torch::relu(point2(x));
  x = torch::relu(point3(x));
  x = std::get<0>(x.max(-2));
  return geometry(x);
}

Tensor RetargetNetImpl::encode(const Tensor& features, Tensor* state) {
  auto out =
      state && state->defined() ? encoder->forward(features, *state) : encoder->forward(features);
  if (state) *state = std::get<1>(out);
  return std::get<0>(out);
}

std::pair<Tensor, Tensor> RetargetNetImpl::decode(const Tensor& h_enc, const Tensor& condition,
                                                  const Tensor& previous,
                                                  std::vector<Tensor>& hidden) {
  Tensor x = torch::cat({h_enc, previous, condition}, 1);
  for (size_t l = 0; l < decoder.size(); ++l) {
    hidden[l] = decoder[l]->forward(x, hidden[l]);
    x = hidden[l];
  }
  return {rotation_head(x), root_head(x)};
}

std::vector<Tensor> RetargetNetImpl::initial_decoder_state(int64_t batch) const {
  std::vector<Tensor> h;
  for (int l = 0; l < arch.decoder_layers; ++l)
    h.push_back(torch::zeros({batch, arch.decoder_hidden}));
  return h;
}

int64_t RetargetNetImpl::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : parameters())
    n += p.numel();
  return n;
}

void set_torch_threads(int n) {
  if (n <= 0) return;
  at::set_num_threads(n);
  if (openblas_set_num_threads) openblas_set_num_threads(n);
}

Tensor point_tensor(const CanonRig& target) {
  std::vector<float> f = point_features(target);
  if (f.empty()) throw Error("the network needs a target mesh (the PointNet reads its vertices)");
  return torch::from_blob(f.data(), {int64_t(f.size() / kPointFeatures), kPointFeatures},
                          torch::kFloat32)
      .clone();
}

Tensor target_condition(RetargetNet& net, const CanonRig& target, const Tensor& points) {
  std::vector<float> s = skeleton_features(target);
  Tensor skel = torch::from_blob(s.data(), {kSkeletonFeatures}, torch::kFloat32).clone();
  return torch::cat({skel, net->geometry_code(points)}, 0);
}

namespace {
Tensor six_d(const Tensor& local) { // [B, 22, 3, 3] -> [B, 132]
  const int64_t B = local.size(0);
  return torch::cat({local.select(-1, 0), local.select(-1, 1)}, -1).reshape({B, kRotationFeatures});
}
const Tensor& identity_6d() {
  static const Tensor t = [] {
    Tensor i = torch::zeros({kCanonCount, 6});
    i.select(1, 0).fill_(1.0f);
    i.select(1, 4).fill_(1.0f);
    return i;
  }();
  return t;
}
} // namespace

FrameOut finish_frame(RetargetNet& net, const Tensor& rotation_head, const Tensor& root_head,
                      const Tensor& reference, const Tensor& source_velocity, const Tensor& unit,
                      const Tensor& correction) {
  const int64_t B = rotation_head.size(0);
  Tensor d6 = rotation_head.view({B, kCanonCount, 6}) + identity_6d();
  FrameOut out;
  out.local = torch::matmul(reference, energy::matrix_from_6d(d6));
  out.root_velocity = source_velocity + root_head * unit;
  if (correction.defined()) out.root_velocity = out.root_velocity + correction;
  out.previous =
      net->normalize_previous(torch::cat({six_d(out.local), out.root_velocity / unit}, 1));
  return out;
}

Tensor initial_previous(RetargetNet& net, const Tensor& reference0) {
  const int64_t B = reference0.size(0);
  return net->normalize_previous(torch::cat({six_d(reference0), torch::zeros({B, 3})}, 1));
}

LoadedNetwork load_network(const std::string& path) {
  std::vector<unsigned char> bytes = read_file_bytes(path);
  ParsedHeader p = parse_header(path, bytes);
  LoadedNetwork out;
  out.info = p.info;
  out.training = p.header.value("training", nlohmann::json::object());
  out.net = RetargetNet(p.info.architecture);
  const size_t payload_size = bytes.size() - p.payload;
  std::map<std::string, const nlohmann::json*> table;
  try {
    for (const auto& t : p.header.at("tensors"))
      table[t.at("name").get<std::string>()] = &t;
    auto named = out.net->named_parameters(true);
    auto buffers = out.net->named_buffers(true);
    std::vector<std::pair<std::string, Tensor>> all;
    for (const auto& kv : named)
      all.emplace_back(kv.key(), kv.value());
    for (const auto& kv : buffers)
      all.emplace_back(kv.key(), kv.value());
    if (all.size() != table.size())
      throw Error(path, "network has " + std::to_string(table.size()) +
                            " tensors; the architecture expects " + std::to_string(all.size()));
    torch::NoGradGuard ng;
    for (auto& [name, tensor] : all) {
      auto it = table.find(name);
      if (it == table.end()) throw Error(path, "network tensor '" + name + "' missing");
      std::vector<int64_t> shape = it->second->at("shape").get<std::vector<int64_t>>();
      if (shape != tensor.sizes().vec())
        throw Error(path, "network tensor '" + name + "' has shape " + shape_string(shape) +
                              "; the architecture expects " + shape_string(tensor.sizes().vec()));
      uint64_t offset = it->second->at("offset").get<uint64_t>();
      uint64_t size = uint64_t(tensor.numel()) * 4;
      if (offset > payload_size || size > payload_size - offset)
        throw Error(path, "truncated network weights file (tensor '" + name + "')");
      Tensor src =
          torch::from_blob(bytes.data() + p.payload + offset, tensor.sizes(), torch::kFloat32);
      if (!torch::isfinite(src).all().item<bool>())
        throw Error(path, "network tensor '" + name + "' holds non-finite values");
      tensor.copy_(src);
    }
    for (const auto& b : p.header.value("blobs", nlohmann::json::array())) {
      uint64_t offset = b.at("offset").get<uint64_t>(), size = b.at("size").get<uint64_t>();
      if (offset > payload_size || size > payload_size - offset)
        throw Error(path, "truncated network weights file (blob)");
      const char* s = reinterpret_cast<const char*>(bytes.data() + p.payload + offset);
      out.blobs[b.at("name").get<std::string>()] = std::string(s, s + size);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("corrupt network weights header: ") + e.what());
  }
  if (!(out.net->source_std > 0).all().item<bool>())
    throw Error(path, "network normalisation statistics are not positive");
  out.net->eval();
  return out;
}

void save_network(const std::string& path, RetargetNet& net, const nlohmann::json& training,
                  const std::map<std::string, std::string>& blobs) {
  nlohmann::json h;
  h["architecture"] = kNetworkArchitectureName;
  h["description"] = net->arch.describe();
  h["sizes"] = sizes_json(net->arch);
  h["features"] = features_json();
  h["training"] = training;
  std::string payload;
  nlohmann::json tensors = nlohmann::json::array();
  auto add = [&](const std::string& name, const Tensor& t) {
    Tensor c = t.detach().to(torch::kFloat32).contiguous();
    tensors.push_back({{"name", name}, {"shape", c.sizes().vec()}, {"offset", payload.size()}});
    payload.append(reinterpret_cast<const char*>(c.data_ptr<float>()), size_t(c.numel()) * 4);
  };
  for (const auto& kv : net->named_parameters(true))
    add(kv.key(), kv.value());
  for (const auto& kv : net->named_buffers(true))
    add(kv.key(), kv.value());
  h["tensors"] = tensors;
  nlohmann::json bl = nlohmann::json::array();
  for (const auto& [name, data] : blobs) {
    bl.push_back({{"name", name}, {"offset", payload.size()}, {"size", data.size()}});
    payload += data;
  }
  h["blobs"] = bl;
  std::string header = h.dump();
  std::string file(kMagic, 8);
  uint32_t version = kNetworkFormatVersion;
  uint64_t hsize = header.size();
  file.append(reinterpret_cast<const char*>(&version), 4);
  file.append(reinterpret_cast<const char*>(&hsize), 8);
  file += header;
  file += payload;
  write_file_atomic(path, file.data(), file.size());
}

} // namespace net

void write_initial_network(const std::string& path, const NetworkArchitecture& architecture,
                           uint64_t seed) {
  torch::manual_seed(seed);
  net::RetargetNet n(architecture);
  net::save_network(path, n, {{"initial", true}, {"seed", seed}});
}

std::vector<float> network_geometry_code(const std::string& weights_path,
                                         const std::vector<float>& point_features) {
  if (point_features.empty() || point_features.size() % net::kPointFeatures != 0)
    throw Error("geometry code: point features must be a non-empty multiple of " +
                std::to_string(net::kPointFeatures));
  net::LoadedNetwork n = net::load_network(weights_path);
  torch::NoGradGuard ng;
  std::vector<float> f = point_features;
  net::Tensor pts = torch::from_blob(
      f.data(), {int64_t(f.size() / net::kPointFeatures), net::kPointFeatures}, torch::kFloat32);
  net::Tensor code = n.net->geometry_code(pts).contiguous();
  return std::vector<float>(code.data_ptr<float>(), code.data_ptr<float>() + code.numel());
}

} // namespace tactile
