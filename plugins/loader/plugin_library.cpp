#include "plugins/loader/plugin_library.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace rfgrasp::plugin {

namespace fs = std::filesystem;

const char* kindName(std::uint32_t kind) {
  switch (kind) {
    case RFGRASP_PLUGIN_PLANNER:
      return "planner";
    case RFGRASP_PLUGIN_GRASP_POLICY:
      return "grasp_policy";
    default:
      return "unknown";
  }
}

namespace {

Expected<std::string> privateCopy(const std::string& path, const std::string& copy_dir) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  const fs::path dir =
      copy_dir.empty() ? fs::temp_directory_path(ec) / "rfgrasp-plugins" : fs::path(copy_dir);
  fs::create_directories(dir, ec);
  if (ec) {
    return fail(ErrorCode::kIo, fmt::format("cannot create plugin copy folder '{}': {}",
                                            dir.string(), ec.message()));
  }
  const fs::path copy =
      dir / fmt::format("{}.{}.{}.so", fs::path(path).stem().string(), ::getpid(), counter++);
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing, ec);
  if (ec) {
    return fail(ErrorCode::kIo, fmt::format("cannot copy plugin '{}' to '{}': {}", path,
                                            copy.string(), ec.message()));
  }
  return copy.string();
}

}  // namespace

Expected<std::shared_ptr<PluginLibrary>> PluginLibrary::open(const std::string& path,
                                                             RfgraspPluginKind kind,
                                                             const std::string& copy_dir) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return fail(ErrorCode::kNotFound, fmt::format("plugin file '{}' does not exist", path));
  }
  auto copy = privateCopy(path, copy_dir);
  if (!copy) return std::unexpected(copy.error());

  std::shared_ptr<PluginLibrary> lib(new PluginLibrary());
  lib->info_.source_path = path;
  lib->info_.loaded_path = *copy;
  lib->handle_ = ::dlopen(copy->c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib->handle_ == nullptr) {
    const char* why = ::dlerror();
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}' is not a loadable plugin: {}", path, why ? why : "unknown"));
  }
  // The mapping keeps the code; the copy's name is needed no longer. Unlinked now, it leaves
  // nothing behind however the process ends.
  fs::remove(*copy, ec);
  ::dlerror();
  auto entry =
      reinterpret_cast<RfgraspPluginEntry>(::dlsym(lib->handle_, RFGRASP_PLUGIN_ENTRY_SYMBOL));
  if (entry == nullptr) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}' exports no {}(); it is not an rfgrasp plugin", path,
                            RFGRASP_PLUGIN_ENTRY_SYMBOL));
  }
  lib->descriptor_ = entry();
  const RfgraspPluginDescriptor* d = lib->descriptor_;
  if (d == nullptr) {
    return fail(ErrorCode::kInvalidArgument, fmt::format("'{}': {}() returned no descriptor", path,
                                                         RFGRASP_PLUGIN_ENTRY_SYMBOL));
  }
  if (d->abi_version != RFGRASP_PLUGIN_ABI_VERSION) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}' was built for plugin ABI {} but this host speaks ABI {}; "
                            "rebuild the plugin against this SDK",
                            path, d->abi_version, RFGRASP_PLUGIN_ABI_VERSION));
  }
  if (d->kind != kind) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}' is a {} plugin, but a {} was expected", path, kindName(d->kind),
                            kindName(kind)));
  }
  if (d->name == nullptr || d->version == nullptr || d->create == nullptr ||
      d->destroy == nullptr) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("'{}': its descriptor lacks a name, version or factory", path));
  }
  lib->info_.name = d->name;
  lib->info_.version = d->version;
  lib->info_.build_id = d->build_id ? d->build_id : "";
  lib->info_.kind = kindName(d->kind);
  lib->info_.abi_version = d->abi_version;
  return lib;
}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) ::dlclose(handle_);
  if (!info_.loaded_path.empty()) {
    std::error_code ec;
    fs::remove(info_.loaded_path, ec);
  }
}

Expected<std::shared_ptr<void>> PluginLibrary::createRaw(RfgraspPluginKind kind) {
  if (descriptor_->kind != kind) {
    return fail(
        ErrorCode::kFailedPrecondition,
        fmt::format("plugin '{}' is a {}, not a {}", info_.name, info_.kind, kindName(kind)));
  }
  void* raw = descriptor_->create();
  if (raw == nullptr) {
    return fail(ErrorCode::kInternal,
                fmt::format("plugin '{}' failed to create an instance", info_.name));
  }
  // The deleter keeps the library alive until the instance is gone.
  auto self = shared_from_this();
  return std::shared_ptr<void>(raw, [self](void* p) { self->descriptor_->destroy(p); });
}

Expected<std::shared_ptr<Planner>> PluginLibrary::createPlanner() {
  auto raw = createRaw(RFGRASP_PLUGIN_PLANNER);
  if (!raw) return std::unexpected(raw.error());
  return std::shared_ptr<Planner>(*raw, static_cast<Planner*>(raw->get()));
}

Expected<std::shared_ptr<GraspPolicy>> PluginLibrary::createGraspPolicy() {
  auto raw = createRaw(RFGRASP_PLUGIN_GRASP_POLICY);
  if (!raw) return std::unexpected(raw.error());
  return std::shared_ptr<GraspPolicy>(*raw, static_cast<GraspPolicy*>(raw->get()));
}

bool isMapped(const std::string& path) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.find(path) != std::string::npos) return true;
  }
  return false;
}

}  // namespace rfgrasp::plugin
