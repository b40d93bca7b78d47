// RtdeClient against RtdeServer on loopback (ports picked by the system): negotiation, recipes,
// NOT_FOUND, IN_USE between two clients, the data stream both ways, and malformed packages in
// both directions.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <string>
#include <thread>

#include "evade/rtde/rtde_client.hpp"
#include "evade/rtde/rtde_server.hpp"

namespace {

using namespace evade::rtde;

// A server with a few variables, served from its own thread until destroyed.
class ServedServer {
 public:
  ServedServer() : server_(RtdeServer::Options{"127.0.0.1", 0, 500.0, {5, 11, 0, 7}}) {
    q_ = server_.add_output("actual_q", FieldType::kVector6d);
    mode_ = server_.add_output("robot_mode", FieldType::kInt32);
    cmd_ = server_.add_input("input_double_register_24", FieldType::kDouble);
    wd_ = server_.add_input("input_int_register_24", FieldType::kInt32);
    for (int j = 0; j < 6; ++j) server_.output(q_).real[j] = 0.5 * j;
    server_.output(mode_).integer[0] = 7;
    thread_ = std::thread([this] {
      uint64_t tick = 0;
      while (!stop_) {
        server_.poll(1);
        server_.publish(tick++);
        if (server_.input_updates(cmd_) > 0) last_cmd_ = server_.input(cmd_).real[0];
        refused_ = server_.refused_packages();
      }
    });
  }
  ~ServedServer() {
    stop_ = true;
    thread_.join();
  }
  uint16_t port() const { return server_.port(); }
  double last_cmd() const { return last_cmd_; }
  int refused() const { return refused_; }

