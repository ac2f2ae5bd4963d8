#include "softjoint/protocol/slcan.hpp"
#include "softjoint/protocol/slcan_routing.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace softjoint::protocol::slcan {
namespace {

std::string encode(const CanFrame& f) {
  char buf[kMaxFrameChars];
  std::size_t n = 0;
  EXPECT_EQ(encode_frame(f, buf, sizeof buf, &n), Status::kOk);
  return std::string(buf, n);
}

Status parse(const std::string& s, Line* line) { return parse_line(s.data(), s.size(), line); }

TEST(Slcan, EncodesTheLawicelFrameFormat) {
  CanFrame f;
  f.id = 0x2A5;
  f.dlc = 3;
  f.data[0] = 0x00;
  f.data[1] = 0xAB;
  f.data[2] = 0x7F;
  EXPECT_EQ(encode(f), "t2A53" "00AB7F" "\r");
  f.id = 0x001;
  f.dlc = 0;
  EXPECT_EQ(encode(f), "t0010\r");
  f.id = 0x7FF;
  f.dlc = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0x11 * i);
  EXPECT_EQ(encode(f), "t7FF80011223344556677\r");
}

TEST(Slcan, EncodeRefusesWhatCannotBeWritten) {
  char buf[kMaxFrameChars];
  std::size_t n = 99;
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(encode_frame(f, buf, sizeof buf, &n), Status::kBadId);
  f.id = 0x100;
  f.dlc = 9;
  EXPECT_EQ(encode_frame(f, buf, sizeof buf, &n), Status::kBadDlc);
  f.dlc = 8;
  EXPECT_EQ(encode_frame(f, buf, 21, &n), Status::kBufferTooSmall);  // needs 22
  EXPECT_EQ(encode_frame(f, nullptr, 64, &n), Status::kBufferTooSmall);
  EXPECT_EQ(n, 99u);  // untouched on failure
}

