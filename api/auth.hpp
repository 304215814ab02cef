#pragma once
// Bearer-token authorization with three roles: viewer (read), operator (tasks, cancel, e-stop,
// reset), admin (plugin reloads). Tokens come from a YAML file:
//   tokens:
//     - {name: wms, token: "s3cret-wms", role: operator}
// With no token file the API is open (every caller is admin) — meant for a loopback-only
// listener; the daemon logs a warning.

#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::api {

enum class Role { kViewer = 0, kOperator = 1, kAdmin = 2 };
const char* toString(Role role);

struct Principal {
  std::string name;
  Role role = Role::kViewer;
};

class Authorizer {
 public:
  /// No tokens: everyone is admin.
  static Authorizer open();
  static Expected<Authorizer> fromFile(const std::string& path);
  static Expected<Authorizer> fromYaml(const std::string& yaml, const std::string& source);

  [[nodiscard]] bool enabled() const { return enabled_; }
  /// The caller for an Authorization header value ("Bearer <token>"); empty when the header is
  /// missing or the token is unknown (and auth is enabled).
  [[nodiscard]] std::optional<Principal> authenticate(const std::string& authorization) const;

 private:
  struct Entry {
    std::string token;
    Principal principal;
  };
  bool enabled_ = false;
  std::vector<Entry> entries_;
};

}  // namespace rfgrasp::api
