#include "sim/scene/scenario_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace rfgrasp::sim {
namespace {

std::unexpected<Error> parseError(const std::string& entry, const std::string& what) {
  return fail(ErrorCode::kParse, fmt::format("{}: {}", entry, what));
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Reads one YAML mapping and remembers which keys were used, so that finish() can reject the
// rest. yaml-cpp throws on bad conversions; every conversion here is caught and turned into an
// Error naming the entry.
class MapReader {
 public:
  MapReader(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {}

  Expected<void> requireMap() const {
    if (!node_.IsMap())
      return parseError(path_.empty() ? "<document>" : path_, "expected a mapping");
    return {};
  }
  [[nodiscard]] bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  [[nodiscard]] std::string entry(const std::string& key) const { return join(path_, key); }

  YAML::Node get(const std::string& key) {
    used_.insert(key);
    return node_[key];
  }

  Expected<double> number(const std::string& key, std::optional<double> fallback = std::nullopt) {
    YAML::Node n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      return parseError(entry(key), "missing (a number)");
    }
    return toNumber(n, entry(key));
  }

  Expected<std::string> string(const std::string& key,
                               std::optional<std::string> fallback = std::nullopt) {
    YAML::Node n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      return parseError(entry(key), "missing (a string)");
    }
    if (!n.IsScalar()) return parseError(entry(key), "expected a string");
    return n.Scalar();
  }

  Expected<bool> boolean(const std::string& key, bool fallback) {
    YAML::Node n = get(key);
    if (!n) return fallback;
    bool value = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
      return parseError(entry(key), "expected true or false");
    }
    return value;
  }

  Expected<std::vector<double>> numbers(
      const std::string& key, std::size_t count,
      std::optional<std::vector<double>> fallback = std::nullopt) {
    YAML::Node n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      return parseError(entry(key), fmt::format("missing (a list of {} numbers)", count));
    }
    return toNumbers(n, entry(key), count);
  }

  Expected<Vec3> vec3(const std::string& key, std::optional<Vec3> fallback = std::nullopt) {
    std::optional<std::vector<double>> fb;
    if (fallback) fb = std::vector<double>{fallback->x(), fallback->y(), fallback->z()};
    auto v = numbers(key, 3, fb);
    if (!v) return std::unexpected(v.error());
    return Vec3((*v)[0], (*v)[1], (*v)[2]);
  }

  Expected<void> finish() const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!used_.contains(key)) return parseError(entry(key), "unknown key");
    }
    return {};
  }

  static Expected<double> toNumber(const YAML::Node& n, const std::string& where) {
    double value = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, value) || !std::isfinite(value)) {
      return parseError(where, "expected a finite number");
    }
    return value;
  }

  // `count` 0 accepts any length.
  static Expected<std::vector<double>> toNumbers(const YAML::Node& n, const std::string& where,
                                                 std::size_t count) {
    if (!n.IsSequence() || (count != 0 && n.size() != count)) {
      return parseError(where, count == 0 ? std::string("expected a list of numbers")
                                          : fmt::format("expected a list of {} numbers", count));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      auto v = toNumber(n[i], fmt::format("{}[{}]", where, i));
      if (!v) return std::unexpected(v.error());
      out.push_back(*v);
    }
    return out;
  }

 private:
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

#define RFGRASP_TRY_ASSIGN(lhs, expr)                    \
  do {                                                   \
    auto _value = (expr);                                \
    if (!_value) return std::unexpected(_value.error()); \
    lhs = std::move(*_value);                            \
  } while (false)

#define RFGRASP_TRY(expr)                                  \
  do {                                                     \
    auto _status = (expr);                                 \
    if (!_status) return std::unexpected(_status.error()); \
  } while (false)

Expected<Rgb> readColor(MapReader& r, const std::string& key, const Rgb& fallback) {
  std::vector<double> v;
  RFGRASP_TRY_ASSIGN(v, r.numbers(key, 3, std::vector<double>{fallback.r, fallback.g, fallback.b}));
  return Rgb{v[0], v[1], v[2]};
}

Expected<Pose> readPose(MapReader& parent, const std::string& key) {
  YAML::Node n = parent.get(key);
  if (!n) return parseError(parent.entry(key), "missing (a mapping with xyz and rpy)");
  MapReader r(n, parent.entry(key));
  RFGRASP_TRY(r.requireMap());
  Vec3 xyz, rpy;
  RFGRASP_TRY_ASSIGN(xyz, r.vec3("xyz"));
  RFGRASP_TRY_ASSIGN(rpy, r.vec3("rpy", Vec3::Zero()));
  RFGRASP_TRY(r.finish());
  return geometry::poseFromXyzRpy(xyz, rpy);
}

