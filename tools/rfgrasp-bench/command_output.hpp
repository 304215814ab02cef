#pragma once
// How a subcommand that produces one report ends: the report on stdout (with a final newline)
// and exit code 0, or "rfgrasp-bench NAME: message" on stderr and exit code 1.

#include <iostream>
#include <string>

#include "core/common/error.hpp"

namespace rfgrasp::bench {

inline void printReport(const char* command, const Expected<std::string>& report, int& exit_code) {
  if (!report) {
    std::cerr << "rfgrasp-bench " << command << ": " << report.error().message << "\n";
    exit_code = 1;
    return;
  }
  std::cout << *report << (report->empty() || report->back() == '\n' ? "" : "\n");
  exit_code = 0;
}

}  // namespace rfgrasp::bench
