#pragma once
// A minimal JSON object builder for summary.json: nested objects of numbers, strings, booleans and null.
// Numbers that are not finite (or not reached: std::nullopt) are written as null, never as a made-up value.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace softjoint::experiments {

class JsonObject {
 public:
  JsonObject& number(const std::string& key, std::optional<double> value);
  JsonObject& integer(const std::string& key, long long value);
  JsonObject& text(const std::string& key, const std::string& value);
  JsonObject& boolean(const std::string& key, bool value);
  JsonObject& object(const std::string& key, const JsonObject& value);
  JsonObject& numbers(const std::string& key, const std::vector<double>& values);
  JsonObject& objects(const std::string& key, const std::vector<JsonObject>& values);  // an array of objects
  // Pretty-printed with two-space indentation.
  std::string dump(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> members_;  // key, serialized value (or \x01 + nested index)
  std::vector<JsonObject> nested_;
};

std::string json_escape(const std::string& s);

}  // namespace softjoint::experiments
