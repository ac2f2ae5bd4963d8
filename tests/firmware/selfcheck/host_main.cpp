// softjoint_selfcheck_host: the self-check on the host, to stdout; the reference the firmware's output must match.
#include <cstdio>

#include "core_selfcheck.hpp"

namespace {

class StdoutPrinter final : public softjoint::fw::Printer {
 public:
  void write(const char* text) override { std::fputs(text, stdout); }
};

}  // namespace

int main() {
  StdoutPrinter out;
  softjoint::selfcheck::run_selfcheck(out);
  return std::fflush(stdout) == 0 ? 0 : 1;
}
