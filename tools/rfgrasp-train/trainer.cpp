#include "tools/rfgrasp-train/trainer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/vision/attention.hpp"
#include "core/vision/projection.hpp"
#include "sim/scene/generator.hpp"

namespace rfgrasp::train {

using geometry::Vec3;

double replayThreshold(int iteration) { return 0.05 + std::min(0.05 * iteration, 4.0); }

struct Trainer::Experience {
  vision::Heightmaps crop;
  std::vector<std::uint8_t> mask;
  dqn::Focus focus;
  dqn::Action action;
  double reward = 0.0;
  double label = 0.0;
  double surprise = 0.0;
};

struct Trainer::Current {
  std::unique_ptr<SimGraspCell> cell;
  vision::Heightmaps maps;  ///< the whole view (the arm check looks beyond the crop)
  dqn::PreparedState state;
  dqn::Focus focus;
  dqn::QMaps q;
  int attempts = 0;
};

Expected<std::unique_ptr<Trainer>> Trainer::create(const TrainerConfig& config,
                                                   std::shared_ptr<const robot::RobotModel> robot) {
  std::unique_ptr<Trainer> t(new Trainer());
  t->config_ = config;
  t->robot_ = std::move(robot);
  t->rng_.seed(config.seed);
  auto net = config.init_weights.empty() ? dqn::QNetwork::create(config.seed, config.sgd)
                                         : dqn::QNetwork::load(config.init_weights, config.sgd);
  if (!net) return std::unexpected(net.error());
  t->net_ = std::move(*net);
  return t;
}

Trainer::~Trainer() = default;

Expected<void> Trainer::newEpisode() {
  for (int tries = 0; tries < 50; ++tries) {
    const std::uint64_t scene_seed =
        std::uniform_int_distribution<std::uint64_t>(0, config_.max_scene_seed - 1)(rng_);
    Expected<sim::Scene> scene = fail(ErrorCode::kInternal, "no scene");
    if (config_.scene_factory) {
      scene = config_.scene_factory(scene_seed);
    } else {
      sim::GeneratorOptions g;
      g.kind = sim::ScenarioKind::kOcclusion;
      const bool easy = iteration_ < config_.curriculum_iterations;
      g.num_occluders = easy ? 0
                             : std::uniform_int_distribution<int>(config_.min_occluders,
                                                                  config_.max_occluders)(rng_);
      g.num_objects =
          easy ? std::uniform_int_distribution<int>(config_.easy_min_objects,
                                                    config_.easy_max_objects)(rng_)
               : std::uniform_int_distribution<int>(config_.min_objects, config_.max_objects)(rng_);
      g.occlusion = sim::TargetOcclusion::kPartial;
      g.seed = scene_seed;
      scene = sim::generateScenario(g);
    }
    if (!scene) continue;
    auto cell = SimGraspCell::create(std::move(*scene), robot_, config_.cell, scene_seed);
    if (!cell) continue;
    current_ = std::make_unique<Current>();
    current_->cell = std::move(*cell);
    ++episode_;
    return observeCurrent();
  }
  return fail(ErrorCode::kInternal, "no training scene could be generated in 50 tries");
}

Expected<dqn::PreparedState> Trainer::prepare(const vision::Heightmaps& maps,
                                              const dqn::Focus& focus) const {
  return dqn::prepareState(maps, focus, config_.policy);
}

Expected<void> Trainer::observeCurrent() {
  Current& c = *current_;
  const auto p = c.cell->targetPosition();
  if (!p) return fail(ErrorCode::kInternal, "observing a scene without its target");
  std::normal_distribution<double> noise(0.0, config_.rf_sigma_m);
  const Vec3 p_rf = *p + Vec3(noise(rng_), noise(rng_), 0.0);
  auto maps = c.cell->observe(p_rf);
  if (!maps) return std::unexpected(maps.error());
  plugin::GraspRequest req;
  req.maps = &*maps;
  req.tag.seen = true;
  req.tag.p_W = p_rf;
  req.tag.Sigma_p = geometry::Mat3::Identity() * config_.rf_sigma_m * config_.rf_sigma_m;
  if (const sim::Object* t = c.cell->scene().findObject(c.cell->scene().targets.front())) {
    req.target_color = Vec3(t->color.r, t->color.g, t->color.b);
  }
  auto focus = dqn::focusFor(config_.attention, req, config_.policy);
  if (!focus) return std::unexpected(focus.error());
  auto state = prepare(*maps, *focus);
  if (!state) return std::unexpected(state.error());
  auto q = net_->predict(state->input);
  if (!q) return std::unexpected(q.error());
  c.focus = *focus;
  c.maps = std::move(*maps);
  c.state = std::move(*state);
  c.q = std::move(*q);
  return {};
}

dqn::QInput Trainer::inputOf(const Experience& e) const {
  const std::size_t n = e.mask.size();
  std::vector<float> kernel = e.focus.attend
                                  ? vision::gaussianKernel(e.crop, e.focus.center_W, e.focus.Sigma,
                                                           config_.policy.sigma_floor_m)
                                  : std::vector<float>(n, 1.0f);
  return dqn::makeInput(e.crop, kernel, e.mask, config_.policy.mask_inputs && e.focus.attend);
}

std::optional<std::size_t> Trainer::pickReplay(std::size_t exclude) {
  const double rho = replayThreshold(iteration_);
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < replay_.size(); ++i) {
    if (i != exclude && replay_[i].reward >= rho) cand.push_back(i);
  }
  if (cand.empty()) {
    for (std::size_t i = 0; i < replay_.size(); ++i) {
      if (i != exclude) cand.push_back(i);
    }
  }
  if (cand.empty()) return std::nullopt;
  std::stable_sort(cand.begin(), cand.end(), [&](std::size_t a, std::size_t b) {
    return replay_[a].surprise > replay_[b].surprise;
  });
  const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  const auto k = static_cast<std::size_t>(std::pow(u, config_.replay_power) * cand.size());
  return cand[std::min(k, cand.size() - 1)];
}

