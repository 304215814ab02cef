#include "core/rf/localizer.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "core/rf/epc.hpp"

namespace rfgrasp::rf {
namespace {

using geometry::Mat3;
using geometry::Vec3;
using Complex = std::complex<double>;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Round-trip phase per metre of one-way range at frequency f.
double roundTripWaveNumber(double frequency_hz) {
  return 2.0 * kTwoPi * frequency_hz / kSpeedOfLight_m_s;
}
/// Band centre used to split the range profile into a fast carrier and a slow envelope.
constexpr double kCentreFrequency_hz = 915.0e6;

double wrapPi(double a) {
  a = std::remainder(a, kTwoPi);
  return a <= -std::numbers::pi ? a + kTwoPi : a;
}

// All reads of one channel on one antenna, summed as unit phasors (after calibration).
struct Group {
  int antenna = 0;  // index into the antenna list
  int offset = 0;   // index of the unknown offset this group shares
  double k = 0.0;   // round-trip wave number, rad/m
  Complex z;        // sum of exp(j*phase)
  double n = 0.0;   // number of reads
  double phase = 0.0;  // arg(z)
};

struct Read {
  int offset = 0;
  int antenna = 0;
  double k = 0.0;
  double phase = 0.0;
};

// R(d) = sum_g z_g exp(-j k_g d) over one antenna's groups, tabulated on a fine range grid. The
// carrier exp(-j k_c d) is applied exactly per sample; the envelope sum_g z_g exp(-j (k_g -
// k_c) d) varies slowly (0.5 rad/m across the band) and is interpolated between coarse nodes.
class RangeTable {
 public:
  RangeTable(std::span<const Group> groups, double d_min, double d_max) {
    constexpr double kFineStep = 0.0005;
    constexpr int kPerNode = 20;  // coarse node every 1 cm
    d0_ = std::max(0.0, d_min);
    inv_step_ = 1.0 / kFineStep;
    const int n_fine = static_cast<int>(std::ceil((d_max - d0_) / kFineStep)) + 2;
    const int n_nodes = n_fine / kPerNode + 2;
    const double kc = roundTripWaveNumber(kCentreFrequency_hz);
    std::vector<Complex> envelope(static_cast<std::size_t>(n_nodes), Complex{});
    for (const auto& g : groups) {
      const double dk = g.k - kc;
      for (int j = 0; j < n_nodes; ++j) {
        const double d = d0_ + j * kPerNode * kFineStep;
        envelope[static_cast<std::size_t>(j)] += g.z * std::polar(1.0, -dk * d);
      }
    }
    table_.resize(static_cast<std::size_t>(n_fine));
    const Complex step = std::polar(1.0, -kc * kFineStep);
    Complex carrier;
    for (int i = 0; i < n_fine; ++i) {
      const double d = d0_ + i * kFineStep;
      if (i % 64 == 0) carrier = std::polar(1.0, -kc * d);  // re-anchor against drift
      const int j = i / kPerNode;
      const double t = static_cast<double>(i % kPerNode) / kPerNode;
      const Complex e = envelope[static_cast<std::size_t>(j)] * (1.0 - t) +
                        envelope[static_cast<std::size_t>(j + 1)] * t;
      table_[static_cast<std::size_t>(i)] = carrier * e;
      carrier *= step;
    }
  }

  [[nodiscard]] Complex at(double d) const {
    const double t = (d - d0_) * inv_step_;
    const int last = static_cast<int>(table_.size()) - 2;
    int i = static_cast<int>(t);
    i = std::clamp(i, 0, last);
    const double f = std::clamp(t - i, 0.0, 1.0);
    const auto& a = table_[static_cast<std::size_t>(i)];
    const auto& b = table_[static_cast<std::size_t>(i + 1)];
    return a + (b - a) * f;
  }

 private:
  double d0_ = 0.0;
  double inv_step_ = 1.0;
  std::vector<Complex> table_;
};

struct Candidate {
  Vec3 p = Vec3::Zero();
  Eigen::VectorXd offsets;
  double score = 0.0;  // exact hologram value (log-likelihood / kappa)
};

// The per-tag problem: groups, reads and the geometry they refer to.
class Problem {
 public:
  Problem(std::vector<Group> groups, std::vector<Read> reads, int n_offsets,
          std::vector<Vec3> antennas, bool coherent)
      : groups_(std::move(groups)),
        reads_(std::move(reads)),
        n_offsets_(n_offsets),
        antennas_(std::move(antennas)),
        coherent_(coherent) {}

