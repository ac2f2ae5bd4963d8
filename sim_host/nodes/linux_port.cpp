#include "linux_port.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "softjoint/protocol/can_id.hpp"
#include "softjoint/protocol/messages.hpp"
#include "softjoint/protocol/protocol_constants.hpp"

namespace softjoint::nodes {
namespace {

namespace proto = protocol;
using fw::app::StoredRecord;

std::string errno_text() { return std::strerror(errno); }

uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}

bool write_all(int fd, const uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

StoredRecord load_parameter_file(const std::string& path, fw::app::ParameterRecord* record, std::string* message) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return StoredRecord::kNone;
    *message = "parameter file " + path + ": " + errno_text();
    return StoredRecord::kRefused;
  }
  // One byte more than the largest record: a longer file is no record of ours.
  uint8_t data[fw::app::kMaxParamRecordBytes + 1];
  std::size_t size = 0;
  for (;;) {
    const ssize_t n = ::read(fd, data + size, sizeof data - size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *message = "parameter file " + path + ": " + errno_text();
      ::close(fd);
      return StoredRecord::kRefused;
    }
    if (n == 0 || size + static_cast<std::size_t>(n) == sizeof data) {
      size += static_cast<std::size_t>(n);
      break;
    }
    size += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (size > fw::app::kMaxParamRecordBytes) {
    *message = "parameter file " + path + " refused: longer than any parameter record";
    return StoredRecord::kRefused;
  }
  size_t count = 0;
  const fw::app::ParamRecordStatus s = fw::app::decode_param_record(
      data, size, proto::kParamSchemaVersion, record->entries, fw::app::kMaxParamEntries, &count);
  if (s == fw::app::ParamRecordStatus::kOk) {
    record->count = static_cast<int>(count);
    return StoredRecord::kLoaded;
  }
  *message = "parameter file " + path + " refused: " + fw::app::to_string(s);
  if (s == fw::app::ParamRecordStatus::kWrongSchema) {
    *message += " (the file's " + std::to_string(get32(data + 4) & 0xFFFFu) + ", this build's " +
                std::to_string(proto::kParamSchemaVersion) + ")";
  }
  return StoredRecord::kRefused;
}

bool store_parameter_file(const std::string& path, const fw::app::ParameterRecord& record, std::string* error) {
  uint8_t data[fw::app::kMaxParamRecordBytes];
  size_t size = 0;
  const size_t count = record.count < 0 ? 0 : static_cast<size_t>(record.count);
  const fw::app::ParamRecordStatus s =
      fw::app::encode_param_record(proto::kParamSchemaVersion, record.entries, count, data, sizeof data, &size);
  if (s != fw::app::ParamRecordStatus::kOk) {
    *error = std::string("parameter record not stored: ") + fw::app::to_string(s);
    return false;
  }
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = "cannot write " + tmp + ": " + errno_text();
    return false;
  }
  const bool written = write_all(fd, data, size) && ::fsync(fd) == 0;
  const std::string why = written ? "" : errno_text();
  ::close(fd);
  if (!written || ::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = "cannot write " + path + ": " + (written ? errno_text() : why);
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

LinuxPort::LinuxPort(hal::CanBus* system, hal::CanBus* plant, const hal::Clock* clock, LinuxPortSettings settings)
    : system_(system), plant_(plant), clock_(clock), settings_(std::move(settings)) {
  origin_ns_ = clock_->now_ns();
}

void LinuxPort::start_clock_at(uint64_t time_us) {
  origin_ns_ = clock_->now_ns();
  origin_us_ = time_us;
  last_us_ = time_us;
}

uint64_t LinuxPort::now_us() {
  const int64_t elapsed_ns = clock_->now_ns() - origin_ns_;
  const uint64_t now = elapsed_ns < 0 ? 0 : origin_us_ + static_cast<uint64_t>(elapsed_ns / 1000);
  if (elapsed_ns < 0 || now < last_us_) {
    ++counters_.clock_steps_back;
    return last_us_;
  }
  last_us_ = now;
  return now;
}

void LinuxPort::read_sensors(fw::app::SensorReadings* readings) {
  readings->pressure_fresh = false;
  readings->imu_fresh = false;
}

void LinuxPort::write_valves(const float*) {}  // the valves are the plant I/O bus's valve_command

bool LinuxPort::is_lockstep_tick(const proto::CanFrame& f) const {
  return f.id == proto::make_id(settings_.plant_node, proto::LockstepTick::kCommand);
}

void LinuxPort::pump() {
  proto::CanFrame f;
  while (system_ring_.size() < kRingFrames && system_->receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
    ++counters_.system_received;
    system_ring_.push(f);
  }
  while (plant_ring_.size() < kRingFrames && plant_->receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
    ++counters_.plant_received;
    if (is_lockstep_tick(f)) ++lockstep_ticks_queued_;
    plant_ring_.push(f);
  }
}

bool LinuxPort::receive_system_frame(proto::CanFrame* f) {
  if (system_ring_.pop(f)) return true;
  if (system_->receive(f, nullptr, 0) != hal::CanStatus::kOk) return false;
  ++counters_.system_received;
  return true;
}

bool LinuxPort::receive_plant_frame(proto::CanFrame* f) {
  if (!plant_ring_.pop(f)) {
    if (plant_->receive(f, nullptr, 0) != hal::CanStatus::kOk) return false;
    ++counters_.plant_received;
    if (is_lockstep_tick(*f)) ++lockstep_ticks_queued_;
  }
  if (is_lockstep_tick(*f)) --lockstep_ticks_queued_;
  return true;
}

bool LinuxPort::send_system_frame(const proto::CanFrame& f) {
  if (system_->send(f, 0) != hal::CanStatus::kOk) {
    ++counters_.send_failures;
    return false;
  }
  const uint8_t command = proto::command_of(f.id);
  if (command == proto::Heartbeat::kCommand) ++counters_.heartbeats_sent;
  if (command == proto::TelemetryState::kCommand || command == proto::TelemetryControl::kCommand) {
    ++counters_.telemetry_sent;
  }
  ++counters_.system_sent;
  return true;
}

bool LinuxPort::send_plant_frame(const proto::CanFrame& f) {
  if (plant_->send(f, settings_.plant_send_timeout_ns) == hal::CanStatus::kOk) return true;
  ++counters_.send_failures;
  return false;
}

StoredRecord LinuxPort::load_parameters(fw::app::ParameterRecord* record) {
  if (settings_.param_file.empty()) return StoredRecord::kNone;
  std::string message;
  const StoredRecord r = load_parameter_file(settings_.param_file, record, &message);
  if (r == StoredRecord::kRefused) {
    std::fprintf(stderr, "[controller] %s; running the defaults (heartbeat stored_params: refused)\n",
                 message.c_str());
  }
  return r;
}

bool LinuxPort::store_parameters(const fw::app::ParameterRecord& record) {
  if (settings_.param_file.empty()) return false;
  std::string error;
  if (store_parameter_file(settings_.param_file, record, &error)) return true;
  std::fprintf(stderr, "[controller] %s\n", error.c_str());
  return false;
}

uint32_t LinuxPort::work_counter() { return static_cast<uint32_t>(clock_->now_ns()); }

void LinuxPort::system_frame_handled(const proto::CanFrame& f, joint::FrameOutcome outcome, uint64_t now_us) {
  if (outcome == joint::FrameOutcome::kRefused && refused_) refused_(f, now_us);
}

}  // namespace softjoint::nodes
