#pragma once
// A small TCP server on POSIX sockets for the emulator's interfaces: one I/O thread polls the
// listening sockets and every connection; other threads queue bytes with send() and never
// touch a socket, so a slow or stalled client cannot block them.

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::sim {

class SocketServer {
 public:
  /// Called on the I/O thread, with no lock held (handlers may call send() and close()).
  struct Handlers {
    /// A client connected to listener `listener` (its index in the ports given to create()).
    std::function<void(int conn, std::size_t listener)> on_connect;
    /// Bytes arrived: `buffer` holds everything unconsumed; erase what was handled.
    std::function<void(int conn, std::string& buffer)> on_data;
    std::function<void(int conn)> on_disconnect;
  };

  /// Binds and listens on `host` (IPv4 address or name) at each port (0: an ephemeral one).
  /// Errors name the interface (`name`), host and port (e.g. a port already in use).
  static Expected<std::unique_ptr<SocketServer>> create(const std::string& name,
                                                        const std::string& host,
                                                        const std::vector<int>& ports);
  ~SocketServer();
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  void start(Handlers handlers);
  void stop();

  /// The port listener `listener` is bound to.
  [[nodiscard]] int port(std::size_t listener) const;

  /// Queues bytes for a connection, written in order; false when the connection is gone.
  bool send(int conn, std::string bytes);
  /// Holds bytes until releaseDue() is called with a time at or after `due_s` (a slow
  /// controller's replies, timed in controller time).
  void sendAt(int conn, std::string bytes, double due_s);
  /// Queues the held bytes whose time has come (the control loop calls it every cycle).
  void releaseDue(double now_s);
  /// Queues bytes unless more than `max_pending` are already waiting (a client that does not
  /// read loses these, as the controller skips packages); false when dropped.
  bool sendIfRoom(int conn, std::string bytes, std::size_t max_pending);
  /// Closes a connection once what is queued for it has been written.
  void closeAfterFlush(int conn);
  /// Closes every connection at once (queued bytes are dropped); listeners stay open.
  void closeAll();
  [[nodiscard]] std::vector<int> connections() const;

 private:
  struct Chunk {
    std::string bytes;
    std::size_t offset = 0;
  };
  struct Held {
    int conn = 0;
    double due_s = 0.0;
    std::string bytes;
  };
  struct Connection {
    int fd = -1;
    std::size_t listener = 0;
    std::string in;  // I/O thread only
    std::deque<Chunk> out;
    std::size_t pending = 0;
    bool close_after_flush = false;
    bool dead = false;
  };

  SocketServer(std::string name, std::vector<int> listen_fds);
  void threadMain();
  void wake();
  void acceptAll(std::size_t listener);
  /// Reads what the connection has (marking it dead when it closed or failed); true when
  /// bytes arrived.
  bool readFrom(int conn, std::string& buffer);
  void flush();
  /// Removes dead connections; their ids, for on_disconnect.
  std::vector<int> reap();

  std::string name_;
  std::vector<int> listen_fds_;
  std::vector<int> ports_;
  int wake_fd_ = -1;
  Handlers handlers_;
  std::thread thread_;
  bool stop_ = false;
  mutable std::mutex mutex_;
  std::map<int, Connection> conns_;
  std::deque<Held> held_;
  int next_id_ = 1;
};

}  // namespace rfgrasp::sim