  [[nodiscard]] int offsets() const { return n_offsets_; }
  [[nodiscard]] const std::vector<Group>& groups() const { return groups_; }

  // Exact hologram value at p: the log-likelihood divided by kappa, offsets maximised out.
  [[nodiscard]] double score(const Vec3& p) const {
    std::vector<Complex> per_offset(static_cast<std::size_t>(n_offsets_), Complex{});
    for (const auto& g : groups_) {
      const double d = (p - antennas_[static_cast<std::size_t>(g.antenna)]).norm();
      per_offset[static_cast<std::size_t>(g.offset)] += g.z * std::polar(1.0, -g.k * d);
    }
    double s = 0.0;
    for (const auto& c : per_offset) s += std::abs(c);
    return s;
  }

  [[nodiscard]] Eigen::VectorXd bestOffsets(const Vec3& p) const {
    std::vector<Complex> per_offset(static_cast<std::size_t>(n_offsets_), Complex{});
    for (const auto& g : groups_) {
      const double d = (p - antennas_[static_cast<std::size_t>(g.antenna)]).norm();
      per_offset[static_cast<std::size_t>(g.offset)] += g.z * std::polar(1.0, -g.k * d);
    }
    Eigen::VectorXd th(n_offsets_);
    for (int o = 0; o < n_offsets_; ++o) th[o] = std::arg(per_offset[static_cast<std::size_t>(o)]);
    return th;
  }

  // Robust (Huber) cost of the channel-mean residuals.
  [[nodiscard]] double cost(const Vec3& p, const Eigen::VectorXd& th, double huber) const {
    double c = 0.0;
    for (const auto& g : groups_) {
      const double r = residual(g, p, th);
      const double a = std::abs(r);
      c += g.n * (a <= huber ? 0.5 * r * r : huber * (a - 0.5 * huber));
    }
    return c;
  }

  // Levenberg-Marquardt on (p, offsets) from a starting point.
  Candidate refine(const Vec3& p0, double huber, int max_iterations) const {
    const int n = 3 + n_offsets_;
    Vec3 p = p0;
    Eigen::VectorXd th = bestOffsets(p);
    double current = cost(p, th, huber);
    double lambda = 1e-3;
    Eigen::MatrixXd H(n, n);
    Eigen::VectorXd b(n);
    for (int it = 0; it < max_iterations; ++it) {
      H.setZero();
      b.setZero();
      for (const auto& g : groups_) {
        const Vec3 diff = p - antennas_[static_cast<std::size_t>(g.antenna)];
        const double d = diff.norm();
        if (d < 1e-9) continue;
        const double r = residual(g, p, th);
        const double w = g.n * (std::abs(r) <= huber ? 1.0 : huber / std::abs(r));
        Eigen::VectorXd J = Eigen::VectorXd::Zero(n);
        J.head<3>() = -g.k * diff / d;
        J[3 + g.offset] = -1.0;
        H.noalias() += w * J * J.transpose();
        b.noalias() += w * J * r;
      }
      bool improved = false;
      for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
        Eigen::MatrixXd A = H;
        A.diagonal() += lambda * H.diagonal() + Eigen::VectorXd::Constant(n, 1e-9);
        const Eigen::VectorXd step = A.ldlt().solve(-b);
        const Vec3 p_new = p + step.head<3>();
        const Eigen::VectorXd th_new = th + step.tail(n_offsets_);
        const double c_new = cost(p_new, th_new, huber);
        if (std::isfinite(c_new) && c_new < current) {
          const double moved = step.head<3>().norm();
          p = p_new;
          th = th_new;
          current = c_new;
          lambda = std::max(lambda / 3.0, 1e-7);
          improved = true;
          if (moved < 1e-7) it = max_iterations;  // converged
        } else {
          lambda *= 4.0;
        }
      }
      if (!improved) break;
    }
    Candidate c;
    c.p = p;
    c.offsets = th;
    c.score = score(p);
    return c;
  }

