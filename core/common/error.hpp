#pragma once
// The project's error contract (see core/README.md):
//   - a broken invariant (a bug) aborts with a message (RFGRASP_CHECK);
//   - bad input and I/O failures return std::expected<T, Error> whose message tells the user
//     what to fix;
//   - solver and search outcomes are result data, never errors or exceptions.

#include <cstdio>
#include <cstdlib>
#include <expected>
#include <string>
#include <string_view>
#include <utility>

namespace rfgrasp {

/// What kind of failure an Error is; the API layer maps these onto HTTP statuses.
enum class ErrorCode {
  kInvalidArgument,     ///< the caller gave a value that can never work (fix the input)
  kNotFound,            ///< a named thing (file, link, tag, task) does not exist
  kParse,               ///< a file or message is malformed
  kUnreachable,         ///< a pose or goal is outside what the robot can do
  kFailedPrecondition,  ///< the system is not in a state that allows this now (e.g. a fault)
  kUnavailable,         ///< a device or resource did not answer (retrying may help)
  kIo,                  ///< reading or writing failed at the OS level
  kInternal,            ///< an unexpected failure inside a dependency
  kResourceExhausted,   ///< a configured limit is reached (queue full); retry later
  kRejected,            ///< a request refused by policy before anything was touched
};

constexpr std::string_view toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kNotFound:
      return "not_found";
    case ErrorCode::kParse:
      return "parse_error";
    case ErrorCode::kUnreachable:
      return "unreachable";
    case ErrorCode::kFailedPrecondition:
      return "failed_precondition";
    case ErrorCode::kUnavailable:
      return "unavailable";
    case ErrorCode::kIo:
      return "io_error";
    case ErrorCode::kInternal:
      return "internal";
    case ErrorCode::kResourceExhausted:
      return "resource_exhausted";
    case ErrorCode::kRejected:
      return "rejected";
  }
  return "unknown";
}

/// A failure with a message written for the person who has to fix it.
struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;

  /// Returns a copy whose message is prefixed by `context: ` (e.g. a file name or a key).
  [[nodiscard]] Error withContext(std::string_view context) const {
    return Error{code, std::string(context) + ": " + message};
  }
};

template <typename T>
using Expected = std::expected<T, Error>;

/// Shorthand for returning an error: `return fail(ErrorCode::kNotFound, "no link 'x'");`
inline std::unexpected<Error> fail(ErrorCode code, std::string message) {
  return std::unexpected(Error{code, std::move(message)});
}

[[noreturn]] inline void checkFailed(const char* expr, const char* file, int line,
                                     const char* message) {
  std::fprintf(stderr, "rfgrasp: invariant violated at %s:%d: %s (%s)\n", file, line, message,
               expr);
  std::abort();
}

}  // namespace rfgrasp

/// Aborts with a message when an invariant (not an input) does not hold.
#define RFGRASP_CHECK(expr, message)                                         \
  do {                                                                       \
    if (!(expr)) ::rfgrasp::checkFailed(#expr, __FILE__, __LINE__, message); \
  } while (false)
