// A plugin built for a future ABI: the host must refuse it and name both versions.
#include "plugins/sdk/plugin_abi.hpp"

extern "C" __attribute__((visibility("default"))) const RfgraspPluginDescriptor*
rfgrasp_plugin_descriptor() {
  static const RfgraspPluginDescriptor d{RFGRASP_PLUGIN_ABI_VERSION + 41,
                                         RFGRASP_PLUGIN_PLANNER,
                                         "future_planner",
                                         "7.0.0",
                                         "test",
                                         nullptr,
                                         nullptr};
  return &d;
}
