// The RTDE codec and package parsers (firmware/rtde): round trips, and a refusal that names the
// field and byte offset for each way a package can be wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "evade/rtde/big_endian.hpp"
#include "evade/rtde/package_stream.hpp"
#include "evade/rtde/perception_packet.hpp"
#include "evade/rtde/rtde_package.hpp"

namespace {

using namespace evade::rtde;

Package parsed(const uint8_t* data, size_t n) {
  Package p;
  RtdeError err;
  EXPECT_TRUE(parse_package(data, n, &p, &err)) << err.message;
  return p;
}

VariableList names_of(const char* text) {
  VariableList v;
  RtdeError err;
  EXPECT_TRUE(parse_variable_names(text, std::strlen(text), "test", 0, &v, &err)) << err.message;
  return v;
}

TEST(BigEndian, WritesNetworkOrderAndReadsItBack) {
  uint8_t buf[32];
  BeWriter w(buf, sizeof buf);
  w.u16(0x0102);
  w.u32(0x03040506u);
  w.i32(-2);
  w.f64(1.0);
  ASSERT_FALSE(w.overflow());
  const uint8_t expected[] = {1,    2,    3,    4, 5, 6, 0xff, 0xff, 0xff,
                              0xfe, 0x3f, 0xf0, 0, 0, 0, 0,    0,    0};
  ASSERT_EQ(w.size(), sizeof expected);
  EXPECT_EQ(std::memcmp(buf, expected, sizeof expected), 0);
  BeReader r(buf, w.size());
  uint16_t a;
  uint32_t b;
  int32_t c;
  double d;
  ASSERT_TRUE(r.u16(&a) && r.u32(&b) && r.i32(&c) && r.f64(&d));
  EXPECT_EQ(a, 0x0102);
  EXPECT_EQ(b, 0x03040506u);
  EXPECT_EQ(c, -2);
  EXPECT_EQ(d, 1.0);
  EXPECT_FALSE(r.u8(reinterpret_cast<uint8_t*>(&a)));  // past the end: refused, cursor kept
  EXPECT_EQ(r.offset(), w.size());
}

TEST(BigEndian, WriterStopsAtCapacity) {
  uint8_t buf[5];
  BeWriter w(buf, sizeof buf);
  w.u32(1);
  w.u16(2);  // does not fit
  EXPECT_TRUE(w.overflow());
  w.u8(3);  // nothing more after an overflow
  EXPECT_EQ(w.size(), 4u);
}

TEST(RtdePackage, HeaderSizeMustMatch) {
  uint8_t buf[16];
  const size_t n = write_protocol_version_request(buf, sizeof buf, 2);
  ASSERT_EQ(n, 5u);
  EXPECT_EQ(buf[0], 0);
  EXPECT_EQ(buf[1], 5);
  EXPECT_EQ(buf[2], 'V');
  Package p;
  RtdeError err;
  EXPECT_FALSE(parse_package(buf, 2, &p, &err));
  EXPECT_NE(std::string(err.message).find("3-byte header"), std::string::npos) << err.message;
  EXPECT_FALSE(parse_package(buf, 4, &p, &err));
  EXPECT_STREQ(err.message,
               "REQUEST_PROTOCOL_VERSION: size: declared 5, but the package has 4 bytes (at byte "
               "offset 0)");
  buf[0] = 0x20;  // 8197 > the limit
  EXPECT_FALSE(parse_package(buf, 5, &p, &err));
  EXPECT_NE(std::string(err.message).find("over the limit of 4096"), std::string::npos);
}

TEST(RtdePackage, ProtocolVersionRoundTripAndTruncation) {
  uint8_t buf[16];
  const size_t n = write_protocol_version_request(buf, sizeof buf, 2);
  uint16_t v = 0;
  RtdeError err;
  ASSERT_TRUE(parse_protocol_version_request(parsed(buf, n), &v, &err)) << err.message;
  EXPECT_EQ(v, 2);
  const uint8_t short_v[] = {0, 4, 'V', 0};
  EXPECT_FALSE(parse_protocol_version_request(parsed(short_v, 4), &v, &err));
  EXPECT_STREQ(err.message,
               "REQUEST_PROTOCOL_VERSION: protocol version: package ends 1 bytes into the 2-byte "
               "field (at byte offset 3)");
  const uint8_t long_v[] = {0, 6, 'V', 0, 2, 9};
  EXPECT_FALSE(parse_protocol_version_request(parsed(long_v, 6), &v, &err));
  EXPECT_STREQ(err.message,
               "REQUEST_PROTOCOL_VERSION: 1 bytes after the last field (at byte offset 5)");
}

TEST(RtdePackage, AcceptedIsZeroOrOne) {
  uint8_t buf[8];
  bool a = false;
  RtdeError err;
  ASSERT_TRUE(parse_accepted(
      parsed(buf, write_accepted(buf, sizeof buf, PackageType::kStart, true)), &a, &err));
  EXPECT_TRUE(a);
  const uint8_t two[] = {0, 4, 'S', 2};
  EXPECT_FALSE(parse_accepted(parsed(two, 4), &a, &err));
  EXPECT_STREQ(err.message,
               "CONTROL_PACKAGE_START: accepted: 2, expected 0 or 1 (at byte offset 3)");
  const uint8_t wrong_type[] = {0, 4, 'U', 1};
  EXPECT_FALSE(parse_accepted(parsed(wrong_type, 4), &a, &err));
}

TEST(RtdePackage, ControllerVersionAndTextMessage) {
  uint8_t buf[600];
  ControllerVersion v{5, 11, 2, 1234}, back;
  RtdeError err;
  ASSERT_TRUE(parse_controller_version(parsed(buf, write_controller_version(buf, sizeof buf, v)),
                                       &back, &err));
  EXPECT_EQ(back.major, 5u);
  EXPECT_EQ(back.build, 1234u);
  const size_t n = write_text_message(buf, sizeof buf, "hello", "evade", TextLevel::kWarning);
  TextMessage m;
  ASSERT_TRUE(parse_text_message(parsed(buf, n), &m, &err)) << err.message;
  EXPECT_STREQ(m.message, "hello");
  EXPECT_STREQ(m.source, "evade");
  EXPECT_EQ(m.level, 2);
  buf[1] = 6;  // size 6: message length 5 with one byte of it
  EXPECT_FALSE(parse_text_message(parsed(buf, 6), &m, &err));
  EXPECT_STREQ(err.message,
               "TEXT_MESSAGE: message: length 5, but only 2 bytes follow (at byte offset 4)");
  const std::string big(256, 'x');
  EXPECT_EQ(write_text_message(buf, sizeof buf, big.c_str(), "", TextLevel::kInfo), 0u);
}

TEST(RtdePackage, VariableNamesAreChecked) {
  VariableList v;
  RtdeError err;
  EXPECT_TRUE(parse_variable_names("actual_q,timestamp", 18, "x", 0, &v, &err));
  EXPECT_EQ(v.count, 2);
  EXPECT_STREQ(v.names[1], "timestamp");
  EXPECT_FALSE(parse_variable_names("a,,b", 4, "x", 10, &v, &err));
  EXPECT_STREQ(err.message, "x: variable 2: empty name (at byte offset 12)");
  EXPECT_FALSE(parse_variable_names("a,b c", 5, "x", 0, &v, &err));
  EXPECT_STREQ(err.message,
               "x: variable 2: byte 0x20 is not a letter, digit or '_' (at byte offset 3)");
  const std::string long_name(49, 'a');
  EXPECT_FALSE(parse_variable_names(long_name.data(), long_name.size(), "x", 0, &v, &err));
  std::string many;
  for (int i = 0; i < 33; ++i) many += (i ? ",v" : "v") + std::to_string(i);
  EXPECT_FALSE(parse_variable_names(many.data(), many.size(), "x", 0, &v, &err));
  EXPECT_NE(std::string(err.message).find("more than 32 variables"), std::string::npos);
}

TEST(RtdePackage, SetupRequestsRoundTrip) {
  uint8_t buf[512];
  const VariableList names = names_of("timestamp,actual_q,robot_mode");
  double f = 0;
  VariableList back;
  RtdeError err;
  ASSERT_TRUE(parse_setup_outputs_request(
      parsed(buf, write_setup_outputs_request(buf, sizeof buf, 500.0, names)), &f, &back, &err))
      << err.message;
  EXPECT_EQ(f, 500.0);
  EXPECT_EQ(back.count, 3);
  EXPECT_STREQ(back.names[2], "robot_mode");
  // A NaN frequency is refused at the frequency's offset.
  write_setup_outputs_request(buf, sizeof buf, std::nan(""), names);
  EXPECT_FALSE(parse_setup_outputs_request(parsed(buf, (buf[0] << 8) | buf[1]), &f, &back, &err));
  EXPECT_NE(std::string(err.message).find("frequency: nan Hz"), std::string::npos) << err.message;
  ASSERT_TRUE(parse_setup_inputs_request(
      parsed(buf, write_setup_inputs_request(buf, sizeof buf, names)), &back, &err));
  EXPECT_EQ(back.count, 3);
}

TEST(RtdePackage, SetupReplyWithNotFoundAndInUse) {
  uint8_t buf[512];
  Recipe r;
  r.variables = names_of("actual_q,bogus,input_int_register_24");
  r.id = 3;
  r.types[0] = FieldType::kVector6d;
  r.types[1] = FieldType::kNotFound;
  r.types[2] = FieldType::kInUse;
  const size_t n = write_setup_reply(buf, sizeof buf, PackageType::kSetupInputs, r);
  Recipe back;
  back.variables = r.variables;
  RtdeError err;
  ASSERT_TRUE(parse_setup_reply(parsed(buf, n), &back, &err)) << err.message;
  EXPECT_EQ(back.id, 3);
  EXPECT_EQ(back.types[1], FieldType::kNotFound);
  EXPECT_EQ(back.types[2], FieldType::kInUse);
  EXPECT_EQ(back.payload_bytes, 48u);
  // One type too few, and an unknown type name.
  Recipe four;
  four.variables = names_of("a,b,c,d");
  EXPECT_FALSE(parse_setup_reply(parsed(buf, n), &four, &err));
  EXPECT_NE(std::string(err.message).find("3 given for the 4 variables"), std::string::npos);
  const char bad[] =
      "\x00\x0e"
      "O\x01"
      "DOUBLE,FLT";
  Recipe two;
  two.variables = names_of("a,b");
  EXPECT_FALSE(parse_setup_reply(parsed(reinterpret_cast<const uint8_t*>(bad), 14), &two, &err));
  EXPECT_STREQ(err.message,
               "CONTROL_PACKAGE_SETUP_OUTPUTS: type of variable 2 ('b'): not an RTDE type name "
               "(at byte offset 11)");
}

Recipe state_recipe() {
  Recipe r;
  r.id = 1;
  r.variables = names_of("timestamp,actual_q,robot_mode,runtime_state,flag,bits");
  const FieldType types[] = {FieldType::kDouble, FieldType::kVector6d, FieldType::kInt32,
                             FieldType::kUint32, FieldType::kBool,     FieldType::kUint64};
  for (int i = 0; i < 6; ++i) {
    r.types[i] = types[i];
    r.payload_bytes += field_bytes(types[i]);
  }
  return r;
}

TEST(RtdePackage, DataPackageRoundTrip) {
  const Recipe r = state_recipe();
  RecipeValues v;
  v.values[0].real[0] = 12.5;
  for (int j = 0; j < 6; ++j) v.values[1].real[j] = -0.1 * j;
  v.values[2].integer[0] = -7;
  v.values[3].integer[0] = 4000000000ll;
  v.values[4].integer[0] = 1;
  v.values[5].integer[0] = static_cast<int64_t>(0xfedcba9876543210ull);
  uint8_t buf[512];
  const size_t n = write_data_package(buf, sizeof buf, r, v);
  ASSERT_EQ(n, 3 + 1 + r.payload_bytes);
  RecipeValues back;
  RtdeError err;
  ASSERT_TRUE(parse_data_package(parsed(buf, n), r, &back, &err)) << err.message;
  EXPECT_EQ(back.values[0].real[0], 12.5);
  EXPECT_EQ(back.values[1].real[5], -0.5);
  EXPECT_EQ(back.values[2].integer[0], -7);
  EXPECT_EQ(back.values[3].integer[0], 4000000000ll);
  EXPECT_EQ(static_cast<uint64_t>(back.values[5].integer[0]), 0xfedcba9876543210ull);
}

TEST(RtdePackage, DataPackageRefusals) {
  const Recipe r = state_recipe();
  RecipeValues v;
  uint8_t buf[512];
  const size_t n = write_data_package(buf, sizeof buf, r, v);
  RecipeValues back;
  RtdeError err;
  Recipe other = r;
  other.id = 2;
  EXPECT_FALSE(parse_data_package(parsed(buf, n), other, &back, &err));
  EXPECT_STREQ(err.message, "DATA_PACKAGE: recipe id: 1, expected 2 (at byte offset 3)");
  buf[1] = static_cast<uint8_t>(n - 1);  // one byte short
  EXPECT_FALSE(parse_data_package(parsed(buf, n - 1), r, &back, &err));
  EXPECT_NE(std::string(err.message).find("72 bytes of values, recipe 1 has 73"), std::string::npos)
      << err.message;
  buf[1] = static_cast<uint8_t>(n);
  buf[3 + 1 + 8 + 48 + 4 + 4] = 2;  // the BOOL
  EXPECT_FALSE(parse_data_package(parsed(buf, n), r, &back, &err));
  EXPECT_STREQ(err.message, "DATA_PACKAGE: variable 5 ('flag'): BOOL byte 2 (at byte offset 68)");
}

TEST(PackageStream, ReassemblesPackagesFromAnyChunking) {
  uint8_t wire[64];
  size_t n = write_protocol_version_request(wire, sizeof wire, 2);
  n += write_empty(wire + n, sizeof wire - n, PackageType::kStart);
  n += write_accepted(wire + n, sizeof wire - n, PackageType::kPause, false);
  for (size_t chunk = 1; chunk <= n; ++chunk) {
    PackageStream s;
    int packages = 0;
    for (size_t at = 0; at < n; at += chunk) {
      const size_t k = std::min(chunk, n - at);
      std::memcpy(s.write_space(), wire + at, k);
      s.commit(k);
      Package p;
      RtdeError err;
      while (s.next(&p, &err) == PackageStream::Next::kPackage) ++packages;
    }
    EXPECT_EQ(packages, 3) << "chunk " << chunk;
  }
}

TEST(PackageStream, ImpossibleSizeIsAnError) {
  PackageStream s;
  const uint8_t bad[] = {0, 1, 'V'};
  std::memcpy(s.write_space(), bad, 3);
  s.commit(3);
  Package p;
  RtdeError err;
  EXPECT_EQ(s.next(&p, &err), PackageStream::Next::kError);
  EXPECT_NE(std::string(err.message).find("declared 1 (valid: 3..4096)"), std::string::npos);
}

TEST(PerceptionPacket, RoundTripAndRefusals) {
  PerceptionPacket p;
  p.sequence = 77;
  p.capture_time_ns = 1234567890123ull;
  p.centre[0] = 0.5;
  p.centre[1] = -0.25;
  p.centre[2] = 0.3;
  p.radius = 0.06;
  uint8_t buf[kPerceptionPacketBytes];
  ASSERT_EQ(write_perception_packet(buf, sizeof buf, p), kPerceptionPacketBytes);
  PerceptionPacket back;
  RtdeError err;
  ASSERT_TRUE(parse_perception_packet(buf, sizeof buf, &back, &err)) << err.message;
  EXPECT_EQ(back.sequence, 77u);
  EXPECT_EQ(back.capture_time_ns, 1234567890123ull);
  EXPECT_EQ(back.centre[1], -0.25);
  EXPECT_FALSE(parse_perception_packet(buf, 55, &back, &err));
  EXPECT_STREQ(err.message,
               "perception packet: size: datagram of 55 bytes, expected 56 (at byte offset 0)");
  uint8_t bad[kPerceptionPacketBytes];
  std::memcpy(bad, buf, sizeof bad);
  bad[5] = 2;
  EXPECT_FALSE(parse_perception_packet(bad, sizeof bad, &back, &err));
  EXPECT_STREQ(err.message, "perception packet: version: 2, expected 1 (at byte offset 4)");
  PerceptionPacket nan = p;
  nan.centre[2] = std::nan("");
  write_perception_packet(bad, sizeof bad, nan);
  EXPECT_FALSE(parse_perception_packet(bad, sizeof bad, &back, &err));
  EXPECT_NE(std::string(err.message).find("centre z: nan m"), std::string::npos);
  EXPECT_EQ(err.offset, 40u);
  PerceptionPacket big = p;
  big.radius = 0;
  write_perception_packet(bad, sizeof bad, big);
  EXPECT_FALSE(parse_perception_packet(bad, sizeof bad, &back, &err));
  EXPECT_EQ(err.offset, 48u);
}

}  // namespace
