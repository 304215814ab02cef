#pragma once
// Loading plugin shared objects: copy to a private unique path, dlopen(RTLD_NOW | RTLD_LOCAL),
// check the descriptor (ABI version and kind, with both versions in the message), and create
// instances that keep their library loaded. The copy is unlinked as soon as it is mapped (so a
// killed process leaves none behind); when the last instance and the last reference to the
// library are gone, the library is dlclosed.
//
// Copying first means a plugin file can be replaced on disk (a new build, a hot reload) while
// the old one is still running, and dlopen never returns a cached handle of an older file with
// the same path.

#include <memory>
#include <string>

#include "core/common/error.hpp"
#include "plugins/sdk/grasp_policy.hpp"
#include "plugins/sdk/planner.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace rfgrasp::plugin {

struct PluginInfo {
  std::string name;
  std::string version;
  std::string build_id;
  std::string kind;         ///< "planner" or "grasp_policy"
  std::string source_path;  ///< the file it was loaded from
  std::string loaded_path;  ///< the private copy actually dlopened
  std::uint32_t abi_version = 0;
};

const char* kindName(std::uint32_t kind);

class PluginLibrary : public std::enable_shared_from_this<PluginLibrary> {
 public:
  /// Loads `path` expecting a plugin of `kind`; the copy goes into `copy_dir` (created if
  /// missing; empty = the system temp folder).
  static Expected<std::shared_ptr<PluginLibrary>> open(const std::string& path,
                                                       RfgraspPluginKind kind,
                                                       const std::string& copy_dir = {});
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  [[nodiscard]] const PluginInfo& info() const { return info_; }

  /// A new instance; it holds this library loaded until destroyed. kFailedPrecondition when the
  /// library is of the other kind, kInternal when the factory returns null.
  Expected<std::shared_ptr<Planner>> createPlanner();
  Expected<std::shared_ptr<GraspPolicy>> createGraspPolicy();

 private:
  PluginLibrary() = default;
  Expected<std::shared_ptr<void>> createRaw(RfgraspPluginKind kind);

  void* handle_ = nullptr;
  const RfgraspPluginDescriptor* descriptor_ = nullptr;
  PluginInfo info_;
};

/// True when a file with this path is mapped into the process (tests use it to prove that a
/// library was really unloaded).
bool isMapped(const std::string& path);

}  // namespace rfgrasp::plugin
