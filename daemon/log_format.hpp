#pragma once
// How the daemon logs (spdlog, to stderr for journald): `text` lines for people
// ("2026-12-25T05:00:00.123 info ..."), or `json`, one object per line ({"ts", "level", "msg"},
// the message escaped) for a log pipeline; and the least level written.

#include <string>

#include "core/common/error.hpp"

namespace rfgrasp::daemon {

/// `format` is "text" or "json"; `level` one of trace, debug, info, warn, error, critical, off.
/// kInvalidArgument naming the value otherwise (nothing is changed then).
Expected<void> configureLogging(const std::string& format, const std::string& level);

}  // namespace rfgrasp::daemon
