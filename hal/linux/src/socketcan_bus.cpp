#include "softjoint/hal/linux/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <linux/sockios.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "softjoint/hal/linux/monotonic_clock.hpp"
#include "softjoint/hal/linux/socketcan_error.hpp"

namespace softjoint::hal {

namespace {

constexpr int64_t kNsPerMs = 1000000;
// With ENOBUFS (the interface's queue is full) poll() reports the socket writable at once, so retries are
// paced by this instead.
constexpr int64_t kTxRetryPause_ns = 1 * kNsPerMs;

CanStatus status_from_errno(int err) {
  switch (err) {
    case EAGAIN: return CanStatus::kTimeout;
    case ENOBUFS: return CanStatus::kNoBuffer;
    case ENETDOWN: return CanStatus::kNetworkDown;
    case ENODEV:
    case ENXIO: return CanStatus::kNoDevice;
    case EPERM:
    case EACCES: return CanStatus::kPermissionDenied;
    case EINVAL: return CanStatus::kInvalidArgument;
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT: return CanStatus::kUnsupported;
    default: return CanStatus::kIoError;
  }
}

// Deadline on CLOCK_MONOTONIC, or -1 for "forever".
int64_t deadline_from_timeout(int64_t timeout_ns) {
  if (timeout_ns < 0) return -1;
  return MonotonicClock().now_ns() + timeout_ns;
}

// poll() timeout in ms for what is left until deadline_ns: -1 forever, rounded up so a 0.5 ms wait still waits.
int poll_ms_until(int64_t deadline_ns) {
  if (deadline_ns < 0) return -1;
  const int64_t left_ns = deadline_ns - MonotonicClock().now_ns();
  if (left_ns <= 0) return 0;
  const int64_t ms = (left_ns + kNsPerMs - 1) / kNsPerMs;
  return ms > 1000000 ? 1000000 : static_cast<int>(ms);
}

bool deadline_passed(int64_t deadline_ns) { return deadline_ns >= 0 && MonotonicClock().now_ns() >= deadline_ns; }

// Waits for events on fd until the deadline. Returns 1 ready, 0 timed out, -errno on failure.
int wait_fd(int fd, short events, int64_t deadline_ns) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int rc = poll(&p, 1, poll_ms_until(deadline_ns));
    if (rc > 0) return 1;
    if (rc == 0) {
      // poll() rounds to ms; don't report a timeout before the deadline really passed.
      if (deadline_passed(deadline_ns)) return 0;
      continue;
    }
    if (errno != EINTR) return -errno;
  }
}

int set_int_option(int fd, int level, int name, int value) {
  return setsockopt(fd, level, name, &value, sizeof(value));
}

}  // namespace

SocketCanBus::~SocketCanBus() { close(); }

SocketCanBus::SocketCanBus(SocketCanBus&& other) noexcept
    : fd_(other.fd_), state_(other.state_), counters_(other.counters_), socket_drops_(other.socket_drops_) {
  other.fd_ = -1;
}

SocketCanBus& SocketCanBus::operator=(SocketCanBus&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    state_ = other.state_;
    counters_ = other.counters_;
    socket_drops_ = other.socket_drops_;
    other.fd_ = -1;
  }
  return *this;
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanBusState::kErrorActive;
  counters_ = CanErrorCounters{};
  socket_drops_ = 0;
}

CanStatus SocketCanBus::open(const char* interface_name, const SocketCanOptions& options) {
  close();
  if (interface_name == nullptr) return CanStatus::kInvalidArgument;
  const size_t name_len = strnlen(interface_name, IFNAMSIZ);
  if (name_len == 0 || name_len >= IFNAMSIZ) return CanStatus::kInvalidArgument;

  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return status_from_errno(errno);

  ifreq ifr{};
  memcpy(ifr.ifr_name, interface_name, name_len);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd);
    return err == ENODEV ? CanStatus::kNoDevice : status_from_errno(err);
  }

  // Only standard-id data frames are data here: the filters always demand EFF and RTR clear (CanFrame has no
  // room for either), so the kernel drops the rest before it reaches the queue.
  const can_filter accept_all{0, CAN_EFF_FLAG | CAN_RTR_FLAG};
  const can_err_mask_t err_mask = options.error_reports ? CAN_ERR_MASK : 0;
  if (set_int_option(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, options.local_loopback ? 1 : 0) < 0 ||
      set_int_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, options.receive_own_frames ? 1 : 0) < 0 ||
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &accept_all, sizeof(accept_all)) < 0 ||
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0 ||
      set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) < 0 || set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1) < 0) {
    const int err = errno;
    ::close(fd);
    return status_from_errno(err);
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(fd);
    return status_from_errno(err);
  }
  fd_ = fd;
  return CanStatus::kOk;
}

