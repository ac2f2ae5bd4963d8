#include "slcan_link.hpp"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "softjoint/protocol/slcan_routing.hpp"

namespace softjoint::nodes {
namespace {

namespace slcan = protocol::slcan;

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// poll() timeout in ms for what is left of a deadline (deadline < 0: forever).
int poll_ms(int64_t deadline_ns) {
  if (deadline_ns < 0) return -1;
  const int64_t left = deadline_ns - now_ns();
  if (left <= 0) return 0;
  return static_cast<int>((left + 999999) / 1000000);
}

int64_t deadline_of(int64_t timeout_ns) { return timeout_ns < 0 ? -1 : now_ns() + timeout_ns; }

}  // namespace

// --- SlcanCanBus -------------------------------------------------------------------------------------------

bool SlcanCanBus::accepts(uint32_t id) const {
  if (!filtered_) return true;
  for (size_t i = 0; i < filter_count_; ++i) {
    if (hal::can_filter_accepts(filters_[i], id)) return true;
  }
  return false;
}

hal::CanStatus SlcanCanBus::send(const protocol::CanFrame& frame, int64_t timeout_ns) {
  const hal::CanStatus s = link_->write_frame(frame, timeout_ns);
  if (s == hal::CanStatus::kOk && own_ && accepts(frame.id)) rx_.push_back(frame);
  if (s == hal::CanStatus::kTimeout || s == hal::CanStatus::kNoBuffer) ++counters_.tx_timeouts;
  return s;
}

hal::CanStatus SlcanCanBus::receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) {
  if (frame == nullptr) return hal::CanStatus::kInvalidArgument;
  const int64_t deadline = deadline_of(timeout_ns);
  for (;;) {
    if (!rx_.empty()) {
      *frame = rx_.front();
      rx_.pop_front();
      if (timestamp_ns != nullptr) *timestamp_ns = now_ns();
      return hal::CanStatus::kOk;
    }
    if (!link_->connected()) return hal::CanStatus::kNotOpen;
    const int64_t left = deadline < 0 ? -1 : deadline - now_ns();
    if (deadline >= 0 && left <= 0) {
      // One last look at what is already in the socket.
      const hal::CanStatus s = link_->pump(0);
      if (s != hal::CanStatus::kOk) return s;
      if (rx_.empty()) return hal::CanStatus::kTimeout;
      continue;
    }
    const hal::CanStatus s = link_->pump(left);
    if (s != hal::CanStatus::kOk) return s;
  }
}