Expected<CurveRow> Trainer::step() {
  const auto t0 = std::chrono::steady_clock::now();
  if (!current_) {
    if (auto ok = newEpisode(); !ok) return std::unexpected(ok.error());
  }
  Current& c = *current_;
  CurveRow row;
  row.iteration = iteration_ + 1;
  row.episode = episode_;
  row.epsilon = std::max(config_.epsilon_end,
                         config_.epsilon_start * std::pow(config_.epsilon_decay, iteration_));

  std::optional<dqn::ArmClearance> arm;
  if (config_.policy.arm_check && robot_) arm.emplace(*robot_, c.maps, config_.policy.arm);
  dqn::Action action = dqn::chooseAction(c.q, c.state, config_.policy, arm ? &*arm : nullptr);
  // Nothing clears: the best grasp all the same, so that the episode goes on and its failure
  // is learnt (the plugin refuses instead).
  if (!std::isfinite(action.q)) action = dqn::bestAction(c.q, c.state);
  if (!std::isfinite(action.q)) action = dqn::bestAction(c.q, c.state.mask);
  if (std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < row.epsilon) {
    // A random grasp on top of an object inside the mask, among those the gripper clears
    // when there are any.
    const int n = static_cast<int>(c.state.mask.size());
    std::vector<int> clear_on_object, on_object, any;  // rotation * n + pixel
    for (int rot = 0; rot < dqn::kRotations; ++rot) {
      for (int i = 0; i < n; ++i) {
        if (!c.state.mask[i]) continue;
        const int a = rot * n + i;
        any.push_back(a);
        if (c.state.crop.height_m[i] <= 0.01f) continue;
        on_object.push_back(a);
        if (!c.state.clear.empty() && c.state.clear[a]) clear_on_object.push_back(a);
      }
    }
    const auto& pool =
        !clear_on_object.empty() ? clear_on_object : (on_object.empty() ? any : on_object);
    if (!pool.empty()) {
      const int a = pool[std::uniform_int_distribution<std::size_t>(0, pool.size() - 1)(rng_)];
      action.rotation = a / n;
      action.row = (a % n) / c.state.crop.width_px;
      action.col = (a % n) % c.state.crop.width_px;
      action.q = c.q.at(action.rotation, action.row, action.col);
    }
  }
  row.q = action.q;
  const plugin::GraspDecision decision = dqn::toDecision(c.state, action, config_.policy);
  auto outcome = c.cell->execute(decision);
  if (!outcome) return std::unexpected(outcome.error());
  ++c.attempts;
  row.reward = outcome->reward;
  row.target = outcome->target;
  row.any_grasp = outcome->held.has_value();

  Experience e;
  e.crop = c.state.crop;
  e.mask = c.state.mask;
  e.focus = c.focus;
  e.action = action;
  e.reward = outcome->reward;
  const bool terminal = outcome->target || c.cell->ended();
  double label = outcome->reward;
  const dqn::QInput executed_input = c.state.input;  // before the next observation replaces it
  if (!terminal) {
    if (auto ok = observeCurrent(); !ok) return std::unexpected(ok.error());
    label += config_.discount * dqn::maxQ(c.q, c.state);
  }
  e.label = label;

  // One step on the executed sample and replay_batch replayed ones (paper: one replay per
  // grasp; more per step make each simulated grasp count for more).
  replay_.push_back(std::move(e));
  const std::size_t executed = replay_.size() - 1;
  std::vector<std::size_t> picked{executed};
  for (int k = 0; k < config_.replay_batch; ++k) {
    if (auto idx = pickReplay(executed)) {
      if (std::find(picked.begin(), picked.end(), *idx) == picked.end()) picked.push_back(*idx);
    }
  }
  std::vector<dqn::QInput> inputs;
  inputs.reserve(picked.size());
  inputs.push_back(executed_input);
  for (std::size_t k = 1; k < picked.size(); ++k) inputs.push_back(inputOf(replay_[picked[k]]));
  std::vector<dqn::TrainSample> samples;
  for (std::size_t k = 0; k < picked.size(); ++k) {
    const Experience& x = replay_[picked[k]];
    samples.push_back({&inputs[k], x.action.rotation, x.action.row, x.action.col, x.label});
  }
  std::vector<double> q_before;
  auto loss = net_->trainStep(samples, &q_before);
  if (!loss) return std::unexpected(loss.error());
  for (std::size_t k = 0; k < picked.size(); ++k) {
    Experience& x = replay_[picked[k]];
    x.surprise = std::abs(q_before[k] - x.label);
  }
  const auto huber = [](double d) {
    d = std::abs(d);
    return d < 1.0 ? 0.5 * d * d : d - 0.5;
  };
  row.loss = huber(q_before.front() - label);
  if (picked.size() > 1) {
    double rl = 0.0;
    for (std::size_t k = 1; k < picked.size(); ++k) {
      rl += huber(q_before[k] - replay_[picked[k]].label);
    }
    row.replay_loss = rl / static_cast<double>(picked.size() - 1);
  }

  if (terminal || current_->attempts >= config_.max_attempts) current_.reset();

  recent_any_.push_back(row.any_grasp ? 1 : 0);
  recent_target_.push_back(row.target ? 1 : 0);
  while (static_cast<int>(recent_any_.size()) > config_.success_window) recent_any_.pop_front();
  while (static_cast<int>(recent_target_.size()) > config_.success_window) {
    recent_target_.pop_front();
  }
  row.success_rate = std::accumulate(recent_any_.begin(), recent_any_.end(), 0.0) /
                     static_cast<double>(recent_any_.size());
  row.target_rate = std::accumulate(recent_target_.begin(), recent_target_.end(), 0.0) /
                    static_cast<double>(recent_target_.size());
  ++iteration_;
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  curve_.push_back(row);
  if (!config_.checkpoint_dir.empty() && config_.checkpoint_every > 0 &&
      iteration_ % config_.checkpoint_every == 0) {
    if (auto ok = saveCheckpoint(); !ok) return std::unexpected(ok.error());
  }
  return row;
}

