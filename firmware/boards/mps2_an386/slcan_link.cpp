#include "slcan_link.hpp"

#include "softjoint/protocol/slcan_routing.hpp"

namespace softjoint::board {
namespace {

namespace slcan = protocol::slcan;

}  // namespace

void SlcanLink::poll(std::size_t max_bytes) {
  char c = 0;
  for (std::size_t n = 0; n < max_bytes && uart_.read(&c); ++n) {
    if (assembler_.push(c)) handle_line();
    // Keep the output moving while a burst comes in (replies must not wait for the burst to end).
    pump_tx();
  }
  pump_tx();
}

void SlcanLink::reply(const char* text) {
  // One reply is kept while a frame line is going out; a second one before it left is dropped (a host that
  // sends commands faster than it reads replies gets BEL-less silence instead of an unbounded queue).
  if (reply_length_ != 0) return;
  std::size_t n = 0;
  while (text[n] != '\0' && n < sizeof reply_) {
    reply_[n] = text[n];
    ++n;
  }
  reply_length_ = n;
  pump_tx();
}

void SlcanLink::handle_line() {
  ++counters_.lines;
  if (assembler_.overflowed()) {
    ++counters_.bad_lines;
    reply("\a");
    return;
  }
  if (assembler_.length() == 0) return;  // a bare CR (python-can's flush, a terminal)
  slcan::Line line;
  if (slcan::parse_line(assembler_.text(), assembler_.length(), &line) != slcan::Status::kOk) {
    ++counters_.bad_lines;
    reply("\a");
    return;
  }
  if (line.kind == slcan::LineKind::kFrame) {
    ++counters_.frames_in;
    const bool plant = slcan::is_plant_io_frame(line.frame.id);
    if (!(plant ? plant_rx_ : system_rx_).push(line.frame)) ++counters_.rx_dropped;
    if (plant && slcan::is_lockstep_tick_frame(line.frame.id)) {
      ++counters_.lockstep_ticks;
      if (on_lockstep_ != nullptr) on_lockstep_();
    }
    return;
  }
  switch (line.command) {
    case 'O':
      open_ = true;
      reply("\r");
      break;
    case 'C':
      open_ = false;
      close_pending_ = true;
      ++counters_.closes;
      reply("\r");
      break;
    case 'S':
      if (line.argument_length == 1 && line.argument[0] >= '0' && line.argument[0] <= '8') {
        reply("\r");
      } else {
        ++counters_.bad_lines;
        reply("\a");
      }
      break;
    case 'V': reply("V1013\r"); break;  // hardware 1.0, software 1.3 (two digits each, as Lawicel)
    case 'N': reply("NSJ01\r"); break;
    case 'F': reply("F00\r"); break;
    case 'Z':
      if (line.argument_length == 1 && line.argument[0] == '0') {
        reply("\r");
      } else {
        ++counters_.bad_lines;
        reply("\a");
      }
      break;
    default:
      ++counters_.bad_lines;
      reply("\a");
      break;
  }
}

void SlcanLink::pump_tx() {
  for (;;) {
    if (out_sent_ == out_length_) {
      // Line done: a reply first, then the next frame.
      out_sent_ = out_length_ = 0;
      if (reply_length_ != 0) {
        for (std::size_t i = 0; i < reply_length_; ++i) out_[i] = reply_[i];
        out_length_ = reply_length_;
        reply_length_ = 0;
      } else {
        protocol::CanFrame f;
        if (!tx_.pop(&f)) return;
        if (slcan::encode_frame(f, out_, sizeof out_, &out_length_) != slcan::Status::kOk) {
          out_length_ = 0;
          continue;
        }
        ++counters_.frames_out;
      }
    }
    if (!uart_.write(out_[out_sent_])) return;  // UART busy: continue at the next poll
    ++out_sent_;
  }
}

}  // namespace softjoint::board