Expected<Object> readObject(const YAML::Node& n, const std::string& path) {
  MapReader r(n, path);
  RFGRASP_TRY(r.requireMap());
  Object o;
  RFGRASP_TRY_ASSIGN(o.name, r.string("name"));
  std::string shape;
  RFGRASP_TRY_ASSIGN(shape, r.string("shape"));
  if (shape == "box") {
    Box b;
    RFGRASP_TRY_ASSIGN(b.size_m, r.vec3("size"));
    o.shape = b;
  } else if (shape == "cylinder") {
    Cylinder c;
    RFGRASP_TRY_ASSIGN(c.radius_m, r.number("radius"));
    RFGRASP_TRY_ASSIGN(c.height_m, r.number("height"));
    o.shape = c;
  } else if (shape == "sphere") {
    Sphere s;
    RFGRASP_TRY_ASSIGN(s.radius_m, r.number("radius"));
    o.shape = s;
  } else {
    return parseError(r.entry("shape"),
                      fmt::format("'{}' is not one of box, cylinder, sphere", shape));
  }
  RFGRASP_TRY_ASSIGN(o.T_W_O, readPose(r, "pose"));
  RFGRASP_TRY_ASSIGN(o.color, readColor(r, "color", o.color));
  RFGRASP_TRY_ASSIGN(o.mass_kg, r.number("mass", o.mass_kg));
  if (r.has("tag")) {
    MapReader t(r.get("tag"), r.entry("tag"));
    RFGRASP_TRY(t.requireMap());
    RfidTag tag;
    RFGRASP_TRY_ASSIGN(tag.epc_hex, t.string("epc"));
    RFGRASP_TRY_ASSIGN(tag.p_O, t.vec3("offset", Vec3::Zero()));
    RFGRASP_TRY(t.finish());
    o.tag = tag;
  }
  RFGRASP_TRY(r.finish());
  return o;
}

Expected<Material> readMaterial(MapReader& r, Material fallback) {
  std::string name;
  RFGRASP_TRY_ASSIGN(name, r.string("material", toString(fallback)));
  const auto m = materialFromString(name);
  if (!m) {
    return parseError(
        r.entry("material"),
        fmt::format("'{}' is not one of cardboard, metal, plastic, paper, cloth", name));
  }
  return *m;
}

Expected<Occluder> readOccluder(const YAML::Node& n, const std::string& path,
                                std::optional<OccluderKind> default_kind) {
  MapReader r(n, path);
  RFGRASP_TRY(r.requireMap());
  Occluder o;
  RFGRASP_TRY_ASSIGN(o.name, r.string("name"));
  std::string kind;
  std::optional<std::string> fallback_kind;
  if (default_kind) fallback_kind = toString(*default_kind);
  RFGRASP_TRY_ASSIGN(kind, r.string("kind", fallback_kind));
  const auto k = occluderKindFromString(kind);
  if (!k)
    return parseError(r.entry("kind"), fmt::format("'{}' is not one of open_box, wall, bin", kind));
  o.kind = *k;
  RFGRASP_TRY_ASSIGN(o.T_W_O, readPose(r, "pose"));
  RFGRASP_TRY_ASSIGN(o.size_m, r.vec3("size"));
  RFGRASP_TRY_ASSIGN(o.wall_thickness_m, r.number("wall_thickness", o.wall_thickness_m));
  RFGRASP_TRY_ASSIGN(o.material, readMaterial(r, o.material));
  RFGRASP_TRY_ASSIGN(o.color, readColor(r, "color", o.color));
  RFGRASP_TRY_ASSIGN(o.mass_kg, r.number("mass", o.mass_kg));
  RFGRASP_TRY_ASSIGN(o.fixed, r.boolean("fixed", o.fixed));
  RFGRASP_TRY(r.finish());
  return o;
}

