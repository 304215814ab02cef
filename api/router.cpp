#include "api/router.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "api/codecs.hpp"

namespace rfgrasp::api {

using nlohmann::json;

HttpResponse problem(int status, const std::string& title, const std::string& detail) {
  return HttpResponse{status, "application/problem+json", problemJson(status, title, detail), {}};
}

namespace {

const char* titleFor(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 409: return "Conflict";
    case 422: return "Unprocessable Content";
    case 503: return "Service Unavailable";
    default: return "Internal Server Error";
  }
}

HttpResponse ok(const json& body, int status = 200) {
  return HttpResponse{status, "application/json", body.dump(), {}};
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i] == '+' ? ' ' : s[i]);
    }
  }
  return out;
}

// FNV-1a over the canonical JSON of the request: equal requests have equal fingerprints.
std::string fingerprint(const engine::TaskSpec& spec) {
  const std::string canonical = toJson(spec).dump();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : canonical) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

}  // namespace

HttpResponse problemFrom(const Error& e) {
  const int status = httpStatus(e.code);
  return problem(status, titleFor(status), e.message);
}

std::pair<std::string, std::map<std::string, std::string>> splitTarget(const std::string& target) {
  const auto q = target.find('?');
  std::map<std::string, std::string> params;
  if (q != std::string::npos) {
    std::string rest = target.substr(q + 1);
    std::size_t start = 0;
    while (start <= rest.size()) {
      const auto amp = rest.find('&', start);
      const std::string kv = rest.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
      if (!kv.empty()) {
        const auto eq = kv.find('=');
        params[percentDecode(kv.substr(0, eq))] =
            eq == std::string::npos ? "" : percentDecode(kv.substr(eq + 1));
      }
      if (amp == std::string::npos) break;
      start = amp + 1;
    }
  }
  return {target.substr(0, q), params};
}

std::optional<HttpResponse> Router::authorize(const HttpRequest& request, Role needed) {
  auto who = auth_.authenticate(request.header("authorization"));
  if (!who) {
    HttpResponse r = problem(401, "Unauthorized",
                             "send 'Authorization: Bearer <token>' with a token from the "
                             "daemon's auth file");
    r.headers["WWW-Authenticate"] = "Bearer realm=\"rfgraspd\"";
    return r;
  }
  if (static_cast<int>(who->role) < static_cast<int>(needed)) {
    return problem(403, "Forbidden",
                   fmt::format("'{}' has role {}; this needs role {}", who->name,
                               toString(who->role), toString(needed)));
  }
  return std::nullopt;
}

std::optional<HttpResponse> Router::authorizeEvents(const HttpRequest& request) {
  return authorize(request, Role::kViewer);
}

