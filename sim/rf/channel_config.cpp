#include "sim/rf/channel_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace rfgrasp::sim {

using geometry::Vec3;

const MaterialRf& RfChannelConfig::material(Material m) const {
  switch (m) {
    case Material::kCardboard:
      return cardboard;
    case Material::kCloth:
      return cloth;
    case Material::kPlastic:
      return plastic;
    case Material::kMetal:
      return metal;
    case Material::kPaper:
      return paper;
  }
  return metal;
}

geometry::Pose aimAt(const Vec3& position_W, const Vec3& target_W) {
  const Vec3 z = (target_W - position_W).normalized();
  const Vec3 helper = std::abs(z.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 x = helper.cross(z).normalized();
  const Vec3 y = z.cross(x);
  geometry::Pose T = geometry::Pose::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position_W;
  return T;
}

std::vector<SimAntenna> defaultAntennas() {
  const Vec3 aim(0.65, 0.0, 0.05);
  return {{1, aimAt({0.15, -0.70, -0.16}, aim), 0.7},
          {2, aimAt({0.15, 0.70, 0.25}, aim), 2.3},
          {3, aimAt({1.15, -0.70, 0.25}, aim), 4.1},
          {4, aimAt({1.15, 0.70, -0.16}, aim), 5.6}};
}

std::vector<Reflector> defaultReflectors() {
  Reflector table;
  table.name = "table";
  table.point_W = Vec3::Zero();
  table.normal_W = Vec3::UnitZ();
  table.bounds_W = {{0.25, -0.6, -0.001}, {1.05, 0.6, 0.001}};
  table.coefficient = 0.3;
  return {table};
}

RfChannelConfig RfChannelConfig::defaults() {
  RfChannelConfig c;
  c.antennas = defaultAntennas();
  c.reflectors = defaultReflectors();
  return c;
}

Expected<void> validate(const RfChannelConfig& c) {
  auto bad = [](std::string_view key, std::string_view what) {
    return fail(ErrorCode::kInvalidArgument, fmt::format("key '{}': {}", key, what));
  };
  if (c.antennas.empty()) return bad("antennas", "at least one antenna is needed");
  for (std::size_t i = 0; i < c.antennas.size(); ++i) {
    if (c.antennas[i].port < 1) return bad("antennas", "ports are 1-based integers");
    for (std::size_t j = i + 1; j < c.antennas.size(); ++j) {
      if (c.antennas[i].port == c.antennas[j].port) {
        return bad("antennas", fmt::format("port {} is used twice", c.antennas[i].port));
      }
    }
    if (!c.antennas[i].T_W_A.matrix().allFinite() ||
        !std::isfinite(c.antennas[i].phase_offset_rad)) {
      return bad("antennas", "poses and phase offsets must be finite");
    }
  }
  if (!(c.first_channel_hz > 0.0)) return bad("channels.first_hz", "must be > 0");
  if (!(c.channel_spacing_hz > 0.0)) return bad("channels.spacing_hz", "must be > 0");
  if (c.channel_count < 1) return bad("channels.count", "must be >= 1");
  if (!(c.channel_dwell_s > 0.0)) return bad("channels.dwell_s", "must be > 0");
  if (!(c.antenna_dwell_s > 0.0)) return bad("antenna_dwell_s", "must be > 0");
  if (!(c.read_rate_hz > 0.0) || c.read_rate_hz > 5000.0) {
    return bad("read_rate_hz", "must be in (0, 5000] reads per second");
  }
  if (!(c.phase_noise_rad >= 0.0)) return bad("phase_noise_rad", "must be >= 0");
  if (!(c.rssi_noise_db >= 0.0)) return bad("rssi_noise_db", "must be >= 0");
  if (!(c.antenna_pattern_exponent >= 0.0)) return bad("antenna_pattern_exponent", "must be >= 0");
  for (double v : {c.tx_power_dbm, c.antenna_gain_dbi, c.front_to_back_db, c.polarization_loss_db,
                   c.tag_gain_dbi, c.tag_null_depth_db, c.tag_sensitivity_dbm,
                   c.backscatter_loss_db, c.reader_sensitivity_dbm, c.noise_floor_dbm}) {
    if (!std::isfinite(v)) return bad("link budget", "all dB/dBm values must be finite");
  }
  for (const auto& r : c.reflectors) {
    if (!(r.coefficient >= 0.0 && r.coefficient <= 1.0)) {
      return bad("reflectors", fmt::format("'{}': coefficient must be in [0, 1]", r.name));
    }
    if (!(r.normal_W.norm() > 1e-9) || !r.point_W.allFinite()) {
      return bad("reflectors",
                 fmt::format("'{}': needs a finite point and non-zero normal", r.name));
    }
  }
  for (auto m : {Material::kCardboard, Material::kCloth, Material::kPlastic, Material::kMetal,
                 Material::kPaper}) {
    const auto& p = c.material(m);
    if (!(p.attenuation_db >= 0.0) || !(p.excess_path_m >= 0.0)) {
      return bad(fmt::format("materials.{}", toString(m)),
                 "attenuation_db and excess_path_m must be >= 0");
    }
  }
  return {};
}

namespace {

// Reading typed values out of YAML, with errors that name the key path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[nodiscard]] Error error(const std::string& key, const std::string& what) const {
    return Error{ErrorCode::kParse, fmt::format("{}: key '{}': {}", source_, key, what)};
  }

  Expected<double> number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return std::unexpected(error(key, "expected a number"));
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) return std::unexpected(error(key, "expected a finite number"));
      return v;
    } catch (const YAML::Exception&) {
      return std::unexpected(error(key, fmt::format("expected a number, got '{}'", n.Scalar())));
    }
  }

  Expected<int> integer(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) return std::unexpected(error(key, "expected an integer"));
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      return std::unexpected(error(key, fmt::format("expected an integer, got '{}'", n.Scalar())));
    }
  }

  Expected<Vec3> vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) {
      return std::unexpected(error(key, "expected a list of 3 numbers [x, y, z]"));
    }
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) {
      auto x = number(n[i], fmt::format("{}[{}]", key, i));
      if (!x) return std::unexpected(x.error());
      v[static_cast<int>(i)] = *x;
    }
    return v;
  }

  // Visits every key of a map, failing on keys without a handler.
  using Handler = std::function<Expected<void>(const YAML::Node&, const std::string&)>;
  Expected<void> map(const YAML::Node& n, const std::string& prefix,
                     const std::map<std::string, Handler>& handlers) const {
    if (!n.IsMap())
      return std::unexpected(error(prefix.empty() ? "<root>" : prefix, "expected a map"));
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string path = prefix.empty() ? key : prefix + "." + key;
      const auto it = handlers.find(key);
      if (it == handlers.end()) {
        std::string known;
        for (const auto& [k, h] : handlers) known += (known.empty() ? "" : ", ") + k;
        return std::unexpected(error(path, fmt::format("unknown key; expected one of: {}", known)));
      }
      if (auto ok = it->second(kv.second, path); !ok) return ok;
    }
    return {};
  }

  Handler numberInto(double& out) const {
    return [this, &out](const YAML::Node& n, const std::string& key) -> Expected<void> {
      auto v = number(n, key);
      if (!v) return std::unexpected(v.error());
      out = *v;
      return {};
    };
  }
  Handler intInto(int& out) const {
    return [this, &out](const YAML::Node& n, const std::string& key) -> Expected<void> {
      auto v = integer(n, key);
      if (!v) return std::unexpected(v.error());
      out = *v;
      return {};
    };
  }
  Handler vecInto(Vec3& out) const {
    return [this, &out](const YAML::Node& n, const std::string& key) -> Expected<void> {
      auto v = vec3(n, key);
      if (!v) return std::unexpected(v.error());
      out = *v;
      return {};
    };
  }

 private:
  std::string source_;
};

}  // namespace

