#include "api/auth.hpp"

#include <fmt/format.h>

#include "core/config/yaml_reader.hpp"

namespace rfgrasp::api {

const char* toString(Role role) {
  switch (role) {
    case Role::kViewer: return "viewer";
    case Role::kOperator: return "operator";
    case Role::kAdmin: return "admin";
  }
  return "unknown";
}

Authorizer Authorizer::open() { return Authorizer{}; }

Expected<Authorizer> Authorizer::fromYaml(const std::string& yaml, const std::string& source) {
  auto doc = config::parseYaml(yaml, source);
  if (!doc) return std::unexpected(doc.error());
  config::ErrorSink sink(source);
  config::MapReader root(sink, *doc, "");
  Authorizer a;
  a.enabled_ = true;
  for (const auto& [path, node] : root.sequence("tokens")) {
    config::MapReader t(sink, node, path);
    Entry e;
    e.principal.name = t.string("name", "");
    e.token = t.string("token", "");
    const std::string role = t.choice("role", "viewer", {"viewer", "operator", "admin"});
    e.principal.role = role == "admin" ? Role::kAdmin
                       : role == "operator" ? Role::kOperator
                                            : Role::kViewer;
    if (e.token.size() < 8) t.report("token", "expected a secret of at least 8 characters");
    if (e.principal.name.empty()) t.report("name", "expected a name for the token's holder");
    t.finish();
    a.entries_.push_back(e);
  }
  root.finish();
  if (!sink.error && a.entries_.empty()) {
    root.report("tokens", "expected at least one token (remove the auth file to run open)");
  }
  if (sink.error) return std::unexpected(*sink.error);
  return a;
}

Expected<Authorizer> Authorizer::fromFile(const std::string& path) {
  auto doc = config::loadYamlFile(path);
  if (!doc) return std::unexpected(doc.error());
  YAML::Emitter e;
  e << *doc;
  return fromYaml(e.c_str(), path);
}

std::optional<Principal> Authorizer::authenticate(const std::string& authorization) const {
  if (!enabled_) return Principal{"anonymous", Role::kAdmin};
  constexpr std::string_view kPrefix = "Bearer ";
  if (authorization.size() <= kPrefix.size() ||
      authorization.compare(0, kPrefix.size(), kPrefix) != 0) {
    return std::nullopt;
  }
  const std::string token = authorization.substr(kPrefix.size());
  for (const auto& e : entries_) {
    // Compare in constant time for equal lengths so that timing does not leak the token.
    if (e.token.size() != token.size()) continue;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < token.size(); ++i) {
      diff |= static_cast<unsigned char>(e.token[i] ^ token[i]);
    }
    if (diff == 0) return e.principal;
  }
  return std::nullopt;
}

}  // namespace rfgrasp::api
