#include "tools/rfgrasp-bench/ablation.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "plugins/dqn_core/q_network.hpp"

namespace rfgrasp::bench {

namespace {
// The untrained network's initialisation seed (any fixed one: the run is reproducible).
constexpr std::uint64_t kUntrainedSeed = 1;
}  // namespace

const std::vector<std::string>& ablationNames() {
  static const std::vector<std::string> names{"none", "untrained", "fixed_view", "no_attention"};
  return names;
}

Expected<std::string> withParam(const std::string& yaml, const std::string& key,
                                const std::string& value_yaml) {
  try {
    YAML::Node params = yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(yaml);
    if (params.IsNull()) params = YAML::Node(YAML::NodeType::Map);
    if (!params.IsMap()) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("plugin params are not a mapping: {}", yaml));
    }
    params[key] = YAML::Load(value_yaml);
    YAML::Emitter out;
    out << YAML::Flow << params;
    return std::string(out.c_str());
  } catch (const YAML::Exception& e) {
    return fail(ErrorCode::kParse, fmt::format("plugin params: {}", e.what()));
  }
}

Expected<void> applyAblation(const std::string& name, config::CellConfig& cfg,
                             const std::string& work_dir) {
  std::string& policy = cfg.plugins.grasp_policy.params_yaml;
  const auto set = [&](const std::string& key, const std::string& value) -> Expected<void> {
    auto p = withParam(policy, key, value);
    if (!p) return std::unexpected(p.error());
    policy = *p;
    return {};
  };
  if (name == "none") return {};
  if (name == "untrained") {
    auto net = dqn::QNetwork::create(kUntrainedSeed);
    if (!net) return std::unexpected(net.error().withContext("the untrained network"));
    std::error_code ec;
    std::filesystem::create_directories(work_dir, ec);
    const std::string path =
        std::filesystem::absolute(std::filesystem::path(work_dir) / "untrained.pt").string();
    if (auto ok = net->save(path); !ok) return std::unexpected(ok.error());
    return set("weights", "'" + path + "'");
  }
  if (name == "fixed_view") {
    // The engine's grasp view above the fix is the one view: exploration takes no step.
    cfg.engine.max_servo_steps = 0;
    return {};
  }
  if (name == "no_attention") {
    // The crop stays centred on the fix; no mask or kernel in it (dqn_core's `attention`).
    return set("attention", "false");
  }
  std::string known;
  for (const auto& n : ablationNames()) known += (known.empty() ? "" : ", ") + n;
  return fail(ErrorCode::kInvalidArgument,
              fmt::format("--ablation must be one of {}, got '{}'", known, name));
}

}  // namespace rfgrasp::bench