Expected<void> Trainer::run(const std::function<void(const CurveRow&)>& progress) {
  while (iteration_ < config_.iterations) {
    auto row = step();
    if (!row) return std::unexpected(row.error());
    if (progress) progress(*row);
  }
  if (!config_.checkpoint_dir.empty()) return saveCheckpoint();
  return {};
}

Expected<double> Trainer::replayLoss() const {
  if (replay_.empty()) return fail(ErrorCode::kFailedPrecondition, "no experiences yet");
  std::vector<dqn::QInput> inputs;
  inputs.reserve(replay_.size());
  std::vector<dqn::TrainSample> samples;
  for (const Experience& e : replay_) inputs.push_back(inputOf(e));
  for (std::size_t i = 0; i < replay_.size(); ++i) {
    const auto& e = replay_[i];
    samples.push_back({&inputs[i], e.action.rotation, e.action.row, e.action.col, e.label});
  }
  return net_->evaluateLoss(samples);
}

Expected<void> Trainer::replayOnly(int steps) {
  for (int s = 0; s < steps; ++s) {
    auto idx = pickReplay(replay_.size());
    if (!idx) return fail(ErrorCode::kFailedPrecondition, "no experiences to replay");
    Experience& r = replay_[*idx];
    const dqn::QInput in = inputOf(r);
    std::vector<double> qr;
    auto rl = net_->trainStep({{&in, r.action.rotation, r.action.row, r.action.col, r.label}}, &qr);
    if (!rl) return std::unexpected(rl.error());
    r.surprise = std::abs(qr.front() - r.label);
  }
  return {};
}

