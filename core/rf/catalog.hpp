#pragma once
// Which class an item belongs to, from its tag's EPC: by the GTIN of an SGTIN-96, or by a hex
// pattern for tags that carry other encodings.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::rf {

/// One catalog entry. Exactly one of `gtin` and `epc_pattern` is set.
struct ClassRule {
  std::string class_name;
  std::string gtin;         ///< GTIN-14 matched against the SGTIN-96 decoding of the EPC
  std::string epc_pattern;  ///< up to 24 hex digits; '?' matches any digit; a trailing '*'
                            ///< makes it a prefix, otherwise it must cover all 24 digits
};

/// Rules in order; GTIN rules win over pattern rules, and among patterns the first match wins.
class ClassCatalog {
 public:
  ClassCatalog() = default;

  /// Adds a rule after checking it (GTIN check digit, pattern characters and length).
  Expected<void> add(ClassRule rule);

  /// The class of `epc`, or nullopt when no rule matches.
  [[nodiscard]] std::optional<std::string> classify(const hw::Epc& epc) const;

  [[nodiscard]] const std::vector<ClassRule>& rules() const { return rules_; }

 private:
  std::vector<ClassRule> rules_;
};

/// Whether `pattern` (see ClassRule::epc_pattern) matches the 24-hex-digit form of `epc`.
bool matchesEpcPattern(std::string_view pattern, const hw::Epc& epc);

/// Parses a catalog from YAML text:
///   classes:
///     - {name: mug, gtin: "00614141123452"}
///     - {name: pallet, epc_pattern: "3034257BF4*"}
/// `source` names the text in error messages (a file name).
Expected<ClassCatalog> parseClassCatalog(std::string_view yaml_text, std::string_view source);

/// Loads a catalog from a YAML file; errors name the file and the offending key.
Expected<ClassCatalog> loadClassCatalog(const std::string& path);

}  // namespace rfgrasp::rf