HttpResponse Router::handle(const HttpRequest& req) {
  const auto [path, params] = splitTarget(req.target);
  const std::string& m = req.method;
  auto methodNotAllowed = [&](const std::string& allow) {
    HttpResponse r = problem(405, "Method Not Allowed",
                             fmt::format("{} does not accept {}; use {}", path, m, allow));
    r.headers["Allow"] = allow;
    return r;
  };

  if (path == "/healthz") {
    if (m != "GET") return methodNotAllowed("GET");
    return service_.live() ? ok(json{{"status", "ok"}})
                           : problem(503, "Service Unavailable", "the daemon is shutting down");
  }
  if (path == "/readyz") {
    if (m != "GET") return methodNotAllowed("GET");
    auto r = service_.ready();
    return r ? ok(json{{"status", "ready"}}) : problem(503, "Service Unavailable", r.error().message);
  }
  if (path == "/metrics") {
    if (m != "GET") return methodNotAllowed("GET");
    return HttpResponse{200, "text/plain; version=0.0.4", service_.metrics(), {}};
  }
  if (path == "/v1/openapi.yaml") {
    return HttpResponse{200, "application/yaml", openapi_, {}};
  }

  static const std::regex kTask("^/v1/tasks/([^/]+)$");
  static const std::regex kTaskAction("^/v1/tasks/([^/]+)/(cancel|requeue)$");
  static const std::regex kReload("^/v1/plugins/([^/]+)/reload$");
  std::smatch match;

  if (path == "/v1/tasks") {
    if (m == "POST") {
      if (auto denied = authorize(req, Role::kOperator)) return *denied;
      auto spec = parseTaskRequest(req.body);
      if (!spec) return problemFrom(spec.error());
      std::optional<std::string> key;
      if (const std::string k = req.header("idempotency-key"); !k.empty()) {
        if (k.size() > 200) {
          return problem(400, "Bad Request", "Idempotency-Key: at most 200 characters");
        }
        key = k;
      }
      auto r = service_.submit(*spec, key, fingerprint(*spec));
      if (!r) return problemFrom(r.error());
      HttpResponse resp = ok(toJson(r->task), r->created ? 201 : 200);
      resp.headers["Location"] = "/v1/tasks/" + r->task.id;
      return resp;
    }
    if (m == "GET") {
      if (auto denied = authorize(req, Role::kViewer)) return *denied;
      std::optional<engine::TaskState> state;
      if (auto it = params.find("state"); it != params.end()) {
        state = engine::taskStateFromString(it->second);
        if (!state) {
          return problem(400, "Bad Request",
                         fmt::format("state: expected queued, running, succeeded, failed, "
                                     "canceled or interrupted, got '{}'",
                                     it->second));
        }
      }
      int limit = 100;
      if (auto it = params.find("limit"); it != params.end()) {
        try {
          limit = std::stoi(it->second);
        } catch (...) {
          limit = -1;
        }
        if (limit < 1 || limit > 1000) {
          return problem(400, "Bad Request", "limit: expected an integer in [1, 1000]");
        }
      }
      auto r = service_.tasks(state, limit);
      if (!r) return problemFrom(r.error());
      json list = json::array();
      for (const auto& t : *r) list.push_back(toJson(t));
      return ok(json{{"tasks", list}});
    }
    return methodNotAllowed("GET, POST");
  }
  if (std::regex_match(path, match, kTaskAction)) {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kOperator)) return *denied;
    const std::string id = match[1];
    auto r = match[2] == "cancel" ? service_.cancel(id) : service_.requeue(id);
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r), match[2] == "requeue" ? 201 : 200);
  }
  if (std::regex_match(path, match, kTask)) {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    auto r = service_.task(match[1]);
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/tags") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    auto r = service_.tags();
    if (!r) return problemFrom(r.error());
    json list = json::array();
    for (const auto& t : *r) list.push_back(toJson(t));
    return ok(json{{"tags", list}});
  }
  if (path == "/v1/cell") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    auto r = service_.cell();
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/cell/estop" || path == "/v1/cell/reset") {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kOperator)) return *denied;
    Expected<CellStatus> r = fail(ErrorCode::kInternal, "unreachable");
    if (path == "/v1/cell/estop") {
      std::string reason = "e-stop requested over the API";
      if (!req.body.empty()) {
        json b = json::parse(req.body, nullptr, false);
        if (b.is_discarded() || !b.is_object()) {
          return problem(400, "Bad Request", "the body must be a JSON object, e.g. {\"reason\": \"...\"}");
        }
        if (b.contains("reason") && b["reason"].is_string()) reason = b["reason"].get<std::string>();
      }
      r = service_.emergencyStop(reason);
    } else {
      r = service_.reset();
    }
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/plugins") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    auto p = service_.plugins();
    if (!p) return problemFrom(p.error());
    auto s = service_.swaps();
    if (!s) return problemFrom(s.error());
    json slots = json::array(), swaps = json::array();
    for (const auto& x : *p) slots.push_back(toJson(x));
    for (const auto& x : *s) swaps.push_back(toJson(x));
    return ok(json{{"plugins", slots}, {"swaps", swaps}});
  }
  if (std::regex_match(path, match, kReload)) {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kAdmin)) return *denied;
    std::string file;
    if (!req.body.empty()) {
      json b = json::parse(req.body, nullptr, false);
      if (b.is_discarded() || !b.is_object() || (b.contains("path") && !b["path"].is_string())) {
        return problem(400, "Bad Request", "the body must be {\"path\": \"/path/to/plugin.so\"} or empty");
      }
      file = b.value("path", std::string());
    }
    auto r = service_.reloadPlugin(match[1], file);
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/events") {
    return problem(400, "Bad Request", "GET /v1/events is a server-sent event stream");
  }
  return problem(404, "Not Found", fmt::format("no route {} {}", m, path));
}

}  // namespace rfgrasp::api