// ---- checkpoints -------------------------------------------------------------------------

namespace {

constexpr std::uint32_t kStateMagic = 0x52464754;  // "RFGT"
constexpr std::uint32_t kStateVersion = 1;

template <typename T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
bool get(std::istream& i, T& v) {
  return static_cast<bool>(i.read(reinterpret_cast<char*>(&v), sizeof(T)));
}
template <typename T>
void putVec(std::ostream& o, const std::vector<T>& v) {
  put<std::uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()),
          static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <typename T>
bool getVec(std::istream& i, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (!get(i, n) || n > (1ull << 32)) return false;
  v.resize(n);
  return static_cast<bool>(
      i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))));
}
void putVec3(std::ostream& o, const Vec3& v) {
  for (int k = 0; k < 3; ++k) put(o, v[k]);
}
bool getVec3(std::istream& i, Vec3& v) {
  for (int k = 0; k < 3; ++k) {
    if (!get(i, v[k])) return false;
  }
  return true;
}

}  // namespace

Expected<void> Trainer::saveCheckpoint() const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(config_.checkpoint_dir, ec);
  const fs::path dir(config_.checkpoint_dir);
  if (auto ok = net_->save((dir / "network.pt.tmp").string()); !ok) return ok;
  if (auto ok = net_->saveOptimizer((dir / "optimizer.pt.tmp").string()); !ok) return ok;
  {
    std::ofstream o(dir / "state.bin.tmp", std::ios::binary);
    put(o, kStateMagic);
    put(o, kStateVersion);
    put<std::int32_t>(o, iteration_);
    put<std::int32_t>(o, episode_);
    std::ostringstream rs;
    rs << rng_;
    const std::string rng_text = rs.str();
    putVec(o, std::vector<char>(rng_text.begin(), rng_text.end()));
    putVec(o, curve_);
    putVec(o, std::vector<int>(recent_any_.begin(), recent_any_.end()));
    putVec(o, std::vector<int>(recent_target_.begin(), recent_target_.end()));
    put<std::uint64_t>(o, replay_.size());
    for (const Experience& e : replay_) {
      putVec3(o, e.crop.origin_W);
      put(o, e.crop.resolution_m);
      put(o, e.crop.width_px);
      put(o, e.crop.height_px);
      putVec(o, e.crop.height_m);
      putVec(o, e.crop.rgb);
      putVec(o, e.crop.known);
      putVec(o, e.mask);
      putVec3(o, e.focus.center_W);
      for (int k = 0; k < 9; ++k) put(o, e.focus.Sigma.data()[k]);
      put(o, e.focus.attend);
      put(o, e.action);
      put(o, e.reward);
      put(o, e.label);
      put(o, e.surprise);
    }
    if (!o)
      return fail(ErrorCode::kIo, fmt::format("writing {}", (dir / "state.bin.tmp").string()));
  }
  for (const char* f : {"network.pt", "optimizer.pt", "state.bin"}) {
    fs::rename(dir / (std::string(f) + ".tmp"), dir / f, ec);
    if (ec)
      return fail(ErrorCode::kIo, fmt::format("renaming checkpoint file {}: {}", f, ec.message()));
  }
  return {};
}