CanStatus SocketCanBus::set_filters(const CanFilter* filters, size_t count) {
  if (fd_ < 0) return CanStatus::kNotOpen;
  if (count > kMaxCanFilters || (count > 0 && filters == nullptr)) return CanStatus::kInvalidArgument;
  can_filter raw[kMaxCanFilters] = {};
  for (size_t i = 0; i < count; ++i) {
    if (filters[i].id > kMaxStandardCanId || filters[i].mask > kMaxStandardCanId) return CanStatus::kInvalidArgument;
    raw[i].can_id = filters[i].id;
    raw[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  // An empty filter list is how the kernel says "no data frames"; error frames still come (own filter).
  const socklen_t len = static_cast<socklen_t>(count * sizeof(can_filter));
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, count > 0 ? raw : nullptr, len) < 0) {
    return status_from_errno(errno);
  }
  return CanStatus::kOk;
}

CanStatus SocketCanBus::send(const protocol::CanFrame& frame, int64_t timeout_ns) {
  if (fd_ < 0) return CanStatus::kNotOpen;
  if (validate_can_frame(frame) != CanStatus::kOk) return CanStatus::kInvalidArgument;
  can_frame raw{};
  raw.can_id = frame.id;
  raw.len = frame.dlc;
  memcpy(raw.data, frame.data, frame.dlc);

  const int64_t deadline_ns = deadline_from_timeout(timeout_ns);
  for (;;) {
    const ssize_t n = write(fd_, &raw, sizeof(raw));
    if (n == static_cast<ssize_t>(sizeof(raw))) return CanStatus::kOk;
    const int err = n < 0 ? errno : EIO;
    if (err == EINTR) continue;
    if (err == EAGAIN || err == ENOBUFS) {
      if (timeout_ns == 0 || deadline_passed(deadline_ns)) {
        ++counters_.tx_timeouts;
        return status_from_errno(err);
      }
      if (err == EAGAIN) {
        const int w = wait_fd(fd_, POLLOUT, deadline_ns);
        if (w < 0) return status_from_errno(-w);
      } else {
        int64_t until = MonotonicClock().now_ns() + kTxRetryPause_ns;
        if (deadline_ns >= 0 && until > deadline_ns) until = deadline_ns;
        sleep_until_ns(until);
      }
      continue;
    }
    // A controller that went bus-off (and is not restarted) takes its interface down.
    if (err == ENETDOWN && state_ == CanBusState::kBusOff) return CanStatus::kBusOff;
    return status_from_errno(err);
  }
}

CanStatus SocketCanBus::receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) {
  if (fd_ < 0) return CanStatus::kNotOpen;
  if (frame == nullptr) return CanStatus::kInvalidArgument;
  const int64_t deadline_ns = deadline_from_timeout(timeout_ns);
  for (;;) {
    can_frame raw{};
    iovec iov{&raw, sizeof(raw)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &msg, 0);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err != EAGAIN) return status_from_errno(err);
      if (timeout_ns == 0) return CanStatus::kTimeout;
      const int w = wait_fd(fd_, POLLIN, deadline_ns);
      if (w == 0) return CanStatus::kTimeout;
      if (w < 0) return status_from_errno(-w);
      continue;  // readable, or an error pending on the socket: recvmsg tells which
    }
    // Only classic frames can arrive (CAN_RAW_FD_FRAMES is off); anything else is skipped, never misread.
    if (n != static_cast<ssize_t>(sizeof(raw)) || (msg.msg_flags & MSG_TRUNC)) continue;

    bool have_time = false;
    int64_t time_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        time_ns = static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
        have_time = true;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        memcpy(&socket_drops_, CMSG_DATA(c), sizeof(socket_drops_));
      }
    }

    if (raw.can_id & CAN_ERR_FLAG) {
      apply_socketcan_error(decode_socketcan_error(raw.can_id, raw.data, raw.len), &state_, &counters_);
      if (deadline_passed(deadline_ns) && timeout_ns != 0) return CanStatus::kTimeout;
      continue;
    }
    if (raw.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG) || raw.len > CAN_MAX_DLEN) continue;

    if (!have_time) {
      // Older kernels without the control message: ask for the last frame's stamp instead.
      timespec ts{};
      if (ioctl(fd_, SIOCGSTAMPNS, &ts) == 0) time_ns = static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
    }
    frame->id = raw.can_id & CAN_SFF_MASK;
    frame->dlc = raw.len;
    memset(frame->data, 0, sizeof(frame->data));
    memcpy(frame->data, raw.data, raw.len);
    if (timestamp_ns != nullptr) *timestamp_ns = time_ns;
    return CanStatus::kOk;
  }
}

CanErrorCounters SocketCanBus::error_counters() const {
  CanErrorCounters c = counters_;
  c.rx_overflows += socket_drops_;
  return c;
}

}  // namespace softjoint::hal
