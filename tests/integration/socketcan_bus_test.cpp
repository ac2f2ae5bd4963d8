// SocketCanBus on a real SocketCAN interface. Needs vcan0 and vcan1 up: run it through `./softjoint vcan --`
// (ctest does). Two sockets on vcan0 play two nodes, since vcan delivers every frame to every other socket.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <ctime>
#include <utility>

#include "softjoint/hal/linux/monotonic_clock.hpp"
#include "softjoint/hal/linux/socketcan_bus.hpp"

namespace softjoint::hal {
namespace {

constexpr int64_t kWait_ns = 2000000000;  // generous: the VM runs under TCG

protocol::CanFrame make_frame(uint32_t id, uint8_t dlc, uint8_t first_byte) {
  protocol::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(first_byte + i);
  return f;
}

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// A plain raw socket for what SocketCanBus refuses to send: extended frames, error frames.
class RawSocket {
 public:
  explicit RawSocket(const char* ifname) {
    fd_ = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
    if (fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~RawSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;
  bool ok() const { return fd_ >= 0; }
  bool send(uint32_t can_id, uint8_t len, const uint8_t* data) {
    can_frame f{};
    f.can_id = can_id;
    f.len = len;
    if (data != nullptr) memcpy(f.data, data, len);
    return write(fd_, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
  }

 private:
  int fd_ = -1;
};

class HalSocketCanBusVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(a_.open("vcan0"), CanStatus::kOk) << "is vcan0 up? run through ./softjoint vcan --";
    ASSERT_EQ(b_.open("vcan0"), CanStatus::kOk);
  }
  SocketCanBus a_, b_;
};

TEST_F(HalSocketCanBusVcan, FrameSentOnOneSocketArrivesOnTheOtherWithAKernelTimestamp) {
  const int64_t before = realtime_ns();
  ASSERT_EQ(a_.send(make_frame(0x123, 4, 0x10), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  int64_t t = 0;
  ASSERT_EQ(b_.receive(&f, &t, kWait_ns), CanStatus::kOk);
  const int64_t after = realtime_ns();
  EXPECT_EQ(f.id, 0x123u);
  ASSERT_EQ(f.dlc, 4);
  EXPECT_EQ(f.data[0], 0x10);
  EXPECT_EQ(f.data[3], 0x13);
  EXPECT_EQ(f.data[4], 0);
  // The kernel stamps the frame on CLOCK_REALTIME when it reaches the socket: between send and receive.
  EXPECT_GE(t, before);
  EXPECT_LE(t, after);
  // The sender does not get its own frame back by default.
  EXPECT_EQ(a_.receive(&f, nullptr, 0), CanStatus::kTimeout);
}

TEST_F(HalSocketCanBusVcan, ReceiveOwnFramesWhenAsked) {
  SocketCanOptions opts;
  opts.receive_own_frames = true;
  SocketCanBus own;
  ASSERT_EQ(own.open("vcan0", opts), CanStatus::kOk);
  ASSERT_EQ(own.send(make_frame(0x55, 1, 1), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  ASSERT_EQ(own.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x55u);
}

TEST_F(HalSocketCanBusVcan, NoLocalLoopbackHidesFramesFromOtherSockets) {
  SocketCanOptions opts;
  opts.local_loopback = false;
  SocketCanBus quiet;
  ASSERT_EQ(quiet.open("vcan0", opts), CanStatus::kOk);
  ASSERT_EQ(quiet.send(make_frame(0x66, 0, 0), kWait_ns), CanStatus::kOk);
  ASSERT_EQ(a_.send(make_frame(0x67, 0, 0), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x67u);  // 0x66 never reached the bus (vcan is only local loopback)
}

TEST_F(HalSocketCanBusVcan, KernelFiltersSelectFrames) {
  const CanFilter filters[] = {{0x060, 0x7E0}, {0x200, 0x7FF}};
  ASSERT_EQ(b_.set_filters(filters, 2), CanStatus::kOk);
  for (uint32_t id : {0x05Fu, 0x060u, 0x07Fu, 0x080u, 0x200u, 0x201u}) {
    ASSERT_EQ(a_.send(make_frame(id, 1, 0), kWait_ns), CanStatus::kOk);
  }
  protocol::CanFrame f;
  for (uint32_t want : {0x060u, 0x07Fu, 0x200u}) {
    ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
    EXPECT_EQ(f.id, want);
  }
  EXPECT_EQ(b_.receive(&f, nullptr, 0), CanStatus::kTimeout);

  ASSERT_EQ(b_.set_filters(nullptr, 0), CanStatus::kOk);
  ASSERT_EQ(a_.send(make_frame(0x060, 1, 0), kWait_ns), CanStatus::kOk);
  EXPECT_EQ(b_.receive(&f, nullptr, 100000000), CanStatus::kTimeout);

  const CanFilter bad{0x800, 0x7FF};
  EXPECT_EQ(b_.set_filters(&bad, 1), CanStatus::kInvalidArgument);
  CanFilter many[kMaxCanFilters + 1] = {};
  EXPECT_EQ(b_.set_filters(many, kMaxCanFilters + 1), CanStatus::kInvalidArgument);
}

TEST_F(HalSocketCanBusVcan, ExtendedAndRemoteFramesNeverArrive) {
  RawSocket raw("vcan0");
  ASSERT_TRUE(raw.ok());
  const uint8_t data[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_TRUE(raw.send(0x123 | CAN_EFF_FLAG, 8, data));
  ASSERT_TRUE(raw.send(0x124 | CAN_RTR_FLAG, 0, nullptr));
  ASSERT_TRUE(raw.send(0x125, 8, data));
  protocol::CanFrame f;
  ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x125u);
  EXPECT_EQ(f.data[7], 8);
}

TEST_F(HalSocketCanBusVcan, TimedReceiveWaitsAtLeastTheTimeout) {
  MonotonicClock clock;
  protocol::CanFrame f;
  const int64_t start = clock.now_ns();
  EXPECT_EQ(b_.receive(&f, nullptr, 50000000), CanStatus::kTimeout);
  EXPECT_GE(clock.now_ns() - start, 50000000);
}

TEST_F(HalSocketCanBusVcan, BadInputGetsAStatus) {
  EXPECT_EQ(a_.send(make_frame(0x800, 1, 0), 0), CanStatus::kInvalidArgument);
  protocol::CanFrame long_frame = make_frame(0x100, 8, 0);
  long_frame.dlc = 9;
  EXPECT_EQ(a_.send(long_frame, 0), CanStatus::kInvalidArgument);
  EXPECT_EQ(a_.receive(nullptr, nullptr, 0), CanStatus::kInvalidArgument);
  SocketCanBus none;
  EXPECT_EQ(none.open("nosuchcan9"), CanStatus::kNoDevice);
  EXPECT_EQ(none.open("lo"), CanStatus::kNoDevice);  // exists, but is not a CAN interface
}

TEST_F(HalSocketCanBusVcan, InterfacesAreSeparateBuses) {
  SocketCanBus plant_io;
  ASSERT_EQ(plant_io.open("vcan1"), CanStatus::kOk);
  ASSERT_EQ(a_.send(make_frame(0x101, 0, 0), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  EXPECT_EQ(plant_io.receive(&f, nullptr, 100000000), CanStatus::kTimeout);
  ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x101u);
}

TEST_F(HalSocketCanBusVcan, MovedBusKeepsItsSocket) {
  SocketCanBus moved(std::move(b_));
  EXPECT_FALSE(b_.is_open());  // NOLINT(bugprone-use-after-move): moved-from state is specified
  ASSERT_TRUE(moved.is_open());
  ASSERT_EQ(a_.send(make_frame(0x102, 0, 0), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  ASSERT_EQ(moved.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x102u);
  b_ = std::move(moved);
  EXPECT_FALSE(moved.is_open());  // NOLINT(bugprone-use-after-move)
  EXPECT_TRUE(b_.is_open());
}

TEST_F(HalSocketCanBusVcan, ErrorFramesFromTheKernelUpdateStateAndAreNotReturnedAsData) {
  // vcan carries error frames a raw socket writes, so the kernel's error path is exercised here without a real
  // controller going bus-off.
  RawSocket raw("vcan0");
  ASSERT_TRUE(raw.ok());
  uint8_t data[8] = {};
  data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  data[6] = 135;
  data[7] = 4;
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_DLC, data));
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC, data));
  ASSERT_TRUE(raw.send(0x321, 0, nullptr));
  protocol::CanFrame f;
  ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x321u);  // the two error frames were consumed on the way
  EXPECT_EQ(b_.state(), CanBusState::kBusOff);
  CanErrorCounters c = b_.error_counters();
  EXPECT_EQ(c.error_frames, 2u);
  EXPECT_EQ(c.bus_off_events, 1u);
  EXPECT_EQ(c.tx_error_count, 135);
  EXPECT_EQ(c.rx_error_count, 4);

  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_RESTARTED, CAN_ERR_DLC, data));
  EXPECT_EQ(b_.receive(&f, nullptr, 200000000), CanStatus::kTimeout);
  EXPECT_EQ(b_.state(), CanBusState::kErrorActive);

  // Without error reports the socket never hears of them.
  SocketCanOptions opts;
  opts.error_reports = false;
  SocketCanBus deaf;
  ASSERT_EQ(deaf.open("vcan0", opts), CanStatus::kOk);
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC, data));
  EXPECT_EQ(deaf.receive(&f, nullptr, 200000000), CanStatus::kTimeout);
  EXPECT_EQ(deaf.state(), CanBusState::kErrorActive);
  EXPECT_EQ(deaf.error_counters().error_frames, 0u);
}

TEST_F(HalSocketCanBusVcan, FramesDroppedByAFullSocketQueueAreCounted) {
  // A small receive buffer on b_ and a burst it does not read: the kernel drops and counts (SO_RXQ_OVFL).
  const int small = 4096;
  ASSERT_EQ(setsockopt(b_.native_handle(), SOL_SOCKET, SO_RCVBUF, &small, sizeof(small)), 0);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(a_.send(make_frame(0x10, 8, 0), kWait_ns), CanStatus::kOk);
  protocol::CanFrame f;
  int queued = 0;
  while (b_.receive(&f, nullptr, 0) == CanStatus::kOk) ++queued;
  EXPECT_GT(queued, 0);
  EXPECT_LT(queued, 500);
  // The kernel stamps its drop count on each frame as it queues it, so the count shows with the next frame.
  ASSERT_EQ(a_.send(make_frame(0x11, 0, 0), kWait_ns), CanStatus::kOk);
  ASSERT_EQ(b_.receive(&f, nullptr, kWait_ns), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x11u);
  EXPECT_EQ(b_.error_counters().rx_overflows, static_cast<uint32_t>(500 - queued));
}

}  // namespace
}  // namespace softjoint::hal