hal::CanStatus SlcanCanBus::set_filters(const hal::CanFilter* filters, size_t count) {
  if (count > hal::kMaxCanFilters || (count > 0 && filters == nullptr)) return hal::CanStatus::kInvalidArgument;
  for (size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  filtered_ = true;
  return hal::CanStatus::kOk;
}

// --- SlcanLink ---------------------------------------------------------------------------------------------

SlcanLink::~SlcanLink() { close(); }

bool SlcanLink::connect(const std::string& endpoint, double timeout_s, std::string* error) {
  if (endpoint.rfind("tcp:", 0) != 0) {
    *error = "SLCAN endpoint '" + endpoint + "': expected tcp:HOST:PORT";
    return false;
  }
  const std::string rest = endpoint.substr(4);
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size()) {
    *error = "SLCAN endpoint '" + endpoint + "': expected tcp:HOST:PORT";
    return false;
  }
  const std::string host = rest.substr(0, colon), port = rest.substr(colon + 1);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || found == nullptr) {
    *error = "SLCAN endpoint '" + endpoint + "': cannot resolve";
    return false;
  }
  const int64_t deadline = now_ns() + static_cast<int64_t>(timeout_s * 1e9);
  int last_errno = 0;
  while (fd_ < 0) {
    for (addrinfo* a = found; a != nullptr && fd_ < 0; a = a->ai_next) {
      const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) continue;
      if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
        fd_ = fd;
      } else {
        last_errno = errno;
        ::close(fd);
      }
    }
    if (fd_ >= 0 || now_ns() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) {
    *error = "SLCAN endpoint '" + endpoint + "': " + std::strerror(last_errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // one small line per frame: no batching delay
  if (write_all("O\r", 2, 1000000000) != hal::CanStatus::kOk) {
    *error = "SLCAN endpoint '" + endpoint + "': cannot write";
    close();
    return false;
  }
  return true;
}

void SlcanLink::close() {
  if (fd_ < 0) return;
  write_all("C\r", 2, 1000000000);
  // Keep the connection until the peer has read the close: QEMU drops what it has not yet handed to the guest
  // when the client disconnects. The board ends the emulation on 'C' (exit-on-close), which closes the stream;
  // otherwise give up after a second.
  const int64_t deadline = now_ns() + 1000000000;
  while (now_ns() < deadline && pump(100000000) == hal::CanStatus::kOk) {
  }
  ::close(fd_);
  fd_ = -1;
}

hal::CanStatus SlcanLink::write_all(const char* data, size_t length, int64_t timeout_ns) {
  if (fd_ < 0) return hal::CanStatus::kNotOpen;
  const int64_t deadline = deadline_of(timeout_ns);
  size_t done = 0;
  while (done < length) {
    const ssize_t n = ::send(fd_, data + done, length - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return hal::CanStatus::kNoDevice;
    pollfd p{fd_, POLLOUT, 0};
    const int ms = poll_ms(deadline);
    if (ms == 0 && done == 0) return hal::CanStatus::kNoBuffer;
    // A line that has started must be finished, or the stream is corrupt: wait for the rest regardless.
    ::poll(&p, 1, ms == 0 ? 100 : ms);
  }
  return hal::CanStatus::kOk;
}

hal::CanStatus SlcanLink::write_frame(const protocol::CanFrame& frame, int64_t timeout_ns) {
  char line[slcan::kMaxFrameChars];
  size_t n = 0;
  if (hal::validate_can_frame(frame) != hal::CanStatus::kOk ||
      slcan::encode_frame(frame, line, sizeof line, &n) != slcan::Status::kOk) {
    return hal::CanStatus::kInvalidArgument;
  }
  const hal::CanStatus s = write_all(line, n, timeout_ns);
  if (s == hal::CanStatus::kOk) ++stats_.frames_sent;
  return s;
}

void SlcanLink::on_line() {
  if (assembler_.error_reply()) {
    ++stats_.error_replies;
    return;
  }
  if (assembler_.overflowed()) {
    ++stats_.bad_lines;
    return;
  }
  if (assembler_.length() == 0) {
    ++stats_.replies;
    return;
  }
  slcan::Line line;
  if (slcan::parse_line(assembler_.text(), assembler_.length(), &line) != slcan::Status::kOk ||
      line.kind != slcan::LineKind::kFrame) {
    ++stats_.bad_lines;  // e.g. a 'z' acknowledgement of another adapter: not a frame
    return;
  }
  ++stats_.frames_received;
  SlcanCanBus& bus = slcan::is_plant_io_frame(line.frame.id) ? plant_ : system_;
  if (bus.accepts(line.frame.id)) bus.rx_.push_back(line.frame);
}

hal::CanStatus SlcanLink::pump(int64_t timeout_ns) {
  if (fd_ < 0) return hal::CanStatus::kNotOpen;
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_ns < 0 ? -1 : static_cast<int>((timeout_ns + 999999) / 1000000);
  const int r = ::poll(&p, 1, ms);
  if (r < 0) return errno == EINTR ? hal::CanStatus::kOk : hal::CanStatus::kIoError;
  if (r == 0) return hal::CanStatus::kOk;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      for (ssize_t i = 0; i < n; ++i) {
        if (assembler_.push(buf[i])) on_line();
      }
      if (static_cast<size_t>(n) < sizeof buf) return hal::CanStatus::kOk;
      continue;
    }
    // The peer closed the stream (a reset when it closed with our bytes unread).
    if (n == 0 || errno == ECONNRESET) return hal::CanStatus::kNoDevice;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return hal::CanStatus::kOk;
    if (errno == EINTR) continue;
    return hal::CanStatus::kIoError;
  }
}

}  // namespace softjoint::nodes