Expected<bool> Trainer::resume() {
  namespace fs = std::filesystem;
  if (config_.checkpoint_dir.empty()) return false;
  const fs::path dir(config_.checkpoint_dir);
  std::error_code ec;
  if (!fs::exists(dir / "state.bin", ec)) return false;
  auto net = dqn::QNetwork::load((dir / "network.pt").string(), config_.sgd);
  if (!net) return std::unexpected(net.error().withContext("resuming"));
  net_ = std::move(*net);
  if (auto ok = net_->loadOptimizer((dir / "optimizer.pt").string()); !ok) {
    return std::unexpected(ok.error().withContext("resuming"));
  }
  std::ifstream i(dir / "state.bin", std::ios::binary);
  std::uint32_t magic = 0, version = 0;
  std::int32_t it = 0, ep = 0;
  std::vector<char> rng_text;
  std::vector<int> any, tgt;
  std::uint64_t n = 0;
  const auto bad = [&] {
    return fail(ErrorCode::kParse, fmt::format("{} is not a checkpoint of this trainer version",
                                               (dir / "state.bin").string()));
  };
  if (!get(i, magic) || !get(i, version) || magic != kStateMagic || version != kStateVersion ||
      !get(i, it) || !get(i, ep) || !getVec(i, rng_text) || !getVec(i, curve_) || !getVec(i, any) ||
      !getVec(i, tgt) || !get(i, n)) {
    return bad();
  }
  replay_.clear();
  for (std::uint64_t k = 0; k < n; ++k) {
    Experience e;
    bool ok = getVec3(i, e.crop.origin_W) && get(i, e.crop.resolution_m) &&
              get(i, e.crop.width_px) && get(i, e.crop.height_px) && getVec(i, e.crop.height_m) &&
              getVec(i, e.crop.rgb) && getVec(i, e.crop.known) && getVec(i, e.mask) &&
              getVec3(i, e.focus.center_W);
    for (int j = 0; ok && j < 9; ++j) ok = get(i, e.focus.Sigma.data()[j]);
    ok = ok && get(i, e.focus.attend) && get(i, e.action) && get(i, e.reward) && get(i, e.label) &&
         get(i, e.surprise);
    if (!ok) return bad();
    replay_.push_back(std::move(e));
  }
  std::istringstream rs(std::string(rng_text.begin(), rng_text.end()));
  rs >> rng_;
  iteration_ = it;
  episode_ = ep;
  recent_any_.assign(any.begin(), any.end());
  recent_target_.assign(tgt.begin(), tgt.end());
  current_.reset();  // the interrupted scene is not restored: a new one starts
  return true;
}

Expected<void> writeCurveCsv(const std::vector<CurveRow>& curve, const std::string& path) {
  std::ofstream o(path);
  if (!o) return fail(ErrorCode::kIo, fmt::format("cannot write {}", path));
  o << "iteration,episode,loss,replay_loss,reward,target,any_grasp,success_rate,target_rate,"
       "epsilon,q,seconds\n";
  for (const CurveRow& r : curve) {
    o << fmt::format("{},{},{:.6f},{:.6f},{:.4f},{},{},{:.4f},{:.4f},{:.4f},{:.5f},{:.3f}\n",
                     r.iteration, r.episode, r.loss, r.replay_loss, r.reward, r.target ? 1 : 0,
                     r.any_grasp ? 1 : 0, r.success_rate, r.target_rate, r.epsilon, r.q, r.seconds);
  }
  if (!o) return fail(ErrorCode::kIo, fmt::format("writing {}", path));
  return {};
}

}  // namespace rfgrasp::train
