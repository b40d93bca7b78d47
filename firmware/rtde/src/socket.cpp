#include "evade/rtde/socket.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace evade {
namespace rtde {

namespace {

std::string endpoint(const std::string& host, uint16_t port) {
  return host + ":" + std::to_string(port);
}

void set_nonblocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
}

void set_nodelay(int fd) {
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

sockaddr_in resolve(const std::string& host, uint16_t port, const char* what) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || !res)
    throw std::runtime_error(std::string(what) + " " + endpoint(host, port) + ": unknown host (" +
                             gai_strerror(rc) + ")");
  sockaddr_in addr;
  std::memcpy(&addr, res->ai_addr, sizeof addr);
  freeaddrinfo(res);
  addr.sin_port = htons(port);
  return addr;
}

[[noreturn]] void throw_errno(const std::string& what, int err) {
  throw std::runtime_error(what + ": " + std::strerror(err));
}

}  // namespace

Socket& Socket::operator=(Socket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Socket tcp_connect(const std::string& host, uint16_t port, int timeout_ms) {
  const std::string what = "cannot connect to " + endpoint(host, port);
  const sockaddr_in addr = resolve(host, port, "cannot connect to");
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.open()) throw_errno(what, errno);
  set_nonblocking(s.fd());
  if (::connect(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) throw_errno(what, errno);
    pollfd p{s.fd(), POLLOUT, 0};
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc == 0)
      throw std::runtime_error(what + ": no answer within " + std::to_string(timeout_ms) + " ms");
    if (rc < 0) throw_errno(what, errno);
    int err = 0;
    socklen_t len = sizeof err;
    getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) throw_errno(what, err);
  }
  set_nodelay(s.fd());
  return s;
}

Socket tcp_listen(const std::string& address, uint16_t port) {
  const std::string what = "cannot listen on " + endpoint(address, port);
  const sockaddr_in addr = resolve(address, port, "cannot listen on");
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.open()) throw_errno(what, errno);
  int one = 1;
  setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw_errno(what, errno);
  if (::listen(s.fd(), 8) != 0) throw_errno(what, errno);
  set_nonblocking(s.fd());
  return s;
}

Socket tcp_accept(const Socket& listener) {
  const int fd = ::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return Socket();
  set_nodelay(fd);
  return Socket(fd);
}

Socket udp_bind(const std::string& address, uint16_t port) {
  const std::string what = "cannot bind UDP " + endpoint(address, port);
  const sockaddr_in addr = resolve(address, port, "cannot bind UDP");
  Socket s(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!s.open()) throw_errno(what, errno);
  if (::bind(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw_errno(what, errno);
  return s;
}

Socket udp_connect(const std::string& host, uint16_t port) {
  const std::string what = "cannot address UDP " + endpoint(host, port);
  const sockaddr_in addr = resolve(host, port, "cannot address UDP");
  Socket s(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!s.open()) throw_errno(what, errno);
  if (::connect(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw_errno(what, errno);
  return s;
}

uint16_t local_port(const Socket& s) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  getsockname(s.fd(), reinterpret_cast<sockaddr*>(&addr), &len);
  return ntohs(addr.sin_port);
}

bool wait_readable(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  while (true) {
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0 && errno == EINTR) continue;
    return rc > 0;
  }
}

IoStatus read_some(int fd, uint8_t* buf, size_t cap, size_t* n) {
  *n = 0;
  while (true) {
    const ssize_t r = ::recv(fd, buf, cap, 0);
    if (r > 0) {
      *n = static_cast<size_t>(r);
      return IoStatus::kOk;
    }
    if (r == 0) return IoStatus::kClosed;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoStatus::kWouldBlock;
    return errno == ECONNRESET ? IoStatus::kClosed : IoStatus::kError;
  }
}

IoStatus write_all(int fd, const uint8_t* data, size_t n, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::send(fd, data + done, n - done, MSG_NOSIGNAL);
    if (w > 0) {
      done += static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) return IoStatus::kWouldBlock;
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(left));
      continue;
    }
    return (errno == EPIPE || errno == ECONNRESET) ? IoStatus::kClosed : IoStatus::kError;
  }
  return IoStatus::kOk;
}

IoStatus recv_datagram(int fd, uint8_t* buf, size_t cap, size_t* n) {
  *n = 0;
  while (true) {
    // MSG_TRUNC: the datagram's real length, so an oversized one is refused, not cut.
    const ssize_t r = ::recv(fd, buf, cap, MSG_TRUNC);
    if (r >= 0) {
      *n = static_cast<size_t>(r);
      return IoStatus::kOk;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoStatus::kWouldBlock;
    return IoStatus::kError;
  }
}

IoStatus send_datagram(int fd, const uint8_t* data, size_t n) {
  const ssize_t w = ::send(fd, data, n, 0);
  if (w == static_cast<ssize_t>(n)) return IoStatus::kOk;
  if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return IoStatus::kWouldBlock;
  return IoStatus::kError;
}

}  // namespace rtde
}  // namespace evade
