#pragma once
// api/openapi.yaml, compiled in (generated from the file at build time), served at
// GET /v1/openapi.yaml so that a client can always fetch the contract of the daemon it talks to.
#include <string_view>
namespace rfgrasp::api {
extern const std::string_view kOpenApiYaml;
}