Expected<RfChannelConfig> parseRfChannelConfig(std::string_view yaml_text,
                                               std::string_view source_view) {
  const std::string source(source_view);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    return fail(ErrorCode::kParse, fmt::format("{}: not valid YAML: {}", source, e.what()));
  }
  RfChannelConfig c = RfChannelConfig::defaults();
  if (root.IsNull()) return c;  // an empty file keeps every default
  Reader rd(source);

  auto antennas = [&](const YAML::Node& n, const std::string& key) -> Expected<void> {
    if (!n.IsSequence() || n.size() == 0) {
      return std::unexpected(rd.error(key, "expected a non-empty list of antennas"));
    }
    c.antennas.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = fmt::format("{}[{}]", key, i);
      SimAntenna a;
      a.port = static_cast<int>(i) + 1;
      Vec3 position = Vec3::Constant(std::nan(""));
      Vec3 aim = Vec3::Constant(std::nan(""));
      Vec3 rpy = Vec3::Constant(std::nan(""));
      if (auto ok = rd.map(n[i], k,
                           {{"port", rd.intInto(a.port)},
                            {"position", rd.vecInto(position)},
                            {"aim_at", rd.vecInto(aim)},
                            {"rpy", rd.vecInto(rpy)},
                            {"phase_offset_rad", rd.numberInto(a.phase_offset_rad)}});
          !ok) {
        return ok;
      }
      if (!position.allFinite()) {
        return std::unexpected(rd.error(k + ".position", "is required ([x, y, z] in metres)"));
      }
      if (aim.allFinite() == rpy.allFinite()) {
        return std::unexpected(rd.error(k,
                                        "give exactly one of aim_at [x, y, z] and rpy "
                                        "[roll, pitch, yaw]"));
      }
      if (aim.allFinite() && (aim - position).norm() < 1e-6) {
        return std::unexpected(rd.error(k + ".aim_at", "must differ from position"));
      }
      a.T_W_A = aim.allFinite() ? aimAt(position, aim) : geometry::poseFromXyzRpy(position, rpy);
      c.antennas.push_back(a);
    }
    return {};
  };
  auto reflectors = [&](const YAML::Node& n, const std::string& key) -> Expected<void> {
    if (!n.IsSequence()) return std::unexpected(rd.error(key, "expected a list (may be empty)"));
    c.reflectors.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = fmt::format("{}[{}]", key, i);
      Reflector r;
      r.name = fmt::format("reflector{}", i);
      Vec3 bmin = Vec3::Zero(), bmax = Vec3::Zero();
      bool has_bounds = false;
      auto name = [&](const YAML::Node& v, const std::string& kk) -> Expected<void> {
        if (!v.IsScalar()) return std::unexpected(rd.error(kk, "expected a string"));
        r.name = v.as<std::string>();
        return {};
      };
      auto bounds_min = [&](const YAML::Node& v, const std::string& kk) -> Expected<void> {
        has_bounds = true;
        return rd.vecInto(bmin)(v, kk);
      };
      auto bounds_max = [&](const YAML::Node& v, const std::string& kk) -> Expected<void> {
        has_bounds = true;
        return rd.vecInto(bmax)(v, kk);
      };
      if (auto ok = rd.map(n[i], k,
                           {{"name", name},
                            {"point", rd.vecInto(r.point_W)},
                            {"normal", rd.vecInto(r.normal_W)},
                            {"bounds_min", bounds_min},
                            {"bounds_max", bounds_max},
                            {"coefficient", rd.numberInto(r.coefficient)}});
          !ok) {
        return ok;
      }
      if (r.normal_W.norm() < 1e-9) {
        return std::unexpected(rd.error(k + ".normal", "must be a non-zero vector"));
      }
      r.normal_W.normalize();
      if (has_bounds) {
        r.bounds_W = {bmin, bmax};
        // A flat surface's bounds are flat along its normal; pad such axes by a millimetre.
        for (int ax = 0; ax < 3; ++ax) {
          if (r.bounds_W.min[ax] == r.bounds_W.max[ax]) {
            r.bounds_W.min[ax] -= 0.001;
            r.bounds_W.max[ax] += 0.001;
          }
        }
        if (!r.bounds_W.valid()) {
          return std::unexpected(rd.error(k, "bounds_min must be <= bounds_max on every axis"));
        }
      }
      c.reflectors.push_back(r);
    }
    return {};
  };
  auto material = [&](MaterialRf& m) {
    return [&rd, &m](const YAML::Node& n, const std::string& key) -> Expected<void> {
      return rd.map(n, key,
                    {{"attenuation_db", rd.numberInto(m.attenuation_db)},
                     {"excess_path_m", rd.numberInto(m.excess_path_m)}});
    };
  };
  auto materials = [&](const YAML::Node& n, const std::string& key) -> Expected<void> {
    return rd.map(n, key,
                  {{"cardboard", material(c.cardboard)},
                   {"cloth", material(c.cloth)},
                   {"plastic", material(c.plastic)},
                   {"metal", material(c.metal)}});
  };
  auto channels = [&](const YAML::Node& n, const std::string& key) -> Expected<void> {
    return rd.map(n, key,
                  {{"first_hz", rd.numberInto(c.first_channel_hz)},
                   {"spacing_hz", rd.numberInto(c.channel_spacing_hz)},
                   {"count", rd.intInto(c.channel_count)},
                   {"dwell_s", rd.numberInto(c.channel_dwell_s)}});
  };
  auto seed = [&](const YAML::Node& n, const std::string& key) -> Expected<void> {
    try {
      c.seed = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      return std::unexpected(rd.error(key, "expected a non-negative integer"));
    }
    return {};
  };

  if (auto ok = rd.map(root, "",
                       {{"seed", seed},
                        {"channels", channels},
                        {"antenna_dwell_s", rd.numberInto(c.antenna_dwell_s)},
                        {"read_rate_hz", rd.numberInto(c.read_rate_hz)},
                        {"tx_power_dbm", rd.numberInto(c.tx_power_dbm)},
                        {"antenna_gain_dbi", rd.numberInto(c.antenna_gain_dbi)},
                        {"antenna_pattern_exponent", rd.numberInto(c.antenna_pattern_exponent)},
                        {"front_to_back_db", rd.numberInto(c.front_to_back_db)},
                        {"polarization_loss_db", rd.numberInto(c.polarization_loss_db)},
                        {"tag_gain_dbi", rd.numberInto(c.tag_gain_dbi)},
                        {"tag_null_depth_db", rd.numberInto(c.tag_null_depth_db)},
                        {"tag_sensitivity_dbm", rd.numberInto(c.tag_sensitivity_dbm)},
                        {"backscatter_loss_db", rd.numberInto(c.backscatter_loss_db)},
                        {"reader_sensitivity_dbm", rd.numberInto(c.reader_sensitivity_dbm)},
                        {"noise_floor_dbm", rd.numberInto(c.noise_floor_dbm)},
                        {"phase_noise_rad", rd.numberInto(c.phase_noise_rad)},
                        {"rssi_noise_db", rd.numberInto(c.rssi_noise_db)},
                        {"antennas", antennas},
                        {"reflectors", reflectors},
                        {"materials", materials}});
      !ok) {
    return std::unexpected(ok.error());
  }
  if (auto ok = validate(c); !ok) {
    return std::unexpected(Error{ErrorCode::kParse, source + ": " + ok.error().message});
  }
  return c;
}

Expected<RfChannelConfig> loadRfChannelConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRfChannelConfig(ss.str(), path);
}

}  // namespace rfgrasp::sim