TEST(Slcan, EveryFrameRoundTrips) {
  for (uint32_t id : {0x001u, 0x123u, 0x3E5u, 0x7FFu}) {
    for (int dlc = 0; dlc <= 8; ++dlc) {
      CanFrame f;
      f.id = id;
      f.dlc = static_cast<uint8_t>(dlc);
      for (int i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(id * 7u + static_cast<uint32_t>(i) * 37u);
      const std::string s = encode(f);
      ASSERT_EQ(s.back(), '\r');
      Line line;
      ASSERT_EQ(parse(s.substr(0, s.size() - 1), &line), Status::kOk) << s;
      ASSERT_EQ(line.kind, LineKind::kFrame);
      EXPECT_EQ(line.frame.id, id);
      EXPECT_EQ(line.frame.dlc, dlc);
      EXPECT_EQ(std::memcmp(line.frame.data, f.data, static_cast<std::size_t>(dlc)), 0);
    }
  }
}

TEST(Slcan, ParsesLowerCaseHex) {
  Line line;
  ASSERT_EQ(parse("t7ff2abcd", &line), Status::kOk);
  EXPECT_EQ(line.frame.id, 0x7FFu);
  EXPECT_EQ(line.frame.data[0], 0xAB);
  EXPECT_EQ(line.frame.data[1], 0xCD);
}

TEST(Slcan, CommandsCarryTheirArgument) {
  Line line;
  const std::string s6 = "S6";  // the argument points into the parsed text: keep it alive
  ASSERT_EQ(parse(s6, &line), Status::kOk);
  EXPECT_EQ(line.kind, LineKind::kCommand);
  EXPECT_EQ(line.command, 'S');
  ASSERT_EQ(line.argument_length, 1u);
  EXPECT_EQ(line.argument[0], '6');
  ASSERT_EQ(parse("V", &line), Status::kOk);
  EXPECT_EQ(line.command, 'V');
  EXPECT_EQ(line.argument_length, 0u);
}

TEST(Slcan, MalformedLinesGetAStatusAndLeaveTheOutputAlone) {
  Line line;
  line.command = '?';
  EXPECT_EQ(parse("", &line), Status::kEmpty);
  EXPECT_EQ(parse("t12", &line), Status::kBadLength);
  EXPECT_EQ(parse("tG0010", &line), Status::kBadId);
  EXPECT_EQ(parse("t8000", &line), Status::kBadId);          // above 0x7FF
  EXPECT_EQ(parse("t1009", &line), Status::kBadDlc);
  EXPECT_EQ(parse("t100x", &line), Status::kBadDlc);
  EXPECT_EQ(parse("t1002AB", &line), Status::kBadLength);    // DLC 2, one byte
  EXPECT_EQ(parse("t1001ABCD", &line), Status::kBadLength);  // DLC 1, two bytes
  EXPECT_EQ(parse("t1001AZ", &line), Status::kBadHex);
  EXPECT_EQ(parse("T123456781AB", &line), Status::kUnsupported);
  EXPECT_EQ(parse("r1230", &line), Status::kUnsupported);
  EXPECT_EQ(parse("R123456780", &line), Status::kUnsupported);
  EXPECT_EQ(parse(std::string(kMaxLineLength + 1, 't'), &line), Status::kLineTooLong);
  EXPECT_EQ(parse_line(nullptr, 5, &line), Status::kEmpty);
  EXPECT_EQ(line.command, '?');
  EXPECT_STREQ(to_string(Status::kBadHex), "bad hex digit in the data");
}

TEST(Slcan, AssemblerSplitsLinesAndSkipsLineFeeds) {
  LineAssembler a;
  const std::string stream = "t1231AA\r\nV\r\a";
  std::string lines;
  int errors = 0;
  for (char c : stream) {
    if (a.push(c)) {
      lines += std::string(a.text(), a.length()) + "|";
      if (a.error_reply()) ++errors;
    }
  }
  EXPECT_EQ(lines, "t1231AA|V||");
  EXPECT_EQ(errors, 1);
}

TEST(Slcan, AssemblerDropsAnOverlongLineWholeAndRecovers) {
  LineAssembler a;
  int completed = 0;
  for (std::size_t i = 0; i < 3 * kMaxLineLength; ++i) completed += a.push('A') ? 1 : 0;
  EXPECT_EQ(completed, 0);
  ASSERT_TRUE(a.push('\r'));
  EXPECT_TRUE(a.overflowed());
  EXPECT_EQ(a.length(), 0u);
  for (char c : std::string("t0010")) a.push(c);
  ASSERT_TRUE(a.push('\r'));
  EXPECT_FALSE(a.overflowed());
  EXPECT_EQ(std::string(a.text(), a.length()), "t0010");
}

TEST(SlcanRouting, PlantIoCommandsGoToThePlantBusWhateverTheNode) {
  for (uint8_t node : {uint8_t{1}, uint8_t{7}, uint8_t{55}}) {
    EXPECT_TRUE(is_plant_io_frame(make_id(node, ValveCommand::kCommand)));
    EXPECT_TRUE(is_plant_io_frame(make_id(node, PressureSample::kCommand)));
    EXPECT_TRUE(is_plant_io_frame(make_id(node, ImuAccel::kCommand)));
    EXPECT_TRUE(is_plant_io_frame(make_id(node, ImuGyro::kCommand)));
    EXPECT_TRUE(is_plant_io_frame(make_id(node, LockstepTick::kCommand)));
    EXPECT_FALSE(is_plant_io_frame(make_id(node, Heartbeat::kCommand)));
    EXPECT_FALSE(is_plant_io_frame(make_id(node, Setpoint::kCommand)));
    EXPECT_FALSE(is_plant_io_frame(make_id(node, ParamRequest::kCommand)));
    EXPECT_TRUE(is_lockstep_tick_frame(make_id(node, LockstepTick::kCommand)));
    EXPECT_FALSE(is_lockstep_tick_frame(make_id(node, ImuGyro::kCommand)));
  }
}

}  // namespace
}  // namespace softjoint::protocol::slcan
