#pragma once
// The grasping Q-network (paper §V-B, Fig. 5; VPG's fully convolutional DQN), behind a light
// header: libtorch stays inside q_network.cpp.
//
// Input (one state): a colour stream (3 channels, normalised RGB) and a depth stream (two copies
// of the normalised depth heightmap plus the attention kernel), size_px x size_px. The input is
// rotated in `kRotations` directions over 180 degrees (the two-finger gripper is symmetric, so
// 16 directions over 180 degrees give 11.25 degree steps); each rotated copy goes through both
// trunks, the features are concatenated, two 1 x 1 convolutions give a Q-map that is upsampled
// back to the input's size and rotated back. The attention kernel is multiplied into that map
// (the paper's "multiplied by DQN's last layer").
//
// The crop is averaged 2 x 2 first (4 mm per pixel for the default 224 px crop at 2 mm): the
// trunks read 112 x 112, all rotations as one batch.
// Trunk (one per stream; DenseNet-121 is the paper's, sized down for CPU and trained from
// scratch here since no pretrained weights can be downloaded):
//   conv3x3/2 (16) - conv3x3 (24) - conv3x3/2 (32) - conv3x3 dilation 2 (32), each followed by
//   ReLU: 1/8 of the crop's resolution, receptive field 27 half-resolution pixels (about 11 cm).
// Head: concat (64) - conv1x1 (32) - ReLU - conv1x1 (1) - bilinear x8, rotated back, sigmoid
// (Q in (0, 1), like the rewards), times the kernel.
//
// Rotation convention: in rotated copy i the gripper closes along the image's column axis;
// back in the heightmap that is the direction at yaw rotationAngle(i) from world +x (columns
// run along +x and rows along +y, see heightmap.hpp). The GraspDecision's yaw_rad is the tcp's
// yaw (the engine's pose Rz(yaw) * Rx(pi), fingers closing along the tcp's y axis), so the
// decision for rotation i has yaw_rad = rotationAngle(i) - pi/2: see graspYaw().

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::dqn {

constexpr int kRotations = 16;

/// Yaw of the gripper's closing direction for rotation i, radians in [0, pi).
double rotationAngle(int i);
/// The tcp yaw that closes the fingers along rotation i (rotationAngle(i) - pi/2, in
/// [-pi/2, pi/2)): top-down tcp pose Rz(yaw) * Rx(pi) with the fingers closing along its y.
double graspYaw(int i);

/// One state as the network reads it; channels are size_px x size_px, row-major.
struct QInput {
  int size_px = 0;
  std::vector<float> color;   ///< 3 channels, normalised
  std::vector<float> depth;   ///< 1 channel, normalised (the network uses it twice)
  std::vector<float> kernel;  ///< 1 channel in [0, 1]: fed to the depth stream and multiplied
                              ///< into the output
  [[nodiscard]] bool valid() const;
};

/// Q-maps for all rotations: q[(rot * size + row) * size + col], kernel applied.
struct QMaps {
  int size_px = 0;
  std::vector<float> q;
  [[nodiscard]] float at(int rot, int row, int col) const {
    return q[(static_cast<std::size_t>(rot) * size_px + row) * size_px + col];
  }
};

struct TrainOptions {
  double learning_rate = 1e-4;  ///< the paper's SGD settings
  double momentum = 0.9;
  double weight_decay = 2e-5;
  bool adam = false;  ///< Adam (lr, weight_decay; no momentum) instead of SGD
};

/// One training sample: the executed action of a state and its label (the Q-learning target).
struct TrainSample {
  const QInput* input = nullptr;
  int rotation = 0, row = 0, col = 0;
  double label = 0.0;
};

class QNetwork {
 public:
  /// A freshly initialised network (Kaiming-uniform weights from `seed`).
  static Expected<QNetwork> create(std::uint64_t seed, const TrainOptions& train = {});
  /// Loads weights written by save(). kNotFound for a missing file; kInvalidArgument for a file
  /// that is not a weights file or whose tensors do not fit this network's shapes (the message
  /// names the first mismatching tensor).
  static Expected<QNetwork> load(const std::string& path, const TrainOptions& train = {});

  QNetwork(QNetwork&&) noexcept;
  QNetwork& operator=(QNetwork&&) noexcept;
  ~QNetwork();

  Expected<void> save(const std::string& path) const;
  /// The optimizer's state (momentum buffers), for resumable training.
  Expected<void> saveOptimizer(const std::string& path) const;
  Expected<void> loadOptimizer(const std::string& path);

  /// Q-maps of all kRotations rotations of the input (no gradients).
  Expected<QMaps> predict(const QInput& input) const;
  /// One SGD (or Adam) step on the Huber loss between the samples' labels and the network's Q
  /// at their executed pixels, before the kernel is multiplied in (gradients flow through those
  /// pixels only). Returns the mean loss before
  /// the step; `q_before` receives each sample's Q before the step when not null.
  Expected<double> trainStep(const std::vector<TrainSample>& samples,
                             std::vector<double>* q_before = nullptr);
  /// The Huber loss of the samples without changing the network.
  Expected<double> evaluateLoss(const std::vector<TrainSample>& samples) const;

  /// Number of trainable scalars.
  [[nodiscard]] std::int64_t parameterCount() const;

  /// Threads libtorch uses in this process (it is process-wide).
  static void setThreads(int threads);

 private:
  struct Impl;
  explicit QNetwork(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::dqn