Expected<Cover> readCover(const YAML::Node& n, const std::string& path) {
  MapReader r(n, path);
  RFGRASP_TRY(r.requireMap());
  Cover c;
  RFGRASP_TRY_ASSIGN(c.name, r.string("name"));
  std::vector<double> v;
  RFGRASP_TRY_ASSIGN(v, r.numbers("center", 2));
  c.center_x_m = v[0];
  c.center_y_m = v[1];
  RFGRASP_TRY_ASSIGN(c.yaw_rad, r.number("yaw", 0.0));
  RFGRASP_TRY_ASSIGN(v, r.numbers("size", 2));
  c.size_x_m = v[0];
  c.size_y_m = v[1];
  RFGRASP_TRY_ASSIGN(c.thickness_m, r.number("thickness", c.thickness_m));
  RFGRASP_TRY_ASSIGN(c.mass_kg, r.number("mass", c.mass_kg));
  RFGRASP_TRY_ASSIGN(c.material, readMaterial(r, c.material));
  RFGRASP_TRY_ASSIGN(c.color, readColor(r, "color", c.color));
  RFGRASP_TRY_ASSIGN(v, r.numbers("cells", 2, std::vector<double>{8, 8}));
  for (int i = 0; i < 2; ++i) {
    if (v[i] != std::floor(v[i])) return parseError(r.entry("cells"), "expected two whole numbers");
  }
  c.cells_x = static_cast<int>(v[0]);
  c.cells_y = static_cast<int>(v[1]);
  if (r.has("heights")) {
    RFGRASP_TRY_ASSIGN(c.cell_bottom_z_m,
                       MapReader::toNumbers(r.get("heights"), r.entry("heights"), 0));
  }
  RFGRASP_TRY(r.finish());
  return c;
}

template <typename T, typename ReadFn>
Expected<std::vector<T>> readList(MapReader& r, const std::string& key, ReadFn&& read) {
  std::vector<T> out;
  if (!r.has(key)) {
    r.get(key);
    return out;
  }
  YAML::Node n = r.get(key);
  if (n.IsNull()) return out;
  if (!n.IsSequence()) return parseError(r.entry(key), "expected a list");
  for (std::size_t i = 0; i < n.size(); ++i) {
    auto item = read(n[i], fmt::format("{}[{}]", key, i));
    if (!item) return std::unexpected(item.error());
    out.push_back(std::move(*item));
  }
  return out;
}

Expected<Scene> readScene(const YAML::Node& root) {
  MapReader r(root, "");
  RFGRASP_TRY(r.requireMap());
  Scene s;
  RFGRASP_TRY_ASSIGN(s.name, r.string("name"));
  RFGRASP_TRY_ASSIGN(s.description, r.string("description", std::string()));
  if (r.has("seed")) {
    // Seeds are 64-bit; read them exactly rather than through double.
    std::uint64_t exact = 0;
    if (!YAML::convert<std::uint64_t>::decode(r.get("seed"), exact)) {
      return parseError("seed", "expected a non-negative whole number");
    }
    s.seed = exact;
  }
  std::string task;
  RFGRASP_TRY_ASSIGN(task, r.string("task", std::string("retrieve")));
  const auto tk = taskKindFromString(task);
  if (!tk) return parseError("task", fmt::format("'{}' is not one of retrieve, sort", task));
  s.task = *tk;

  std::vector<double> q;
  RFGRASP_TRY_ASSIGN(q, r.numbers("initial_q", kArmDof));
  for (int i = 0; i < kArmDof; ++i) s.initial_q[i] = q[static_cast<std::size_t>(i)];

  if (r.has("table")) {
    MapReader t(r.get("table"), "table");
    RFGRASP_TRY(t.requireMap());
    std::vector<double> range;
    RFGRASP_TRY_ASSIGN(
        range, t.numbers("x_range", 2, std::vector<double>{s.table.x_min_m, s.table.x_max_m}));
    s.table.x_min_m = range[0];
    s.table.x_max_m = range[1];
    RFGRASP_TRY_ASSIGN(
        range, t.numbers("y_range", 2, std::vector<double>{s.table.y_min_m, s.table.y_max_m}));
    s.table.y_min_m = range[0];
    s.table.y_max_m = range[1];
    RFGRASP_TRY_ASSIGN(s.table.thickness_m, t.number("thickness", s.table.thickness_m));
    RFGRASP_TRY_ASSIGN(s.table.floor_z_m, t.number("floor_z", s.table.floor_z_m));
    RFGRASP_TRY_ASSIGN(s.table.color, readColor(t, "color", s.table.color));
    RFGRASP_TRY_ASSIGN(s.table.floor_color, readColor(t, "floor_color", s.table.floor_color));
    RFGRASP_TRY(t.finish());
  }

  RFGRASP_TRY_ASSIGN(s.objects, readList<Object>(r, "objects", readObject));
  RFGRASP_TRY_ASSIGN(s.occluders, readList<Occluder>(r, "occluders",
                                                     [](const YAML::Node& n, const std::string& p) {
                                                       return readOccluder(n, p, std::nullopt);
                                                     }));
  RFGRASP_TRY_ASSIGN(
      s.place_bins,
      readList<Occluder>(r, "place_bins", [](const YAML::Node& n, const std::string& p) {
        return readOccluder(n, p, OccluderKind::kBin);
      }));
  RFGRASP_TRY_ASSIGN(s.covers, readList<Cover>(r, "covers", readCover));

  YAML::Node targets = r.get("targets");
  if (!targets) return parseError("targets", "missing (a list of object names)");
  if (!targets.IsSequence()) return parseError("targets", "expected a list of object names");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!targets[i].IsScalar()) return parseError(fmt::format("targets[{}]", i), "expected a name");
    s.targets.push_back(targets[i].Scalar());
  }
  RFGRASP_TRY(r.finish());
  return s;
}

