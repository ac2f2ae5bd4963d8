#pragma once
// A tiny "key = value  # comment" parameter-file reader for the simulator and the host tools.
//
// One entry per line; '#' starts a comment anywhere on a line; blank lines are ignored; keys are
// [A-Za-z0-9_.]+. Values are kept as text and converted by the caller, so that every file format
// of the project (plant parameters, controller parameters, scenario overrides) shares one reader.
// Errors are returned with the line number, never thrown.

#include <map>
#include <string>
#include <vector>

namespace softjoint::sim {

struct KvEntry {
  std::string value;
  int line = 0;  // 1-based line in the source text (0 for overrides given on the command line)
};

using KvMap = std::map<std::string, KvEntry>;

// Parses text into *out (entries are added; a key seen twice is an error). Returns false and sets *error
// to "line N: reason" on malformed input.
bool parse_kv_text(const std::string& text, KvMap* out, std::string* error);

// Reads and parses a file.
bool parse_kv_file(const std::string& path, KvMap* out, std::string* error);

// Parses one "key=value" override (spaces allowed around '=').
bool parse_kv_override(const std::string& text, std::string* key, std::string* value, std::string* error);

// Strict conversion of a whole string to a finite or non-finite double ("nan", "inf" accepted).
bool parse_double(const std::string& text, double* out);

}  // namespace softjoint::sim
