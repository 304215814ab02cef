#pragma once
// A request and a response as the routes see them, free of any socket library.

#include <map>
#include <string>

namespace rfgrasp::api {

struct HttpRequest {
  std::string method;                          ///< "GET", "POST", ...
  std::string target;                          ///< path and query, e.g. "/v1/tasks?state=queued"
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;
  [[nodiscard]] std::string header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
  [[nodiscard]] bool has(const std::string& lower_name) const {
    return headers.find(lower_name) != headers.end();
  }
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;
};

}  // namespace rfgrasp::api