// --- writing ---------------------------------------------------------------------------------

std::string num(double v) {
  const std::string text = fmt::format("{}", v);
  return text == "-0" ? "0" : text;
}

void emitNumbers(YAML::Emitter& out, std::initializer_list<double> values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) out << num(v);
  out << YAML::EndSeq;
}
void emitVec(YAML::Emitter& out, const Vec3& v) { emitNumbers(out, {v.x(), v.y(), v.z()}); }
void emitColor(YAML::Emitter& out, const Rgb& c) { emitNumbers(out, {c.r, c.g, c.b}); }

// Angles go through rotation matrices on the way in and out, so their last bits are noise:
// 12 significant digits (well below a micro-radian) make the written text a fixed point.
std::string angle(double v) {
  const std::string text = fmt::format("{:.12g}", v);
  return text == "-0" ? "0" : text;
}

void emitPose(YAML::Emitter& out, const Pose& T) {
  const Vec3 rpy = geometry::rpyFromRotation(T.linear());
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "xyz" << YAML::Value;
  emitVec(out, T.translation());
  out << YAML::Key << "rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq << angle(rpy.x())
      << angle(rpy.y()) << angle(rpy.z()) << YAML::EndSeq;
  out << YAML::EndMap;
}

void emitOccluder(YAML::Emitter& out, const Occluder& o) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << o.name;
  out << YAML::Key << "kind" << YAML::Value << toString(o.kind);
  out << YAML::Key << "pose" << YAML::Value;
  emitPose(out, o.T_W_O);
  out << YAML::Key << "size" << YAML::Value;
  emitVec(out, o.size_m);
  out << YAML::Key << "wall_thickness" << YAML::Value << num(o.wall_thickness_m);
  out << YAML::Key << "material" << YAML::Value << toString(o.material);
  out << YAML::Key << "color" << YAML::Value;
  emitColor(out, o.color);
  out << YAML::Key << "mass" << YAML::Value << num(o.mass_kg);
  out << YAML::Key << "fixed" << YAML::Value << o.fixed;
  out << YAML::EndMap;
}

}  // namespace

Expected<Scene> parseScenario(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    return fail(ErrorCode::kParse, fmt::format("{}:{}:{}: {}", source_name, e.mark.line + 1,
                                               e.mark.column + 1, e.msg));
  }
  Expected<Scene> scene = [&]() -> Expected<Scene> {
    try {
      return readScene(root);
    } catch (const YAML::Exception& e) {  // yaml-cpp reports some shape errors by throwing
      return fail(ErrorCode::kParse, e.what());
    }
  }();
  if (!scene) return std::unexpected(scene.error().withContext(source_name));
  bool needs_drape = false;
  for (const Cover& c : scene->covers) needs_drape |= c.cell_bottom_z_m.empty();
  if (auto valid = validateScene(*scene); !valid) {
    return std::unexpected(valid.error().withContext(source_name));
  }
  if (needs_drape) {
    // Drape only the covers that came without heights; keep explicit ones as written.
    std::vector<std::vector<double>> given;
    for (const Cover& c : scene->covers) given.push_back(c.cell_bottom_z_m);
    drapeCovers(*scene);
    for (std::size_t i = 0; i < given.size(); ++i) {
      if (!given[i].empty()) scene->covers[i].cell_bottom_z_m = given[i];
    }
  }
  return scene;
}

Expected<Scene> loadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open scenario file", path));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::kIo, fmt::format("{}: read failed", path));
  return parseScenario(text.str(), path);
}

