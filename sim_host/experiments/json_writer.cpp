#include "json_writer.hpp"

#include <cmath>
#include <cstdio>

namespace softjoint::experiments {
namespace {

std::string format_number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", *v);
  return buf;
}

}  // namespace

std::string json_escape(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::number(const std::string& key, std::optional<double> value) {
  members_.emplace_back(key, format_number(value));
  return *this;
}
JsonObject& JsonObject::integer(const std::string& key, long long value) {
  members_.emplace_back(key, std::to_string(value));
  return *this;
}
JsonObject& JsonObject::text(const std::string& key, const std::string& value) {
  members_.emplace_back(key, json_escape(value));
  return *this;
}
JsonObject& JsonObject::boolean(const std::string& key, bool value) {
  members_.emplace_back(key, value ? "true" : "false");
  return *this;
}
JsonObject& JsonObject::object(const std::string& key, const JsonObject& value) {
  members_.emplace_back(key, "\x01" + std::to_string(nested_.size()));
  nested_.push_back(value);
  return *this;
}
JsonObject& JsonObject::numbers(const std::string& key, const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + format_number(values[i]);
  members_.emplace_back(key, s + "]");
  return *this;
}

JsonObject& JsonObject::objects(const std::string& key, const std::vector<JsonObject>& values) {
  members_.emplace_back(key, "\x02" + std::to_string(nested_.size()) + ":" + std::to_string(values.size()));
  nested_.insert(nested_.end(), values.begin(), values.end());
  return *this;
}

std::string JsonObject::dump(int indent) const {
  if (members_.empty()) return "{}";
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    const std::string& v = members_[i].second;
    std::string value = v;
    if (!v.empty() && v[0] == '\x01') value = nested_[std::stoul(v.substr(1))].dump(indent + 2);
    if (!v.empty() && v[0] == '\x02') {  // "\x02FIRST:COUNT": nested_[FIRST, FIRST + COUNT) as an array
      const std::size_t colon = v.find(':');
      const std::size_t first = std::stoul(v.substr(1, colon - 1));
      const std::size_t count = std::stoul(v.substr(colon + 1));
      const std::string item_pad(static_cast<std::size_t>(indent + 4), ' ');
      value = "[";
      for (std::size_t j = 0; j < count; ++j) {
        value += (j ? ",\n" : "\n") + item_pad + nested_[first + j].dump(indent + 4);
      }
      value += count ? "\n" + pad + "]" : "]";
    }
    out += pad + json_escape(members_[i].first) + ": " + value + (i + 1 < members_.size() ? ",\n" : "\n");
  }
  return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

}  // namespace softjoint::experiments
