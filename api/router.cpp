#include "api/router.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <vector>

#include "api/codecs.hpp"

namespace rfgrasp::api {

using nlohmann::json;

HttpResponse problem(int status, const std::string& title, const std::string& detail) {
  HttpResponse r{status, "application/problem+json", problemJson(status, title, detail), {}};
  // A full queue drains as tasks finish: say when to try again (RFC 9110 10.2.3).
  if (status == 429) r.headers["Retry-After"] = "1";
  return r;
}

namespace {

const char* titleFor(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 409:
      return "Conflict";
    case 422:
      return "Unprocessable Content";
    case 429:
      return "Too Many Requests";
    case 503:
      return "Service Unavailable";
    default:
      return "Internal Server Error";
  }
}

HttpResponse ok(const json& body, int status = 200) {
  return HttpResponse{status, "application/json", dumpJson(body), {}};
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hexValue(s[i + 1]) >= 0 && hexValue(s[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hexValue(s[i + 1]) * 16 + hexValue(s[i + 2])));
      i += 2;
    } else {
      out.push_back(s[i] == '+' ? ' ' : s[i]);
    }
  }
  return out;
}

// FNV-1a over the canonical JSON of the request: equal requests have equal fingerprints.
std::string fingerprint(const engine::TaskSpec& spec) {
  const std::string canonical = dumpJson(toJson(spec));
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : canonical) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

// "/v1/tasks/t-3/cancel" -> {"v1", "tasks", "t-3", "cancel"}; empty segments (a trailing or
// doubled slash) are kept, so that such a path matches no route.
std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  if (path.empty() || path[0] != '/') return out;
  std::size_t start = 1;
  while (true) {
    const auto slash = path.find('/', start);
    out.push_back(
        path.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return out;
}

// Ids and slot names are short ASCII words; anything else names nothing here.
bool isName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    const bool word = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    if (!word) return false;
  }
  return true;
}

std::optional<long long> parseInteger(const std::string& s) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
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
      const std::string kv =
          rest.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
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

std::optional<std::int64_t> parseEventId(const std::string& value) {
  auto v = parseInteger(value);
  if (!v || *v < 0) return std::nullopt;
  return *v;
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
  if (auto refused = guard_.check(request, false)) return refused;
  return authorize(request, Role::kViewer);
}

bool Router::isEmergencyStop(const HttpRequest& request) {
  return request.method == "POST" && splitTarget(request.target).first == "/v1/cell/estop";
}

HttpResponse Router::handle(const HttpRequest& request) {
  try {
    return route(request);
  } catch (const std::exception& e) {
    spdlog::error("{} {}: the handler threw: {}", clip(request.method, 16),
                  clip(splitTarget(request.target).first), e.what());
  } catch (...) {
    spdlog::error("{} {}: the handler threw", clip(request.method, 16),
                  clip(splitTarget(request.target).first));
  }
  return problem(500, "Internal Server Error",
                 "the daemon failed to answer this request (see its log); nothing was changed "
                 "unless a later GET shows it");
}

HttpResponse Router::latestCameraImage(const HttpRequest& req) {
  std::optional<EncodedImage> image = images_ != nullptr ? images_->latestJpeg() : std::nullopt;
  if (!image) {
    return problem(404, "Not Found",
                   "no camera frame yet: the camera has not captured since the daemon started "
                   "(a retrieve or sort captures)");
  }
  // Frames are told apart by their sequence: an unchanged frame answers 304 to a poll.
  HttpResponse r{200, image->content_type, {}, {}};
  const std::string etag = fmt::format("\"frame-{}\"", image->sequence);
  r.headers["ETag"] = etag;
  r.headers["Cache-Control"] = "no-cache";
  r.headers["X-Content-Type-Options"] = "nosniff";
  if (req.has("if-none-match") && etagMatches(req.header("if-none-match"), etag)) {
    r.status = 304;
    r.content_type.clear();
    return r;
  }
  r.body = std::move(image->bytes);
  return r;
}

