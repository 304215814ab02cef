// The only translation unit of the DQN code that sees libtorch (see q_network.hpp).
#include "plugins/dqn_core/q_network.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>

namespace rfgrasp::dqn {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

double rotationAngle(int i) { return M_PI * static_cast<double>(i) / kRotations; }
double graspYaw(int i) { return rotationAngle(i) - M_PI / 2; }

bool QInput::valid() const {
  const std::size_t n = static_cast<std::size_t>(size_px) * size_px;
  return size_px >= 16 && size_px % 8 == 0 && color.size() == 3 * n && depth.size() == n &&
         kernel.size() == n;
}

namespace {

constexpr std::int64_t kFormatVersion = 2;  // 2: half-resolution trunk (16-24-32-32, 32)

nn::Conv2d conv(int in, int out, int k, int stride, int dilation = 1) {
  return nn::Conv2d(
      nn::Conv2dOptions(in, out, k).stride(stride).padding(dilation * (k / 2)).dilation(dilation));
}

// Trunk of one stream, reading the half-resolution input (4 mm per pixel for the default
// 224 px crop): 1/8 of the crop's resolution at the output, receptive field 27 px of the
// half-resolution input (about 11 cm, the mask's side).
struct TrunkImpl : nn::Module {
  explicit TrunkImpl(int in) {
    c1 = register_module("c1", conv(in, 16, 3, 2));
    c2 = register_module("c2", conv(16, 24, 3, 1));
    c3 = register_module("c3", conv(24, 32, 3, 2));
    c4 = register_module("c4", conv(32, 32, 3, 1, 2));
  }
  torch::Tensor forward(torch::Tensor x) {
    x = torch::relu(c1(x));
    x = torch::relu(c2(x));
    x = torch::relu(c3(x));
    return torch::relu(c4(x));
  }
  nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
};
TORCH_MODULE(Trunk);

struct NetImpl : nn::Module {
  NetImpl() {
    color = register_module("color", Trunk(3));
    depth = register_module("depth", Trunk(3));
    h1 = register_module("h1", conv(64, 32, 1, 1));
    h2 = register_module("h2", conv(32, 1, 1, 1));
  }
  /// color, depth: [N, 3, S/2, S/2] (already rotated, half resolution) -> [N, 1, S/8, S/8]
  torch::Tensor forward(const torch::Tensor& c, const torch::Tensor& d) {
    auto f = torch::cat({color(c), depth(d)}, 1);
    return h2(torch::relu(h1(f)));
  }
  Trunk color{nullptr}, depth{nullptr};
  nn::Conv2d h1{nullptr}, h2{nullptr};
};
TORCH_MODULE(Net);

/// Sampling grids that rotate images by `angles`: output pixel o samples input R(angle) o
/// (normalised coordinates, x = column, y = row), so content turns by -angle.
torch::Tensor rotationGrid(const std::vector<double>& angles, std::int64_t size, double sign) {
  auto theta = torch::zeros({static_cast<std::int64_t>(angles.size()), 2, 3});
  auto a = theta.accessor<float, 3>();
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double c = std::cos(sign * angles[i]), s = std::sin(sign * angles[i]);
    a[i][0][0] = static_cast<float>(c);
    a[i][0][1] = static_cast<float>(-s);
    a[i][1][0] = static_cast<float>(s);
    a[i][1][1] = static_cast<float>(c);
  }
  return F::affine_grid(theta, {static_cast<std::int64_t>(angles.size()), 1, size, size},
                        /*align_corners=*/false);
}

torch::Tensor sample(const torch::Tensor& x, const torch::Tensor& grid) {
  return F::grid_sample(x, grid,
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kZeros)
                            .align_corners(false));
}

std::string flatKey(const std::string& name) {
  std::string k = name;
  for (auto& ch : k) {
    if (ch == '.') ch = '_';
  }
  return "p_" + k;
}

}  // namespace

struct QNetwork::Impl {
  Net net{nullptr};
  std::unique_ptr<torch::optim::Optimizer> optimizer;
  TrainOptions train;

  void makeOptimizer() {
    if (train.adam) {
      optimizer = std::make_unique<torch::optim::Adam>(
          net->parameters(),
          torch::optim::AdamOptions(train.learning_rate).weight_decay(train.weight_decay));
    } else {
      optimizer = std::make_unique<torch::optim::SGD>(net->parameters(),
                                                      torch::optim::SGDOptions(train.learning_rate)
                                                          .momentum(train.momentum)
                                                          .weight_decay(train.weight_decay));
    }
  }

