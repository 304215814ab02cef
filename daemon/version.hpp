#pragma once
// The daemon's version: the project's release and, as configured, the commit it was built from
// ("0.1.0+g540d672", "-dirty" with uncommitted changes). Generated into version.cpp by CMake.

namespace rfgrasp::daemon {

const char* version();

}  // namespace rfgrasp::daemon