 private:
  RtdeServer server_;
  int q_, mode_, cmd_, wd_;
  std::atomic<bool> stop_{false};
  std::atomic<double> last_cmd_{0.0};
  std::atomic<int> refused_{0};
  std::thread thread_;
};

TEST(RtdeClientServer, NegotiatesStreamsAndTakesInputs) {
  ServedServer s;
  RtdeClient c;
  c.connect("127.0.0.1", s.port(), 2000);
  c.negotiate_protocol();
  const ControllerVersion v = c.controller_version();
  EXPECT_EQ(v.major, 5u);
  EXPECT_EQ(v.build, 7u);
  const Recipe& out = c.setup_outputs(125.0, "actual_q,robot_mode");
  EXPECT_NE(out.id, 0);
  EXPECT_EQ(out.types[0], FieldType::kVector6d);
  EXPECT_EQ(out.types[1], FieldType::kInt32);
  const Recipe& in = c.setup_inputs("input_double_register_24,input_int_register_24");
  EXPECT_NE(in.id, 0);
  c.start();
  RecipeValues state;
  int packages = 0;
  RtdeError err;
  ASSERT_EQ(c.receive_state(2000, &state, &packages, &err), RtdeClient::Status::kOk) << err.message;
  EXPECT_GE(packages, 1);
  EXPECT_EQ(state.values[0].real[5], 2.5);
  EXPECT_EQ(state.values[1].integer[0], 7);
  RecipeValues cmd;
  cmd.recipe_id = in.id;
  cmd.values[0].real[0] = 1.25;
  cmd.values[1].integer[0] = 1;
  ASSERT_EQ(c.send_inputs(cmd, &err), RtdeClient::Status::kOk) << err.message;
  for (int i = 0; i < 200 && s.last_cmd() != 1.25; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(s.last_cmd(), 1.25);
  c.pause();
}

TEST(RtdeClientServer, UnknownVariableIsNotFound) {
  ServedServer s;
  RtdeClient c;
  c.connect("127.0.0.1", s.port(), 2000);
  c.negotiate_protocol();
  try {
    c.setup_outputs(500.0, "actual_q,actual_tcp_force_x");
    FAIL() << "accepted an unknown variable";
  } catch (const RtdeSetupError& e) {
    EXPECT_NE(std::string(e.what()).find("actual_tcp_force_x is NOT_FOUND"), std::string::npos)
        << e.what();
  }
  // An output frequency above the controller's 500 Hz is refused (recipe id 0).
  EXPECT_THROW(c.setup_outputs(1000.0, "actual_q"), RtdeSetupError);
}

TEST(RtdeClientServer, SecondClientGetsInUseUntilTheFirstLeaves) {
  ServedServer s;
  auto first = std::make_unique<RtdeClient>();
  first->connect("127.0.0.1", s.port(), 2000);
  first->negotiate_protocol();
  first->setup_inputs("input_int_register_24");
  RtdeClient second;
  second.connect("127.0.0.1", s.port(), 2000);
  second.negotiate_protocol();
  try {
    second.setup_inputs("input_double_register_24,input_int_register_24");
    FAIL() << "two clients hold the same input";
  } catch (const RtdeSetupError& e) {
    EXPECT_NE(std::string(e.what()).find("input_int_register_24 is IN_USE"), std::string::npos)
        << e.what();
  }
  first.reset();  // disconnects: its inputs are free again
  bool taken = false;
  for (int i = 0; i < 100 && !taken; ++i) {
    try {
      second.setup_inputs("input_int_register_24");
      taken = true;
    } catch (const RtdeSetupError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  EXPECT_TRUE(taken);
}

TEST(RtdeClientServer, ServerAnswersAMalformedPackageWithATextMessageAndCloses) {
  ServedServer s;
  Socket raw = tcp_connect("127.0.0.1", s.port(), 2000);
  const uint8_t bad[] = {0, 6, 'I', 'a', ',', ','};  // an empty variable name
  ASSERT_EQ(write_all(raw.fd(), bad, sizeof bad, 1000), IoStatus::kOk);
  PackageStream stream;
  Package p;
  RtdeError err;
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    if (!wait_readable(raw.fd(), 20)) continue;
    size_t n;
    if (read_some(raw.fd(), stream.write_space(), stream.write_capacity(), &n) != IoStatus::kOk)
      break;
    stream.commit(n);
    got = stream.next(&p, &err) == PackageStream::Next::kPackage;
  }
  ASSERT_TRUE(got);
  TextMessage m;
  ASSERT_TRUE(parse_text_message(p, &m, &err)) << err.message;
  EXPECT_EQ(m.level, static_cast<uint8_t>(TextLevel::kError));
  EXPECT_STREQ(m.message,
               "CONTROL_PACKAGE_SETUP_INPUTS: variable 2: empty name (at byte offset 5)");
  size_t n;
  IoStatus st = IoStatus::kWouldBlock;
  for (int i = 0; i < 100 && st == IoStatus::kWouldBlock; ++i) {
    wait_readable(raw.fd(), 20);
    st = read_some(raw.fd(), stream.write_space(), stream.write_capacity(), &n);
  }
  EXPECT_EQ(st, IoStatus::kClosed);
  for (int i = 0; i < 100 && s.refused() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(s.refused(), 1);
}

// A fake controller: answers each request with the bytes the test gives, then keeps quiet.
class FakeController {
 public:
  explicit FakeController(std::string reply)
      : listener_(tcp_listen("127.0.0.1", 0)), reply_(std::move(reply)) {
    thread_ = std::thread([this] {
      Socket c;
      while (!c.open() && !stop_) {
        wait_readable(listener_.fd(), 10);
        c = tcp_accept(listener_);
      }
      uint8_t buf[256];
      size_t n;
      while (!stop_) {
        if (!wait_readable(c.fd(), 10)) continue;
        if (read_some(c.fd(), buf, sizeof buf, &n) != IoStatus::kOk) break;
        write_all(c.fd(), reinterpret_cast<const uint8_t*>(reply_.data()), reply_.size(), 100);
      }
    });
  }
  ~FakeController() {
    stop_ = true;
    thread_.join();
  }
  uint16_t port() const { return local_port(listener_); }

 private:
  Socket listener_;
  std::string reply_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(RtdeClientServer, ClientRefusesMalformedAnswers) {
  {
    FakeController fake(std::string("\x00\x05V\x01\x00", 5));  // accepted byte + a trailing one
    RtdeClient c;
    c.connect("127.0.0.1", fake.port(), 2000);
    try {
      c.negotiate_protocol();
      FAIL();
    } catch (const RtdeSetupError& e) {
      EXPECT_NE(std::string(e.what()).find(
                    "REQUEST_PROTOCOL_VERSION: 1 bytes after the last field (at byte offset 4)"),
                std::string::npos)
          << e.what();
    }
  }
  {
    FakeController fake(std::string("\x00\x01V", 3));  // impossible size
    RtdeClient c;
    c.connect("127.0.0.1", fake.port(), 2000);
    try {
      c.negotiate_protocol();
      FAIL();
    } catch (const RtdeSetupError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot be re-synchronised"), std::string::npos)
          << e.what();
    }
  }
  {
    FakeController fake(std::string("\x00\x04V\x00", 4));  // refused
    RtdeClient c;
    c.connect("127.0.0.1", fake.port(), 2000);
    try {
      c.negotiate_protocol();
      FAIL();
    } catch (const RtdeSetupError& e) {
      EXPECT_NE(std::string(e.what()).find("refused RTDE protocol version 2"), std::string::npos)
          << e.what();
    }
  }
}

TEST(RtdeClientServer, UnreachableControllerIsNamed) {
  uint16_t port;
  {
    Socket l = tcp_listen("127.0.0.1", 0);
    port = local_port(l);
  }  // closed: nothing listens there now
  RtdeClient c;
  try {
    c.connect("127.0.0.1", port, 500);
    FAIL();
  } catch (const RtdeSetupError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect to 127.0.0.1:" + std::to_string(port)),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