HttpResponse Router::route(const HttpRequest& req) {
  const auto [path, params] = splitTarget(req.target);
  // HEAD is GET without the body; the server drops the body and keeps its length.
  const std::string m = req.method == "HEAD" ? "GET" : req.method;
  // Every POST body is JSON but the e-stop's, which stops the cell whatever it holds.
  if (auto refused = guard_.check(req, m == "POST" && path != "/v1/cell/estop")) return *refused;
  auto methodNotAllowed = [&](const std::string& allow) {
    HttpResponse r = problem(
        405, "Method Not Allowed",
        fmt::format("{} does not accept {}; use {}", clip(path), clip(req.method, 16), allow));
    r.headers["Allow"] = allow;
    return r;
  };
  const std::vector<std::string> seg = segments(path);
  if (assets_ != nullptr) {
    if (auto asset = assets_->answer(req, path)) return *asset;
  }

  if (path == "/healthz") {
    if (m != "GET") return methodNotAllowed("GET");
    if (!service_.live()) return problem(503, "Service Unavailable", "the daemon is shutting down");
    json body{{"status", "ok"}};
    if (probe_) {
      const ListenerHealth h = probe_();
      body["listener"] = {{"accepting", h.accepting},
                          {"accept_errors", h.accept_errors},
                          {"connections", h.connections},
                          {"event_streams", h.event_streams}};
      if (!h.last_error.empty()) body["listener"]["last_error"] = h.last_error;
      if (!h.accepting) {
        return problem(503, "Service Unavailable",
                       fmt::format("the listener cannot accept connections: {}", h.last_error));
      }
    }
    return ok(body);
  }
  if (path == "/readyz") {
    if (m != "GET") return methodNotAllowed("GET");
    auto r = service_.ready();
    return r ? ok(json{{"status", "ready"}})
             : problem(503, "Service Unavailable", r.error().message);
  }
  if (path == "/metrics") {
    if (m != "GET") return methodNotAllowed("GET");
    return HttpResponse{200, "text/plain; version=0.0.4", service_.metrics(), {}};
  }
  if (path == "/v1/openapi.yaml") {
    if (m != "GET") return methodNotAllowed("GET");
    return HttpResponse{200, "application/yaml", openapi_, {}};
  }

  if (path == "/v1/tasks") {
    if (m == "POST") {
      if (auto denied = authorize(req, Role::kOperator)) return *denied;
      std::optional<std::string> key;
      if (req.has("idempotency-key")) {
        const std::string k = req.header("idempotency-key");
        if (k.empty() || k.size() > 200) {
          return problem(400, "Bad Request",
                         "Idempotency-Key: 1 to 200 printable ASCII characters");
        }
        key = k;
      }
      auto spec = parseTaskRequest(req.body);
      if (!spec) return problemFrom(spec.error());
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
                                     clip(it->second)));
        }
      }
      int limit = 100;
      if (auto it = params.find("limit"); it != params.end()) {
        const auto v = parseInteger(it->second);
        if (!v || *v < 1 || *v > 1000) {
          return problem(400, "Bad Request", "limit: expected an integer in [1, 1000]");
        }
        limit = static_cast<int>(*v);
      }
      auto r = service_.tasks(state, limit);
      if (!r) return problemFrom(r.error());
      json list = json::array();
      for (const auto& t : *r) list.push_back(toJson(t));
      return ok(json{{"tasks", list}});
    }
    return methodNotAllowed("GET, POST");
  }
  if (seg.size() == 4 && seg[0] == "v1" && seg[1] == "tasks" &&
      (seg[3] == "cancel" || seg[3] == "requeue")) {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kOperator)) return *denied;
    if (!isName(seg[2]))
      return problem(404, "Not Found", fmt::format("no task '{}'", clip(seg[2])));
    if (seg[3] == "cancel") {
      auto r = service_.cancel(seg[2]);
      if (!r) return problemFrom(r.error());
      return ok(toJson(*r));
    }
    auto r = service_.requeue(seg[2]);
    if (!r) return problemFrom(r.error());
    HttpResponse resp = ok(toJson(r->task), r->created ? 201 : 200);
    resp.headers["Location"] = "/v1/tasks/" + r->task.id;
    return resp;
  }
  if (seg.size() == 3 && seg[0] == "v1" && seg[1] == "tasks") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    if (!isName(seg[2]))
      return problem(404, "Not Found", fmt::format("no task '{}'", clip(seg[2])));
    auto r = service_.task(seg[2]);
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
  if (path == "/v1/cell/estop") {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kOperator)) return *denied;
    // Whatever the body, the cell stops: a reason is taken where one can be read.
    std::string reason = "e-stop requested over the API";
    const json b = json::parse(req.body, nullptr, false);
    if (!b.is_discarded() && b.is_object() && b.contains("reason") && b["reason"].is_string()) {
      if (const auto text = b["reason"].get<std::string>(); !text.empty()) reason = clip(text, 500);
    }
    auto r = service_.emergencyStop(reason);
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/cell/reset") {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kOperator)) return *denied;
    auto r = service_.reset();
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/camera/latest.jpg") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    return latestCameraImage(req);
  }
  if (path == "/v1/capabilities") {
    if (m != "GET") return methodNotAllowed("GET");
    if (auto denied = authorize(req, Role::kViewer)) return *denied;
    auto r = service_.capabilities();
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
  if (seg.size() == 4 && seg[0] == "v1" && seg[1] == "plugins" && seg[3] == "reload") {
    if (m != "POST") return methodNotAllowed("POST");
    if (auto denied = authorize(req, Role::kAdmin)) return *denied;
    std::string file;
    if (!req.body.empty()) {
      const json b = json::parse(req.body, nullptr, false);
      if (b.is_discarded() || !b.is_object() || (b.contains("path") && !b["path"].is_string())) {
        return problem(400, "Bad Request",
                       "the body must be {\"path\": \"<a file in the plugin folder>\"} or empty");
      }
      file = b.value("path", std::string());
    }
    if (!isName(seg[2])) {
      return problem(
          404, "Not Found",
          fmt::format("no plugin slot '{}'; the slots are planner and grasp_policy", clip(seg[2])));
    }
    auto r = service_.reloadPlugin(seg[2], file);
    if (!r) return problemFrom(r.error());
    return ok(toJson(*r));
  }
  if (path == "/v1/events") return methodNotAllowed("GET");
  return problem(404, "Not Found", fmt::format("no route {} {}", clip(req.method, 16), clip(path)));
}

}  // namespace rfgrasp::api
