#pragma once
// The dashboard's static files (dashboard/ in the source tree, share/rfgrasp/dashboard when
// installed), served at `/` (index.html) and `/dashboard/<file>`. Public: no token is needed to
// load the page; every API call the page makes carries one.
//
// Only a plain file that lies directly in the folder, whose name is a short word of
// [A-Za-z0-9._-] not starting with a dot and whose extension is one of contentTypeFor()'s, is
// served; anything else (a subfolder, a symlink, "..", a percent-escape) is 404, as a missing
// file is. Each answer carries a strong ETag (a hash of the bytes) and `Cache-Control:
// no-cache`, so a browser revalidates with If-None-Match and gets 304 while the file is
// unchanged; a file is read when it is asked for, so an edited one is served at once.

#include <filesystem>
#include <optional>
#include <string>

#include "api/http_types.hpp"

namespace rfgrasp::api {

class StaticAssets {
 public:
  /// Serves the files of `folder`; a folder that does not exist answers 404 naming it.
  explicit StaticAssets(std::filesystem::path folder) : folder_(std::move(folder)) {}

  /// The answer for GET/HEAD `path` when it is `/` or under `/dashboard/`; empty for any other
  /// path (not an asset route). Methods other than GET and HEAD answer 405.
  [[nodiscard]] std::optional<HttpResponse> answer(const HttpRequest& request,
                                                   const std::string& path) const;

  [[nodiscard]] const std::filesystem::path& folder() const { return folder_; }

 private:
  std::filesystem::path folder_;
};

/// The Content-Type for a file name by its extension (html, js, mjs, css, svg, png, ico); empty
/// when the extension is none of those.
std::string contentTypeFor(const std::string& file_name);

/// Whether an If-None-Match header value matches `etag` (RFC 9110 13.1.2: weak comparison,
/// a comma-separated list, or "*").
bool etagMatches(const std::string& if_none_match, const std::string& etag);

/// A strong ETag for `bytes` ("\"<16 hex digits>\"", FNV-1a 64).
std::string etagOf(const std::string& bytes);

}  // namespace rfgrasp::api
