// softjoint_frame_text: the C++ codec behind a line-based text interface, so Python tests (and people) can drive
// it. One request per stdin line, one answer per stdout line:
//   encode <message> <node> <field>=<value> ...   ->  ok <ID>#<HEX>            | error <status>
//   decode <ID>#<HEX>                             ->  ok <message> <node> <field>=<value> ...  | error <status>
// Frames use the candump/cansend text form (3 hex digits of id, 0-8 bytes of hex data). Fields left out of an
// encode request keep the struct's default. Values print with 17 significant digits (exact for float and uint32).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

#include "softjoint/protocol/message_fields.hpp"
#include "softjoint/protocol/messages.hpp"

namespace sp = softjoint::protocol;

namespace {

bool parse_frame(const std::string& text, sp::CanFrame* frame) {
  const std::size_t hash = text.find('#');
  if (hash == std::string::npos || hash == 0 || hash > 8) return false;
  char* end = nullptr;
  errno = 0;
  const std::string id_text = text.substr(0, hash);  // kept alive: strtoul's end points into it
  const unsigned long id = std::strtoul(id_text.c_str(), &end, 16);
  if (errno != 0 || *end != '\0') return false;
  const std::string data = text.substr(hash + 1);
  if (data.size() % 2 != 0 || data.size() > 2 * sp::kMaxClassicCanPayload) return false;
  frame->id = static_cast<uint32_t>(id);
  frame->dlc = static_cast<uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < data.size() / 2; ++i) {
    const std::string byte = data.substr(2 * i, 2);
    const unsigned long value = std::strtoul(byte.c_str(), &end, 16);
    if (*end != '\0') return false;
    frame->data[i] = static_cast<uint8_t>(value);
  }
  return true;
}

std::string format_frame(const sp::CanFrame& frame) {
  char text[32];
  int n = std::snprintf(text, sizeof text, "%03X#", static_cast<unsigned>(frame.id));
  for (int i = 0; i < frame.dlc && i < sp::kMaxClassicCanPayload; ++i) {
    n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), "%02X", frame.data[i]);
  }
  return text;
}

int field_index(const sp::MessageInfo& info, const std::string& name) {
  for (int i = 0; i < info.field_count; ++i) {
    if (name == info.fields[i].name) return i;
  }
  return -1;
}

std::string do_encode(std::istringstream& in) {
  std::string name;
  int node = 0;
  if (!(in >> name >> node)) return "error usage: encode <message> <node> field=value...";
  const sp::MessageInfo* info = sp::find_message_info(name.c_str());
  if (info == nullptr) return "error unknown message " + name;
  if (node < 0 || node > 255) return "error bad node";
  sp::Message message;
  message.kind = info->kind;
  message.node = static_cast<uint8_t>(node);
  std::string assignment;
  while (in >> assignment) {
    const std::size_t eq = assignment.find('=');
    if (eq == std::string::npos) return "error expected field=value: " + assignment;
    const int index = field_index(*info, assignment.substr(0, eq));
    if (index < 0) return "error unknown field " + assignment.substr(0, eq);
    const std::string value_text = assignment.substr(eq + 1);
    char* end = nullptr;
    const double value = std::strtod(value_text.c_str(), &end);  // accepts nan and inf on purpose
    if (end == value_text.c_str() || *end != '\0') return "error bad value " + value_text;
    if (!sp::set_field(&message, static_cast<uint8_t>(index), value)) return "error value does not fit " + assignment;
  }
  sp::CanFrame frame;
  const sp::EncodeStatus status = sp::encode(message, &frame);
  if (status != sp::EncodeStatus::kOk) return std::string("error ") + sp::to_string(status);
  return "ok " + format_frame(frame);
}

std::string do_decode(std::istringstream& in) {
  std::string text;
  if (!(in >> text)) return "error usage: decode <ID>#<HEX>";
  sp::CanFrame frame;
  if (!parse_frame(text, &frame)) return "error bad frame text";
  sp::Message message;
  const sp::DecodeStatus status = sp::decode(frame, &message);
  if (status != sp::DecodeStatus::kOk) return std::string("error ") + sp::to_string(status);
  const sp::MessageInfo* info = sp::message_info(message.kind);
  std::string out = std::string("ok ") + info->name + " " + std::to_string(message.node);
  for (uint8_t i = 0; i < info->field_count; ++i) {
    double value = 0.0;
    sp::get_field(message, i, &value);
    char number[40];
    std::snprintf(number, sizeof number, "%.17g", value);
    out += std::string(" ") + info->fields[i].name + "=" + number;
  }
  return out;
}

}  // namespace

int main() {
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string verb;
    if (!(in >> verb)) continue;
    if (verb == "encode") {
      std::cout << do_encode(in) << '\n';
    } else if (verb == "decode") {
      std::cout << do_decode(in) << '\n';
    } else {
      std::cout << "error unknown verb " << verb << '\n';
    }
    std::cout.flush();
  }
  return 0;
}