  struct Inputs {
    torch::Tensor color, depth;  // [1,3,S/2,S/2] each (2 x 2 averaged)
    torch::Tensor kernel;        // [1,1,S,S]
  };
  static Inputs tensors(const QInput& in) {
    const std::int64_t S = in.size_px;
    Inputs t;
    const auto c = torch::from_blob(const_cast<float*>(in.color.data()), {1, 3, S, S});
    const auto d = torch::from_blob(const_cast<float*>(in.depth.data()), {1, 1, S, S});
    t.kernel = torch::from_blob(const_cast<float*>(in.kernel.data()), {1, 1, S, S}).clone();
    // The trunk reads the crop at half resolution (4 mm for the default 2 mm heightmaps): four
    // times fewer pixels per rotation, the receptive field in metres unchanged.
    t.color = F::avg_pool2d(c, F::AvgPool2dFuncOptions(2));
    t.depth = F::avg_pool2d(torch::cat({d, d, t.kernel}, 1), F::AvgPool2dFuncOptions(2));
    return t;
  }

  /// Q-maps of the given rotations of one input, kernel applied: [R, 1, S, S]. All rotations go
  /// through the trunks as one batch.
  torch::Tensor forward(const Inputs& in, const std::vector<double>& angles,
                        bool apply_kernel = true) {
    const std::int64_t R = static_cast<std::int64_t>(angles.size());
    const std::int64_t H = in.color.size(2);  // S / 2
    const std::int64_t S = in.kernel.size(2);
    const auto g_in = rotationGrid(angles, H, +1.0);
    const auto c = sample(in.color.expand({R, 3, H, H}), g_in);
    const auto d = sample(in.depth.expand({R, 3, H, H}), g_in);
    const auto q_low = net->forward(c, d);
    const auto q_rot = F::interpolate(q_low, F::InterpolateFuncOptions()
                                                 .size(std::vector<std::int64_t>{S, S})
                                                 .mode(torch::kBilinear)
                                                 .align_corners(false));
    // Q in (0, 1) (rewards are in [0, 1]) before the kernel: with a signed Q the product with
    // the kernel would make far-off pixels (kernel ~ 0, Q ~ 0) beat every negative Q near the
    // RF location, the opposite of attention.
    const auto q = torch::sigmoid(sample(q_rot, rotationGrid(angles, S, -1.0)));
    return apply_kernel ? q * in.kernel : q;
  }

  torch::Tensor samplesLoss(const std::vector<TrainSample>& samples, std::vector<double>* q_out) {
    std::vector<torch::Tensor> losses;
    for (const TrainSample& s : samples) {
      const Inputs in = tensors(*s.input);
      // The loss is on the network's Q before the kernel: multiplied in, a grasp a few sigma
      // from the RF location (kernel ~ 0) would teach nothing however it went, and its large
      // |Q - y| would keep it at the top of the prioritized replay. The kernel still weighs the
      // choice of action (predict) and is an input of the depth stream.
      const auto q = forward(in, {rotationAngle(s.rotation)}, /*apply_kernel=*/false);
      const auto qp = q.index({0, 0, s.row, s.col});
      if (q_out != nullptr) q_out->push_back(qp.item<double>());
      const auto target = torch::full({}, static_cast<float>(s.label));
      losses.push_back(F::smooth_l1_loss(qp, target));
    }
    return torch::stack(losses).mean();
  }
};

QNetwork::QNetwork(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
QNetwork::QNetwork(QNetwork&&) noexcept = default;
QNetwork& QNetwork::operator=(QNetwork&&) noexcept = default;
QNetwork::~QNetwork() = default;

void QNetwork::setThreads(int threads) { torch::set_num_threads(std::max(1, threads)); }

Expected<QNetwork> QNetwork::create(std::uint64_t seed, const TrainOptions& train) {
  try {
    torch::manual_seed(seed);
    auto impl = std::make_unique<Impl>();
    impl->net = Net(std::make_shared<NetImpl>());
    // He (Kaiming) initialisation for ReLU networks, as VPG does: libtorch's default conv
    // init (kaiming_uniform with a = sqrt(5)) shrinks the signal's variance about threefold per
    // layer, so a fresh network's Q hardly depends on its input or its early weights and
    // training from scratch barely moves it.
    {
      torch::NoGradGuard no_grad;
      for (auto& p : impl->net->named_parameters()) {
        if (p.key().ends_with("weight")) {
          torch::nn::init::kaiming_uniform_(p.value(), 0.0, torch::kFanIn, torch::kReLU);
        } else {
          p.value().zero_();
        }
      }
    }
    impl->train = train;
    impl->makeOptimizer();
    return QNetwork(std::move(impl));
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInternal, fmt::format("creating the Q-network: {}", e.what()));
  }
}

