#pragma once
// The plugin ABI: every plugin shared object exports one C function, rfgrasp_plugin_descriptor,
// returning a static descriptor. The host dlopens the object (RTLD_LOCAL, from a private copy),
// reads the descriptor, refuses an ABI mismatch with both versions in the message, then creates
// instances through the factory. Instances are C++ objects (Planner, GraspPolicy): host and
// plugin must share the compiler and standard library, which the ABI version stands for; bump
// kAbiVersion whenever an interface header or a type it uses changes layout.
//
// Build plugins with -fvisibility=hidden and -fno-gnu-unique (rfgrasp_add_plugin does), so that
// only the descriptor is exported and dlclose really unloads the object.

#include <cstdint>

// 2: GraspRequest::failed; 3: GraspRequest::surroundings; 4: GraspDecision::tilt_rad;
// 5: GraspDecision::pitch_rad.
#define RFGRASP_PLUGIN_ABI_VERSION 5u
#define RFGRASP_PLUGIN_ENTRY_SYMBOL "rfgrasp_plugin_descriptor"

extern "C" {

enum RfgraspPluginKind : std::uint32_t {
  RFGRASP_PLUGIN_PLANNER = 1,
  RFGRASP_PLUGIN_GRASP_POLICY = 2,
};

struct RfgraspPluginDescriptor {
  std::uint32_t abi_version;  ///< RFGRASP_PLUGIN_ABI_VERSION the plugin was built against
  std::uint32_t kind;         ///< RfgraspPluginKind
  const char* name;           ///< e.g. "planner_rf_gbsp"
  const char* version;        ///< semantic version, e.g. "1.2.0"
  const char* build_id;       ///< what built it (commit, build time), for the swap record
  void* (*create)();          ///< a new instance (Planner* or GraspPolicy*), or null
  void (*destroy)(void*);     ///< deletes an instance made by create
};

using RfgraspPluginEntry = const RfgraspPluginDescriptor* (*)();
}

#ifndef RFGRASP_PLUGIN_BUILD_ID
#define RFGRASP_PLUGIN_BUILD_ID "unknown"
#endif

/// Exports a plugin class. Use once per shared object, at namespace scope:
///   RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, rfgrasp::MyPlanner, rfgrasp::plugin::Planner,
///                         "planner_mine", "1.0.0")
#define RFGRASP_EXPORT_PLUGIN(KIND, CLASS, INTERFACE, NAME, VERSION)               \
  extern "C" __attribute__((visibility("default"))) const RfgraspPluginDescriptor* \
  rfgrasp_plugin_descriptor() {                                                    \
    static const RfgraspPluginDescriptor descriptor{                               \
        RFGRASP_PLUGIN_ABI_VERSION,                                                \
        KIND,                                                                      \
        NAME,                                                                      \
        VERSION,                                                                   \
        RFGRASP_PLUGIN_BUILD_ID,                                                   \
        []() -> void* { return static_cast<INTERFACE*>(new CLASS()); },            \
        [](void* p) { delete static_cast<INTERFACE*>(p); }};                       \
    return &descriptor;                                                            \
  }
