// fw_bad_malloc: deliberately links the heap, so that the heap check (tests/firmware/check_no_heap.py) has an
// image it must reject. Never part of the product.
#include <cstdlib>

#include "softjoint_fw/semihosting.hpp"

int main() {
  volatile std::size_t bytes = 64;  // volatile: the call must survive optimization
  void* p = std::malloc(bytes);
  softjoint::fw::semihosting::ConsolePrinter out;
  out.value("bad_malloc.got_memory", p != nullptr);
  std::free(p);
  return 0;
}
