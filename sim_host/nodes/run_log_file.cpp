#include "run_log_file.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <type_traits>

namespace softjoint::nodes {

namespace {

static_assert(std::is_trivially_copyable_v<closed_loop::LogRow>, "rows are written as bytes");
static_assert(std::is_trivially_copyable_v<closed_loop::Refusal>, "refusals are written as bytes");

constexpr char kMagic[8] = {'S', 'J', 'R', 'U', 'N', 'L', 'G', '1'};

struct Header {
  char magic[8];
  uint32_t row_size;
  uint32_t refusal_size;
  uint64_t seed;
  uint64_t name_length;
  uint64_t rows;
  uint64_t refusals;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

bool fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return false;
}

}  // namespace

bool write_run_log(const closed_loop::RunLog& log, const std::string& path, std::string* error) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) return fail(error, "cannot write " + path);
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.row_size = sizeof(closed_loop::LogRow);
  h.refusal_size = sizeof(closed_loop::Refusal);
  h.seed = log.seed;
  h.name_length = log.scenario.size();
  h.rows = log.rows.size();
  h.refusals = log.refusals.size();
  // An empty vector's data() may be null, and fwrite's pointer must not be (UBSan stops the node): skip those.
  auto write = [&f](const void* data, size_t size, size_t count) {
    return count == 0 || std::fwrite(data, size, count, f.get()) == count;
  };
  bool ok = write(&h, sizeof h, 1);
  ok = ok && write(log.scenario.data(), 1, log.scenario.size());
  ok = ok && write(log.rows.data(), sizeof(closed_loop::LogRow), log.rows.size());
  ok = ok && write(log.refusals.data(), sizeof(closed_loop::Refusal), log.refusals.size());
  ok = std::fflush(f.get()) == 0 && ok;
  return ok ? true : fail(error, "writing " + path + " failed");
}

bool read_run_log(const std::string& path, closed_loop::RunLog* log, std::string* error) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) return fail(error, "cannot read " + path);
  Header h{};
  if (std::fread(&h, sizeof h, 1, f.get()) != 1 || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) {
    return fail(error, path + " is not a run log");
  }
  if (h.row_size != sizeof(closed_loop::LogRow) || h.refusal_size != sizeof(closed_loop::Refusal)) {
    return fail(error, path + " was written with other struct sizes (another build)");
  }
  // Sizes are checked against the file before anything is allocated for them.
  if (std::fseek(f.get(), 0, SEEK_END) != 0) return fail(error, "cannot seek in " + path);
  const long size = std::ftell(f.get());
  const unsigned long long want = sizeof h + h.name_length + h.rows * sizeof(closed_loop::LogRow) +
                                  h.refusals * sizeof(closed_loop::Refusal);
  if (size < 0 || static_cast<unsigned long long>(size) != want || h.name_length > 4096) {
    return fail(error, path + " is truncated or has trailing bytes");
  }
  std::fseek(f.get(), static_cast<long>(sizeof h), SEEK_SET);
  log->scenario.assign(h.name_length, '\0');
  log->seed = h.seed;
  log->rows.resize(h.rows);
  log->refusals.resize(h.refusals);
  auto read = [&f](void* data, size_t item_bytes, size_t count) {
    return count == 0 || std::fread(data, item_bytes, count, f.get()) == count;
  };
  bool ok = read(log->scenario.data(), 1, h.name_length);
  ok = ok && read(log->rows.data(), sizeof(closed_loop::LogRow), h.rows);
  ok = ok && read(log->refusals.data(), sizeof(closed_loop::Refusal), h.refusals);
  return ok ? true : fail(error, "reading " + path + " failed");
}

}  // namespace softjoint::nodes