  // Per-read residual variance at a solution (noise plus model error).
  [[nodiscard]] double readVariance(const Vec3& p, const Eigen::VectorXd& th) const {
    double s = 0.0;
    for (const auto& r : reads_) {
      const double d = (p - antennas_[static_cast<std::size_t>(r.antenna)]).norm();
      const double e = wrapPi(r.phase - r.k * d - th[r.offset]);
      s += e * e;
    }
    const double dof = std::max(1.0, static_cast<double>(reads_.size()) - 3.0 - n_offsets_);
    return std::max(s / dof, 1e-4);
  }

  // Fisher information of (p, offsets) for per-read phase variance sigma2.
  [[nodiscard]] Eigen::MatrixXd information(const Vec3& p, double sigma2) const {
    const int n = 3 + n_offsets_;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (const auto& g : groups_) {
      const Vec3 diff = p - antennas_[static_cast<std::size_t>(g.antenna)];
      const double d = diff.norm();
      if (d < 1e-9) continue;
      Eigen::VectorXd J = Eigen::VectorXd::Zero(n);
      J.head<3>() = -g.k * diff / d;
      J[3 + g.offset] = -1.0;
      H.noalias() += (g.n / sigma2) * J * J.transpose();
    }
    return H;
  }

 private:
  [[nodiscard]] double residual(const Group& g, const Vec3& p, const Eigen::VectorXd& th) const {
    const double d = (p - antennas_[static_cast<std::size_t>(g.antenna)]).norm();
    return wrapPi(g.phase - g.k * d - th[g.offset]);
  }

  std::vector<Group> groups_;
  std::vector<Read> reads_;
  int n_offsets_ = 1;
  std::vector<Vec3> antennas_;
  bool coherent_ = true;
};

double distanceToBox(const Vec3& a, const geometry::Aabb& box) {
  const Vec3 c = a.cwiseMax(box.min).cwiseMin(box.max);
  return (a - c).norm();
}

double farthestCorner(const Vec3& a, const geometry::Aabb& box) {
  double best = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? box.max.x() : box.min.x(), (i & 2) ? box.max.y() : box.min.y(),
                 (i & 4) ? box.max.z() : box.min.z());
    best = std::max(best, (a - c).norm());
  }
  return best;
}

}  // namespace

Expected<AntennaCalibration> calibrateAntennas(std::span<const hw::TagRead> reads,
                                               const hw::Epc& reference_epc,
                                               const Vec3& p_W_ref,
                                               std::span<const hw::AntennaInfo> antennas,
                                               int min_reads_per_antenna) {
  AntennaCalibration cal;
  for (const auto& a : antennas) {
    Complex sum{};
    int n = 0;
    const double d = (p_W_ref - a.T_W_A.translation()).norm();
    for (const auto& r : reads) {
      if (r.epc != reference_epc || r.antenna != a.port) continue;
      sum += std::polar(1.0, r.phase_rad - roundTripWaveNumber(r.frequency_hz) * d);
      ++n;
    }
    if (n < min_reads_per_antenna) {
      return fail(ErrorCode::kFailedPrecondition,
                  fmt::format("calibration: antenna {} read the reference tag {} {} times; "
                              "need at least {} (is the reference tag in view of it?)",
                              a.port, toHex(reference_epc), n, min_reads_per_antenna));
    }
    cal.phase_offset_rad[a.port] = std::arg(sum);
  }
  return cal;
}

Localizer::Localizer(std::vector<hw::AntennaInfo> antennas, LocalizerConfig config)
    : antennas_(std::move(antennas)), config_(config), offsets_rad_(antennas_.size(), 0.0) {}

