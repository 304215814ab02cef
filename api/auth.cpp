#include "api/auth.hpp"

#include <fmt/format.h>

#include "core/config/yaml_reader.hpp"

namespace rfgrasp::api {

const char* toString(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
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
    e.principal.role = role == "admin"      ? Role::kAdmin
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
  // RFC 7235: the scheme is case-insensitive and one or more spaces follow it.
  constexpr std::string_view kScheme = "bearer";
  if (authorization.size() <= kScheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    const char c = authorization[i];
    if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != kScheme[i]) {
      return std::nullopt;
    }
  }
  std::size_t start = kScheme.size();
  if (authorization[start] != ' ') return std::nullopt;
  while (start < authorization.size() && authorization[start] == ' ') ++start;
  const std::string_view token(authorization.data() + start, authorization.size() - start);
  if (token.empty()) return std::nullopt;
  // Every entry is compared, each over the whole presented token and with its length folded
  // in, so that the time taken says neither which entry nor how many characters matched, nor
  // how long a stored token is (tokens are at least 8 characters: never empty).
  std::optional<Principal> found;
  for (const auto& e : entries_) {
    std::size_t diff = e.token.size() ^ token.size();
    for (std::size_t i = 0; i < token.size(); ++i) {
      diff |= static_cast<unsigned char>(e.token[i % e.token.size()] ^ token[i]);
    }
    if (diff == 0 && !found) found = e.principal;
  }
  return found;
}

}  // namespace rfgrasp::api
