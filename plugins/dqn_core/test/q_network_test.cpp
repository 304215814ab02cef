// The Q-network: shapes, the rotation convention, save/load and its errors, and that a
// training step lowers the Huber loss at the executed pixel. Includes libtorch only to write a
// weights file of the wrong shape.
#include "plugins/dqn_core/q_network.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace rfgrasp::dqn {
namespace {

QInput randomInput(int S, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  QInput in;
  in.size_px = S;
  const std::size_t N = static_cast<std::size_t>(S) * S;
  in.color.assign(3 * N, 0.0f);
  in.depth.resize(N);
  in.kernel.assign(N, 1.0f);
  // A little colour noise on one channel; most of the structure is in smooth depth blobs so
  // that it survives the stride-2 sampling under rotation.
  for (std::size_t i = 0; i < N; ++i) in.color[i] = 0.1f * n(rng);
  for (int r = 0; r < S; ++r) {
    for (int c = 0; c < S; ++c) {
      in.depth[r * S + c] = 2.0f * std::exp(-((r - 20) * (r - 20) + (c - 40) * (c - 40)) / 60.0f) +
                            1.5f * std::exp(-((r - 45) * (r - 45) + (c - 15) * (c - 15)) / 30.0f);
    }
  }
  return in;
}

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rfgrasp_qnet_" + name)).string();
}

TEST(QNetworkTest, PredictsOneMapPerRotation) {
  auto net = QNetwork::create(3);
  ASSERT_TRUE(net) << net.error().message;
  EXPECT_GT(net->parameterCount(), 10000);
  auto q = net->predict(randomInput(64, 1));
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(q->size_px, 64);
  EXPECT_EQ(q->q.size(), static_cast<std::size_t>(kRotations) * 64 * 64);
  QInput bad = randomInput(64, 1);
  bad.size_px = 60;
  EXPECT_FALSE(net->predict(bad));
}

TEST(QNetworkTest, KernelIsMultipliedIntoTheOutput) {
  auto net = QNetwork::create(3);
  ASSERT_TRUE(net);
  QInput in = randomInput(64, 2);
  for (int c = 0; c < 64; ++c) in.kernel[10 * 64 + c] = 0.0f;  // a zero row
  auto q = net->predict(in);
  ASSERT_TRUE(q);
  for (int rot = 0; rot < kRotations; ++rot) EXPECT_EQ(q->at(rot, 10, 33), 0.0f);
}

// Turning the input by a quarter turn must turn rotation 8's map (90 degrees) into rotation
// 0's: Q_0(T x) = T(Q_8(x)) with (T z)[r][c] = z[c][S - 1 - r]. Equal up to the stride-2
// sampling grid, so the check is a correlation.
TEST(QNetworkTest, RotationsAreConsistentWithTurningTheInput) {
  auto net = QNetwork::create(5);
  ASSERT_TRUE(net);
  const int S = 64;
  const QInput x = randomInput(S, 3);
  QInput tx = x;
  const auto turn = [S](const float* z, float* out) {
    for (int r = 0; r < S; ++r) {
      for (int c = 0; c < S; ++c) out[r * S + c] = z[c * S + (S - 1 - r)];
    }
  };
  turn(x.depth.data(), tx.depth.data());
  for (int k = 0; k < 3; ++k) turn(x.color.data() + k * S * S, tx.color.data() + k * S * S);
  auto qx = net->predict(x);
  auto qtx = net->predict(tx);
  ASSERT_TRUE(qx && qtx);
  std::vector<float> expect(S * S), wrong(S * S);
  turn(qx->q.data() + 8 * S * S, expect.data());
  const auto corr = [&](const std::vector<float>& a, int rot) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    for (int r = 8; r < S - 8; ++r) {
      for (int c = 8; c < S - 8; ++c) {
        const double u = a[r * S + c], v = qtx->at(rot, r, c);
        sa += u;
        sb += v;
        saa += u * u;
        sbb += v * v;
        sab += u * v;
        ++n;
      }
    }
    const double cov = sab / n - sa / n * sb / n;
    return cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  };
  const double right = corr(expect, 0);
  EXPECT_GT(right, 0.9);
  // The opposite sense (rotation 8 of the turned input against rotation 0) fits worse.
  turn(qx->q.data() + 0 * S * S, wrong.data());
  EXPECT_GT(right, corr(wrong, 8) - 1e-9);
  EXPECT_NEAR(rotationAngle(8), M_PI / 2, 1e-12);
}

TEST(QNetworkTest, SaveLoadRoundTripAndErrors) {
  auto net = QNetwork::create(11);
  ASSERT_TRUE(net);
  const std::string path = tmpPath("roundtrip.pt");
  ASSERT_TRUE(net->save(path));
  auto back = QNetwork::load(path);
  ASSERT_TRUE(back) << back.error().message;
  const QInput in = randomInput(32, 4);
  auto a = net->predict(in);
  auto b = back->predict(in);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->q, b->q);

  auto missing = QNetwork::load(tmpPath("does_not_exist.pt"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("rfgrasp-train"), std::string::npos);

  const std::string junk = tmpPath("junk.pt");
  std::ofstream(junk) << "not a tensor archive";
  auto j = QNetwork::load(junk);
  ASSERT_FALSE(j);
  EXPECT_EQ(j.error().code, ErrorCode::kInvalidArgument);

  // A weights file of the right format but another shape.
  const std::string wrong = tmpPath("wrong_shape.pt");
  {
    torch::serialize::OutputArchive ar;
    ar.write("rfgrasp_format", torch::tensor({std::int64_t{2}, std::int64_t{kRotations}}));
    ar.write("p_color_c1_weight", torch::zeros({8, 3, 3, 3}));
    ar.save_to(wrong);
  }
  auto w = QNetwork::load(wrong);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(w.error().message.find("color.c1.weight"), std::string::npos) << w.error().message;
  EXPECT_NE(w.error().message.find("8x3x3x3"), std::string::npos) << w.error().message;
  std::filesystem::remove(path);
  std::filesystem::remove(junk);
  std::filesystem::remove(wrong);
}

TEST(QNetworkTest, TrainingLowersTheLossAtTheExecutedPixel) {
  TrainOptions o;
  o.learning_rate = 1e-2;
  o.momentum = 0.0;
  auto net = QNetwork::create(2, o);
  ASSERT_TRUE(net);
  const QInput in = randomInput(32, 5);
  const std::vector<TrainSample> s{{&in, 3, 12, 20, 1.0}};
  auto before = net->evaluateLoss(s);
  ASSERT_TRUE(before);
  auto q0 = net->predict(in);
  ASSERT_TRUE(q0);
  std::vector<double> q_seen;
  for (int i = 0; i < 60; ++i) ASSERT_TRUE(net->trainStep(s, &q_seen));
  // q_seen holds each step's Q before it: it starts at predict()'s value and climbs to the label.
  ASSERT_EQ(q_seen.size(), 60u);
  EXPECT_NEAR(q_seen.front(), q0->at(3, 12, 20), 1e-5);
  EXPECT_GT(q_seen.back(), q_seen.front());
  auto after = net->evaluateLoss(s);
  ASSERT_TRUE(after);
  EXPECT_LT(*after, 0.5 * *before);
  std::vector<TrainSample> bad{{&in, 16, 0, 0, 1.0}};
  EXPECT_FALSE(net->trainStep(bad));
}

}  // namespace
}  // namespace rfgrasp::dqn