Expected<Localizer> Localizer::create(std::vector<hw::AntennaInfo> antennas,
                                      LocalizerConfig config) {
  if (antennas.empty()) return fail(ErrorCode::kInvalidArgument, "localizer: no antennas");
  for (std::size_t i = 0; i < antennas.size(); ++i) {
    for (std::size_t j = i + 1; j < antennas.size(); ++j) {
      if (antennas[i].port == antennas[j].port) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("localizer: antenna port {} is listed twice", antennas[i].port));
      }
    }
  }
  if (!config.search_volume_W.valid()) {
    return fail(ErrorCode::kInvalidArgument,
                "localizer: search_volume_W must have min < max on every axis");
  }
  if (!(config.grid_step_m > 0.0) || config.candidates < 1 || config.max_iterations < 0 ||
      !(config.huber_rad > 0.0) || config.covariance_floor_m < 0.0) {
    return fail(ErrorCode::kInvalidArgument,
                "localizer: grid_step_m and huber_rad must be > 0, candidates >= 1, "
                "max_iterations and covariance_floor_m >= 0");
  }
  const Vec3 extent = config.search_volume_W.max - config.search_volume_W.min;
  if ((extent / config.grid_step_m).prod() > 2.0e7) {
    return fail(ErrorCode::kInvalidArgument,
                "localizer: search volume / grid_step_m gives more than 2e7 grid points");
  }
  return Localizer(std::move(antennas), config);
}

Expected<void> Localizer::setCalibration(AntennaCalibration calibration) {
  std::vector<double> offsets(antennas_.size(), 0.0);
  for (std::size_t i = 0; i < antennas_.size(); ++i) {
    const auto it = calibration.phase_offset_rad.find(antennas_[i].port);
    if (it == calibration.phase_offset_rad.end() || !std::isfinite(it->second)) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("calibration has no finite offset for antenna port {}",
                              antennas_[i].port));
    }
    offsets[i] = it->second;
  }
  offsets_rad_ = std::move(offsets);
  calibrated_ = true;
  return {};
}

