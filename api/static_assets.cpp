#include "api/static_assets.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include "api/request_guard.hpp"
#include "api/router.hpp"

namespace rfgrasp::api {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxNameChars = 64;
constexpr std::uintmax_t kMaxAssetBytes = 8u << 20;  // the dashboard's files are far smaller
constexpr const char* kPrefix = "/dashboard/";

struct TypeOf {
  const char* extension;
  const char* content_type;
};
constexpr std::array<TypeOf, 7> kTypes{{
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},  // module scripts need a JavaScript type
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".ico", "image/x-icon"},
}};

bool isAssetName(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameChars || name[0] == '.') return false;
  for (char c : name) {
    const bool word = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    if (!word) return false;
  }
  return true;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// W/"x" and "x" compare equal under the weak comparison If-None-Match uses.
std::string opaque(const std::string& tag) { return tag.rfind("W/", 0) == 0 ? tag.substr(2) : tag; }

HttpResponse notFound(const std::string& path) {
  return problem(404, "Not Found",
                 fmt::format("no dashboard file {}; the dashboard is at /", clip(path)));
}

}  // namespace

std::string contentTypeFor(const std::string& file_name) {
  const auto dot = file_name.rfind('.');
  if (dot == std::string::npos) return {};
  const std::string ext = file_name.substr(dot);
  for (const auto& t : kTypes) {
    if (ext == t.extension) return t.content_type;
  }
  return {};
}

std::string etagOf(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("\"{:016x}\"", h);
}

bool etagMatches(const std::string& if_none_match, const std::string& etag) {
  std::stringstream list(if_none_match);
  std::string item;
  while (std::getline(list, item, ',')) {
    const std::string tag = trim(item);
    if (tag == "*" || (!tag.empty() && opaque(tag) == opaque(etag))) return true;
  }
  return false;
}

std::optional<HttpResponse> StaticAssets::answer(const HttpRequest& request,
                                                 const std::string& path) const {
  std::string name;
  if (path == "/") {
    name = "index.html";
  } else if (path.rfind(kPrefix, 0) == 0) {
    name = path.substr(std::string(kPrefix).size());
  } else {
    return std::nullopt;
  }
  if (request.method != "GET" && request.method != "HEAD") {
    HttpResponse r = problem(
        405, "Method Not Allowed",
        fmt::format("{} does not accept {}; use GET", clip(path), clip(request.method, 16)));
    r.headers["Allow"] = "GET";
    return r;
  }
  const std::string type = contentTypeFor(name);
  if (!isAssetName(name) || type.empty()) return notFound(path);
  std::error_code ec;
  if (!fs::is_directory(folder_, ec)) {
    return problem(404, "Not Found",
                   "the dashboard's files are not installed (the daemon's log names the folder "
                   "it serves them from)");
  }
  // symlink_status: a link in the folder is never followed out of it.
  const fs::path file = folder_ / name;
  const auto status = fs::symlink_status(file, ec);
  if (ec || !fs::is_regular_file(status) || fs::file_size(file, ec) > kMaxAssetBytes || ec) {
    return notFound(path);
  }
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return notFound(path);

  HttpResponse r{200, type, {}, {}};
  const std::string etag = etagOf(bytes);
  r.headers["ETag"] = etag;
  r.headers["Cache-Control"] = "no-cache";
  r.headers["X-Content-Type-Options"] = "nosniff";
  if (type.rfind("text/html", 0) == 0) {
    // The page loads only its own files and talks only to this daemon; camera frames are blob:
    // URLs made from authorized fetches.
    r.headers["Content-Security-Policy"] =
        "default-src 'self'; img-src 'self' blob:; object-src 'none'; base-uri 'none'; "
        "frame-ancestors 'none'; form-action 'none'";
    r.headers["Referrer-Policy"] = "no-referrer";
  }
  if (request.has("if-none-match") && etagMatches(request.header("if-none-match"), etag)) {
    r.status = 304;
    r.content_type.clear();
    return r;
  }
  r.body = std::move(bytes);
  return r;
}

}  // namespace rfgrasp::api