std::string toYaml(const Scene& s) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  if (!s.description.empty()) out << YAML::Key << "description" << YAML::Value << s.description;
  out << YAML::Key << "seed" << YAML::Value << s.seed;
  out << YAML::Key << "task" << YAML::Value << toString(s.task);
  out << YAML::Key << "targets" << YAML::Value << YAML::Flow << s.targets;
  out << YAML::Key << "initial_q" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < kArmDof; ++i) out << num(s.initial_q[i]);
  out << YAML::EndSeq;

  const Table& t = s.table;
  out << YAML::Key << "table" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "x_range" << YAML::Value;
  emitNumbers(out, {t.x_min_m, t.x_max_m});
  out << YAML::Key << "y_range" << YAML::Value;
  emitNumbers(out, {t.y_min_m, t.y_max_m});
  out << YAML::Key << "thickness" << YAML::Value << num(t.thickness_m);
  out << YAML::Key << "floor_z" << YAML::Value << num(t.floor_z_m);
  out << YAML::Key << "color" << YAML::Value;
  emitColor(out, t.color);
  out << YAML::Key << "floor_color" << YAML::Value;
  emitColor(out, t.floor_color);
  out << YAML::EndMap;

  out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const Object& o : s.objects) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << o.name;
    out << YAML::Key << "shape" << YAML::Value << shapeName(o.shape);
    if (const auto* b = std::get_if<Box>(&o.shape)) {
      out << YAML::Key << "size" << YAML::Value;
      emitVec(out, b->size_m);
    } else if (const auto* c = std::get_if<Cylinder>(&o.shape)) {
      out << YAML::Key << "radius" << YAML::Value << num(c->radius_m);
      out << YAML::Key << "height" << YAML::Value << num(c->height_m);
    } else if (const auto* sp = std::get_if<Sphere>(&o.shape)) {
      out << YAML::Key << "radius" << YAML::Value << num(sp->radius_m);
    } else if (const auto* cap = std::get_if<Capsule>(&o.shape)) {
      // Not a scenario shape (validateScene rejects it); written so that nothing is lost.
      out << YAML::Key << "radius" << YAML::Value << num(cap->radius_m);
      out << YAML::Key << "length" << YAML::Value << num(cap->length_m);
    }
    out << YAML::Key << "pose" << YAML::Value;
    emitPose(out, o.T_W_O);
    out << YAML::Key << "color" << YAML::Value;
    emitColor(out, o.color);
    out << YAML::Key << "mass" << YAML::Value << num(o.mass_kg);
    if (o.tag) {
      out << YAML::Key << "tag" << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "epc" << YAML::Value << YAML::DoubleQuoted << o.tag->epc_hex;
      out << YAML::Key << "offset" << YAML::Value;
      emitVec(out, o.tag->p_O);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "occluders" << YAML::Value << YAML::BeginSeq;
  for (const Occluder& o : s.occluders) emitOccluder(out, o);
  out << YAML::EndSeq;
  out << YAML::Key << "place_bins" << YAML::Value << YAML::BeginSeq;
  for (const Occluder& o : s.place_bins) emitOccluder(out, o);
  out << YAML::EndSeq;

  out << YAML::Key << "covers" << YAML::Value << YAML::BeginSeq;
  for (const Cover& c : s.covers) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << c.name;
    out << YAML::Key << "center" << YAML::Value;
    emitNumbers(out, {c.center_x_m, c.center_y_m});
    out << YAML::Key << "yaw" << YAML::Value << num(c.yaw_rad);
    out << YAML::Key << "size" << YAML::Value;
    emitNumbers(out, {c.size_x_m, c.size_y_m});
    out << YAML::Key << "thickness" << YAML::Value << num(c.thickness_m);
    out << YAML::Key << "mass" << YAML::Value << num(c.mass_kg);
    out << YAML::Key << "material" << YAML::Value << toString(c.material);
    out << YAML::Key << "color" << YAML::Value;
    emitColor(out, c.color);
    out << YAML::Key << "cells" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.cells_x
        << c.cells_y << YAML::EndSeq;
    if (!c.cell_bottom_z_m.empty()) {
      out << YAML::Key << "heights" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double z : c.cell_bottom_z_m) out << num(z);
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Expected<void> saveScenarioFile(const Scene& scene, const std::string& path) {
  std::ofstream file(path);
  if (!file) return fail(ErrorCode::kIo, fmt::format("{}: cannot open for writing", path));
  file << toYaml(scene);
  if (!file) return fail(ErrorCode::kIo, fmt::format("{}: write failed", path));
  return {};
}

}  // namespace rfgrasp::sim