Expected<TagEstimate> Localizer::localize(std::span<const hw::TagRead> reads) const {
  if (reads.empty()) return fail(ErrorCode::kNotFound, "tag not seen: no reads");
  const bool coherent = config_.offset_model == OffsetModel::kCalibratedAntennas;
  if (coherent && !calibrated_) {
    return fail(ErrorCode::kFailedPrecondition,
                "localizer: the calibrated-antennas model needs a calibration (calibrate with a "
                "reference tag first, or use OffsetModel::kPerTagAntenna)");
  }
  TagEstimate est;
  est.epc = reads.front().epc;
  est.first_seen_s = reads.front().stamp_s;
  est.last_seen_s = reads.front().stamp_s;

  // Group reads by (antenna, channel).
  std::vector<Group> groups;
  std::vector<Read> per_read;
  per_read.reserve(reads.size());
  std::vector<int> antenna_offset(antennas_.size(), -1);
  int n_offsets = coherent ? 1 : 0;
  std::vector<double> freqs;
  for (const auto& r : reads) {
    if (r.epc != est.epc) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("localize: reads of {} and {} mixed; pass one tag's reads",
                              toHex(est.epc), toHex(r.epc)));
    }
    if (!std::isfinite(r.phase_rad) || !std::isfinite(r.frequency_hz) || r.frequency_hz <= 0.0) {
      return fail(ErrorCode::kInvalidArgument,
                  "localize: a read has a non-finite phase or a non-positive frequency");
    }
    int ai = -1;
    for (std::size_t i = 0; i < antennas_.size(); ++i) {
      if (antennas_[i].port == r.antenna) ai = static_cast<int>(i);
    }
    if (ai < 0) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("localize: read from antenna port {}, which the localizer does "
                              "not know",
                              r.antenna));
    }
    if (antenna_offset[static_cast<std::size_t>(ai)] < 0) {
      antenna_offset[static_cast<std::size_t>(ai)] = coherent ? 0 : n_offsets++;
    }
    est.first_seen_s = std::min(est.first_seen_s, r.stamp_s);
    est.last_seen_s = std::max(est.last_seen_s, r.stamp_s);
    const double phase = r.phase_rad - offsets_rad_[static_cast<std::size_t>(ai)];
    const double k = roundTripWaveNumber(r.frequency_hz);
    per_read.push_back({antenna_offset[static_cast<std::size_t>(ai)], ai, k, phase});
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.antenna == ai && std::abs(g.k - k) < 1e-6 * k;
    });
    if (it == groups.end()) {
      groups.push_back({ai, antenna_offset[static_cast<std::size_t>(ai)], k, Complex{}, 0.0, 0.0});
      it = groups.end() - 1;
    }
    it->z += std::polar(1.0, phase);
    it->n += 1.0;
    if (std::none_of(freqs.begin(), freqs.end(),
                     [&](double f) { return std::abs(f - r.frequency_hz) < 1.0; })) {
      freqs.push_back(r.frequency_hz);
    }
  }
  for (auto& g : groups) g.phase = std::arg(g.z);
  est.read_count = static_cast<int>(reads.size());
  est.channel_count = static_cast<int>(freqs.size());
  est.antenna_count = static_cast<int>(
      std::count_if(antenna_offset.begin(), antenna_offset.end(), [](int o) { return o >= 0; }));

  std::vector<Vec3> positions;
  for (const auto& a : antennas_) positions.push_back(a.T_W_A.translation());
  const geometry::Aabb& box = config_.search_volume_W;
  const double step = config_.grid_step_m;

  // Hologram on the grid: coherent sum over antennas (one shared offset) or sum of magnitudes
  // (one offset per antenna).
  struct Active {
    int antenna;
    int offset;
    RangeTable table;
  };
  std::vector<Active> active;
  for (std::size_t ai = 0; ai < antennas_.size(); ++ai) {
    if (antenna_offset[ai] < 0) continue;
    std::vector<Group> mine;
    for (const auto& g : groups) {
      if (g.antenna == static_cast<int>(ai)) mine.push_back(g);
    }
    active.push_back({static_cast<int>(ai), antenna_offset[ai],
                      RangeTable(mine, distanceToBox(positions[ai], box) - 2 * step,
                                 farthestCorner(positions[ai], box) + 2 * step)});
  }
  const int nx = static_cast<int>(std::floor((box.max.x() - box.min.x()) / step)) + 1;
  const int ny = static_cast<int>(std::floor((box.max.y() - box.min.y()) / step)) + 1;
  const int nz = static_cast<int>(std::floor((box.max.z() - box.min.z()) / step)) + 1;
  const std::size_t na = active.size();
  std::vector<double> dx2(na * static_cast<std::size_t>(nx)), dy2(na * static_cast<std::size_t>(ny)),
      dz2(na * static_cast<std::size_t>(nz));
  for (std::size_t a = 0; a < na; ++a) {
    const Vec3& A = positions[static_cast<std::size_t>(active[a].antenna)];
    for (int i = 0; i < nx; ++i) dx2[a * nx + i] = std::pow(box.min.x() + i * step - A.x(), 2);
    for (int i = 0; i < ny; ++i) dy2[a * ny + i] = std::pow(box.min.y() + i * step - A.y(), 2);
    for (int i = 0; i < nz; ++i) dz2[a * nz + i] = std::pow(box.min.z() + i * step - A.z(), 2);
  }
  std::vector<float> grid(static_cast<std::size_t>(nx) * ny * nz);
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) {
      float* row = &grid[(static_cast<std::size_t>(iz) * ny + iy) * nx];
      for (int ix = 0; ix < nx; ++ix) {
        Complex sum{};
        double mag = 0.0;
        for (std::size_t a = 0; a < na; ++a) {
          const double d = std::sqrt(dx2[a * nx + ix] + dy2[a * ny + iy] + dz2[a * nz + iz]);
          const Complex v = active[a].table.at(d);
          if (coherent) {
            sum += v;
          } else {
            mag += std::abs(v);
          }
        }
        row[ix] = static_cast<float>(coherent ? std::abs(sum) : mag);
      }
    }
  }
  // Local maxima over the 26-neighbourhood, best first.
  std::vector<std::pair<float, std::size_t>> maxima;
  auto at = [&](int x, int y, int z) {
    return grid[(static_cast<std::size_t>(z) * ny + y) * nx + x];
  };
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const float v = at(ix, iy, iz);
        bool is_max = true;
        for (int dz = -1; dz <= 1 && is_max; ++dz) {
          for (int dy = -1; dy <= 1 && is_max; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = ix + dx, y = iy + dy, z = iz + dz;
              if ((dx | dy | dz) == 0 || x < 0 || y < 0 || z < 0 || x >= nx || y >= ny ||
                  z >= nz) {
                continue;
              }
              if (at(x, y, z) > v) {
                is_max = false;
                break;
              }
            }
          }
        }
        if (is_max) maxima.push_back({v, (static_cast<std::size_t>(iz) * ny + iy) * nx + ix});
      }
    }
  }
  const std::size_t keep = std::min<std::size_t>(maxima.size(),
                                                 static_cast<std::size_t>(config_.candidates));
  std::partial_sort(maxima.begin(), maxima.begin() + static_cast<std::ptrdiff_t>(keep),
                    maxima.end(), [](const auto& a, const auto& b) { return a.first > b.first; });

  Problem problem(std::move(groups), std::move(per_read), n_offsets, positions, coherent);
  geometry::Aabb allowed{box.min - Vec3::Constant(step), box.max + Vec3::Constant(step)};
  std::vector<Candidate> refined;
  for (std::size_t m = 0; m < keep; ++m) {
    const std::size_t idx = maxima[m].second;
    const int ix = static_cast<int>(idx % nx);
    const int iy = static_cast<int>((idx / nx) % ny);
    const int iz = static_cast<int>(idx / (static_cast<std::size_t>(nx) * ny));
    const Vec3 p0 = box.min + Vec3(ix, iy, iz) * step;
    Candidate c = problem.refine(p0, config_.huber_rad, config_.max_iterations);
    if (!allowed.contains(c.p)) {
      c.p = p0;  // the refinement left the search volume: keep the grid point
      c.offsets = problem.bestOffsets(p0);
      c.score = problem.score(p0);
    }
    const bool duplicate = std::any_of(refined.begin(), refined.end(), [&](const Candidate& o) {
      return (o.p - c.p).norm() < config_.merge_distance_m;
    });
    if (!duplicate) refined.push_back(std::move(c));
  }
  RFGRASP_CHECK(!refined.empty(), "the grid always has a maximum");
  std::sort(refined.begin(), refined.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  const Candidate& best = refined.front();

  // Covariance: inverse Fisher information at the best candidate (offsets marginalised),
  // with a weak prior the size of the search volume so unobservable directions stay bounded.
  const double sigma2 = problem.readVariance(best.p, best.offsets);
  est.phase_rms_rad = std::sqrt(sigma2);
  Eigen::MatrixXd info = problem.information(best.p, sigma2);
  const Vec3 extent = box.max - box.min;
  for (int i = 0; i < 3; ++i) info(i, i) += 12.0 / (extent[i] * extent[i]);
  for (int i = 3; i < info.rows(); ++i) info(i, i) += 1e-6;
  const Eigen::MatrixXd cov_full = info.ldlt().solve(Eigen::MatrixXd::Identity(info.rows(),
                                                                               info.cols()));
  Mat3 Sigma = cov_full.topLeftCorner<3, 3>();
  Sigma = 0.5 * (Sigma + Sigma.transpose()).eval();

  // Competing maxima: weights from the likelihood ratio exp(kappa * (score_j - score_best)).
  const double kappa = 1.0 / sigma2;
  double total = 0.0;
  std::vector<double> w(refined.size());
  for (std::size_t j = 0; j < refined.size(); ++j) {
    w[j] = std::exp(std::max(-700.0, kappa * (refined[j].score - best.score)));
    total += w[j];
  }
  for (std::size_t j = 1; j < refined.size(); ++j) {
    const Vec3 dp = refined[j].p - best.p;
    Sigma += (w[j] / total) * dp * dp.transpose();
  }
  est.ambiguity = 1.0 - w[0] / total;
  Sigma += Mat3::Identity() * config_.covariance_floor_m * config_.covariance_floor_m;
  est.p_W = best.p;
  est.Sigma_p = Sigma;
  return est;
}

std::vector<TagEstimate> Localizer::localizeAll(std::span<const hw::TagRead> reads) const {
  std::vector<hw::Epc> order;
  std::map<hw::Epc, std::vector<hw::TagRead>> by_tag;
  for (const auto& r : reads) {
    auto& v = by_tag[r.epc];
    if (v.empty()) order.push_back(r.epc);
    v.push_back(r);
  }
  std::vector<TagEstimate> out;
  for (const auto& epc : order) {
    if (auto e = localize(by_tag[epc])) out.push_back(*e);
  }
  return out;
}

}  // namespace rfgrasp::rf
