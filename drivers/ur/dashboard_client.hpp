#pragma once
// A client of a UR controller's dashboard server (TCP 29999): one text command per line, one
// line of answer. Used for what RTDE cannot do: power, brakes, protective-stop unlock, popups.

#include <memory>
#include <string>

#include "drivers/ur/tcp_stream.hpp"

namespace rfgrasp::drivers::ur {

class DashboardClient {
 public:
  /// Connects and reads the server's greeting ("Connected: Universal Robots Dashboard Server").
  static Expected<std::unique_ptr<DashboardClient>> connect(const std::string& host, int port,
                                                            double timeout_s);
  /// Sends `command` and returns the controller's answer line (without its newline). The error
  /// names the command; a timeout is kUnavailable.
  Expected<std::string> command(const std::string& command, double timeout_s);

 private:
  explicit DashboardClient(TcpStream stream) : stream_(std::move(stream)) {}
  Expected<std::string> readLine(double timeout_s);
  TcpStream stream_;
  std::string buffer_;
};

}  // namespace rfgrasp::drivers::ur
