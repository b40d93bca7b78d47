// POSIX sockets for RTDE (TCP) and perception (UDP): an owning file descriptor and the few calls
// evade needs. Set-up calls (connect, listen, bind) throw std::runtime_error naming the address
// and the system's reason; the per-cycle calls (wait, read, write) return status codes and
// never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace evade {
namespace rtde {

class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket() { close(); }
  Socket(Socket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Socket& operator=(Socket&& o) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  int fd() const { return fd_; }
  bool open() const { return fd_ >= 0; }
  void close();

 private:
  int fd_ = -1;
};

// TCP connect to host:port within timeout_ms, TCP_NODELAY set, non-blocking afterwards.
// Throws "cannot connect to HOST:PORT: REASON" (refused, timed out, unknown host).
Socket tcp_connect(const std::string& host, uint16_t port, int timeout_ms);
// A listening TCP socket on address:port (port 0: the system picks; see local_port()).
Socket tcp_listen(const std::string& address, uint16_t port);
// Accepts one pending connection (non-blocking, TCP_NODELAY); an unopened Socket if none.
Socket tcp_accept(const Socket& listener);
// A UDP socket bound to address:port (port 0: the system picks), non-blocking.
Socket udp_bind(const std::string& address, uint16_t port);
// A UDP socket for sending to host:port (connected, non-blocking).
Socket udp_connect(const std::string& host, uint16_t port);
uint16_t local_port(const Socket& s);

enum class IoStatus { kOk, kWouldBlock, kClosed, kError };

// Waits until fd is readable or timeout_ms passes (< 0: forever). True if readable.
bool wait_readable(int fd, int timeout_ms);
// One non-blocking read; *n bytes read.
IoStatus read_some(int fd, uint8_t* buf, size_t cap, size_t* n);
// Writes all n bytes (a non-blocking socket may need several tries; gives up after timeout_ms).
IoStatus write_all(int fd, const uint8_t* data, size_t n, int timeout_ms);
// One datagram; kWouldBlock if none is queued.
IoStatus recv_datagram(int fd, uint8_t* buf, size_t cap, size_t* n);
IoStatus send_datagram(int fd, const uint8_t* data, size_t n);

}  // namespace rtde
}  // namespace evade
