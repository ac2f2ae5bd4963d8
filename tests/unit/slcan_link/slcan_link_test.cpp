// The plant node's SLCAN stream transport against a TCP peer played by the test (the emulated board's side).
#include "slcan_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>
#include <thread>

#include "softjoint/protocol/messages.hpp"

namespace softjoint::nodes {
namespace {

namespace proto = protocol;

class Peer {
 public:
  Peer() {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t n = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &n);
    port_ = ntohs(a.sin_port);
    ::listen(listen_fd_, 1);
  }
  ~Peer() {
    if (fd_ >= 0) ::close(fd_);
    ::close(listen_fd_);
  }
  std::string endpoint() const { return "tcp:127.0.0.1:" + std::to_string(port_); }
  void accept() { fd_ = ::accept(listen_fd_, nullptr, nullptr); }
  void send(const std::string& s) { ASSERT_EQ(::send(fd_, s.data(), s.size(), 0), static_cast<ssize_t>(s.size())); }
  // Reads until `n` bytes arrived.
  std::string read(size_t n) {
    std::string out;
    char buf[256];
    while (out.size() < n) {
      const ssize_t r = ::recv(fd_, buf, sizeof buf, 0);
      if (r <= 0) break;
      out.append(buf, static_cast<size_t>(r));
    }
    return out;
  }
  void hang_up() {
    ::close(fd_);
    fd_ = -1;
  }

 private:
  int listen_fd_ = -1;
  int fd_ = -1;
  int port_ = 0;
};

std::string line_of(const proto::CanFrame& f) {
  char buf[proto::slcan::kMaxFrameChars];
  size_t n = 0;
  EXPECT_EQ(proto::slcan::encode_frame(f, buf, sizeof buf, &n), proto::slcan::Status::kOk);
  return std::string(buf, n);
}

template <typename M>
proto::CanFrame frame(const M& m) {
  proto::CanFrame f;
  EXPECT_EQ(proto::encode(1, m, &f), proto::EncodeStatus::kOk);
  return f;
}

TEST(SlcanLink, RefusesABadEndpoint) {
  SlcanLink link;
  std::string error;
  EXPECT_FALSE(link.connect("serial:/dev/ttyS0", 0.1, &error));
  EXPECT_NE(error.find("tcp:HOST:PORT"), std::string::npos);
  EXPECT_FALSE(link.connect("tcp:127.0.0.1", 0.1, &error));
  EXPECT_EQ(link.system_bus()->send(proto::CanFrame{}, 0), hal::CanStatus::kNotOpen);
}

TEST(SlcanLink, OpensTheChannelSplitsTheBusesAndClosesTheChannel) {
  Peer peer;
  SlcanLink link;
  std::string error;
  std::thread accept([&] { peer.accept(); });
  ASSERT_TRUE(link.connect(peer.endpoint(), 2.0, &error)) << error;
  accept.join();
  EXPECT_EQ(peer.read(2), "O\r");

  const proto::CanFrame heartbeat = frame(proto::Heartbeat{});
  const proto::CanFrame valve = frame(proto::ValveCommand{});
  // Replies and a line that is not a frame are dropped and counted; frames go to their bus.
  peer.send("\r\a" + line_of(heartbeat) + "z\r" + line_of(valve) + "tXYZ0\r");
  proto::CanFrame got;
  ASSERT_EQ(link.plant_bus()->receive(&got, nullptr, 2000000000), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, valve.id);
  ASSERT_EQ(link.system_bus()->receive(&got, nullptr, 1000000000), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, heartbeat.id);
  EXPECT_EQ(link.system_bus()->receive(&got, nullptr, 0), hal::CanStatus::kTimeout);
  EXPECT_EQ(link.stats().frames_received, 2u);
  EXPECT_EQ(link.stats().replies, 1u);
  EXPECT_EQ(link.stats().error_replies, 1u);
  EXPECT_EQ(link.stats().bad_lines, 2u);

  // Sending writes the frame's line; the system view sees its own frames, the plant view does not.
  const proto::CanFrame setpoint = frame(proto::Setpoint{});
  ASSERT_EQ(link.system_bus()->send(setpoint, 1000000000), hal::CanStatus::kOk);
  ASSERT_EQ(link.plant_bus()->send(valve, 1000000000), hal::CanStatus::kOk);
  EXPECT_EQ(peer.read(2 * 22), line_of(setpoint) + line_of(valve));
  ASSERT_EQ(link.system_bus()->receive(&got, nullptr, 0), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, setpoint.id);
  EXPECT_EQ(link.plant_bus()->receive(&got, nullptr, 0), hal::CanStatus::kTimeout);
  EXPECT_EQ(link.system_bus()->send(proto::CanFrame{0x800, 0, {}}, 0), hal::CanStatus::kInvalidArgument);

  // Filters apply to received frames.
  const hal::CanFilter only_valve{valve.id, 0x7FF};
  ASSERT_EQ(link.plant_bus()->set_filters(&only_valve, 1), hal::CanStatus::kOk);
  peer.send(line_of(frame(proto::PressureSample{})) + line_of(valve));
  ASSERT_EQ(link.plant_bus()->receive(&got, nullptr, 2000000000), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, valve.id);

  // close() sends 'C' and waits for the peer to hang up.
  std::thread board([&] {
    EXPECT_EQ(peer.read(2), "C\r");
    peer.hang_up();
  });
  link.close();
  board.join();
  EXPECT_FALSE(link.connected());
  EXPECT_EQ(link.system_bus()->receive(&got, nullptr, 0), hal::CanStatus::kNotOpen);
}

TEST(SlcanLink, APeerThatHangsUpEndsTheStream) {
  Peer peer;
  SlcanLink link;
  std::string error;
  std::thread accept([&] { peer.accept(); });
  ASSERT_TRUE(link.connect(peer.endpoint(), 2.0, &error)) << error;
  accept.join();
  peer.hang_up();
  proto::CanFrame got;
  EXPECT_EQ(link.plant_bus()->receive(&got, nullptr, 2000000000), hal::CanStatus::kNoDevice);
}

}  // namespace
}  // namespace softjoint::nodes
