#include "kv_file.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace softjoint::sim {
namespace {

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const auto first = s.find_first_not_of(ws);
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(ws);
  return s.substr(first, last - first + 1);
}

bool valid_key(const std::string& key) {
  if (key.empty()) return false;
  for (char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

bool parse_kv_override(const std::string& text, std::string* key, std::string* value, std::string* error) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    *error = "expected key = value, got '" + text + "'";
    return false;
  }
  *key = trim(text.substr(0, eq));
  *value = trim(text.substr(eq + 1));
  if (!valid_key(*key)) {
    *error = "invalid key '" + *key + "'";
    return false;
  }
  if (value->empty()) {
    *error = "empty value for key '" + *key + "'";
    return false;
  }
  return true;
}

bool parse_kv_text(const std::string& text, KvMap* out, std::string* error) {
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const auto hash = raw.find('#');
    const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (line.empty()) continue;
    std::string key;
    std::string value;
    std::string reason;
    if (!parse_kv_override(line, &key, &value, &reason)) {
      *error = "line " + std::to_string(line_no) + ": " + reason;
      return false;
    }
    if (out->count(key) != 0) {
      *error = "line " + std::to_string(line_no) + ": duplicate key '" + key + "' (first on line " +
               std::to_string(out->at(key).line) + ")";
      return false;
    }
    (*out)[key] = KvEntry{value, line_no};
  }
  return true;
}

bool parse_kv_file(const std::string& path, KvMap* out, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    *error = "cannot open '" + path + "'";
    return false;
  }
  std::stringstream buffer;
  buffer << f.rdbuf();
  if (!parse_kv_text(buffer.str(), out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

bool parse_double(const std::string& text, double* out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

}  // namespace softjoint::sim