Expected<QNetwork> QNetwork::load(const std::string& path, const TrainOptions& train) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return fail(ErrorCode::kNotFound,
                fmt::format("grasp network weights '{}' not found (train them with "
                            "rfgrasp-train, or set the policy's 'weights' parameter)",
                            path));
  }
  auto created = create(0, train);
  if (!created) return created;
  QNetwork q = std::move(*created);
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::Tensor meta;
    if (!archive.try_read("rfgrasp_format", meta) || meta.numel() != 2) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("'{}' is not a grasp Q-network weights file (no rfgrasp_format "
                              "record)",
                              path));
    }
    const auto version = meta[0].item<std::int64_t>();
    const auto rotations = meta[1].item<std::int64_t>();
    if (version != kFormatVersion || rotations != kRotations) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("'{}' has weights format {} for {} rotations; this policy reads "
                              "format {} for {} rotations",
                              path, version, rotations, kFormatVersion, kRotations));
    }
    torch::NoGradGuard no_grad;
    for (auto& p : q.impl_->net->named_parameters()) {
      torch::Tensor t;
      if (!archive.try_read(flatKey(p.key()), t)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("'{}' lacks the tensor '{}' of this network", path, p.key()));
      }
      if (t.sizes() != p.value().sizes()) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("'{}': tensor '{}' has shape {}, the network needs {} (weights "
                                "of another network shape)",
                                path, p.key(), fmt::join(t.sizes(), "x"),
                                fmt::join(p.value().sizes(), "x")));
      }
      p.value().copy_(t.to(torch::kFloat32));
    }
    return q;
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("reading grasp network weights '{}': {}", path, e.what()));
  }
}

Expected<void> QNetwork::save(const std::string& path) const {
  try {
    torch::serialize::OutputArchive archive;
    archive.write("rfgrasp_format", torch::tensor({kFormatVersion, std::int64_t{kRotations}}));
    for (const auto& p : impl_->net->named_parameters()) {
      archive.write(flatKey(p.key()), p.value().detach());
    }
    archive.save_to(path);
    return {};
  } catch (const std::exception& e) {
    return fail(ErrorCode::kIo, fmt::format("writing '{}': {}", path, e.what()));
  }
}

Expected<void> QNetwork::saveOptimizer(const std::string& path) const {
  try {
    torch::serialize::OutputArchive archive;
    impl_->optimizer->save(archive);
    archive.save_to(path);
    return {};
  } catch (const std::exception& e) {
    return fail(ErrorCode::kIo, fmt::format("writing optimizer state '{}': {}", path, e.what()));
  }
}

Expected<void> QNetwork::loadOptimizer(const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    impl_->optimizer->load(archive);
    return {};
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("reading optimizer state '{}': {}", path, e.what()));
  }
}

Expected<QMaps> QNetwork::predict(const QInput& input) const {
  if (!input.valid()) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("Q-network input of {} px a side must be a multiple of 8 (>= 16) "
                            "with 3 colour, 1 depth and 1 kernel channels",
                            input.size_px));
  }
  try {
    c10::InferenceMode inference;
    torch::NoGradGuard no_grad;
    std::vector<double> angles;
    for (int i = 0; i < kRotations; ++i) angles.push_back(rotationAngle(i));
    const auto q = impl_->forward(Impl::tensors(input), angles).contiguous();
    QMaps out;
    out.size_px = input.size_px;
    out.q.assign(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
    return out;
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInternal, fmt::format("Q-network forward pass: {}", e.what()));
  }
}

namespace {
Expected<void> checkSamples(const std::vector<TrainSample>& samples) {
  if (samples.empty()) return fail(ErrorCode::kInvalidArgument, "no training samples");
  for (const auto& s : samples) {
    if (s.input == nullptr || !s.input->valid() || s.rotation < 0 || s.rotation >= kRotations ||
        s.row < 0 || s.col < 0 || s.row >= s.input->size_px || s.col >= s.input->size_px ||
        !std::isfinite(s.label)) {
      return fail(ErrorCode::kInvalidArgument,
                  "a training sample has no valid input, or its action lies outside it");
    }
  }
  return {};
}
}  // namespace

Expected<double> QNetwork::trainStep(const std::vector<TrainSample>& samples,
                                     std::vector<double>* q_before) {
  if (auto ok = checkSamples(samples); !ok) return std::unexpected(ok.error());
  try {
    impl_->net->train();
    impl_->optimizer->zero_grad();
    auto loss = impl_->samplesLoss(samples, q_before);
    loss.backward();
    impl_->optimizer->step();
    return loss.item<double>();
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInternal, fmt::format("Q-network training step: {}", e.what()));
  }
}

Expected<double> QNetwork::evaluateLoss(const std::vector<TrainSample>& samples) const {
  if (auto ok = checkSamples(samples); !ok) return std::unexpected(ok.error());
  try {
    torch::NoGradGuard no_grad;
    return impl_->samplesLoss(samples, nullptr).item<double>();
  } catch (const std::exception& e) {
    return fail(ErrorCode::kInternal, fmt::format("Q-network loss: {}", e.what()));
  }
}

std::int64_t QNetwork::parameterCount() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

}  // namespace rfgrasp::dqn
