// memset for the Cortex-M4F images, in place of newlib-nano's: the 1 kHz inner tick clears about 1 KB of
// message and input structs per tick (value-initialized locals), and newlib's loop stores 16 bytes per 7
// instructions; this one stores 32 bytes per 4 (two 4-register store-multiples), which takes a few hundred
// instructions off every tick. An archive member like newlib's: the link takes it for the first undefined
// memset, before it reaches libc. Built with -fno-tree-loop-distribute-patterns (CMakeLists.txt), so that GCC
// does not turn the byte and word loops below back into a call to memset.
#include <cstddef>
#include <cstdint>

extern "C" void* memset(void* dst, int value, std::size_t n) {
  auto* p = static_cast<unsigned char*>(dst);
  const auto byte = static_cast<unsigned char>(value);
  while (n > 0 && (reinterpret_cast<std::uintptr_t>(p) & 3u) != 0) {
    *p++ = byte;
    --n;
  }
  const std::uint32_t word = 0x01010101u * byte;
  auto* w = reinterpret_cast<std::uint32_t*>(p);
  if (n >= 32) {
    std::uint32_t* const end = w + (n / 32) * 8;
    asm volatile(
        "mov r4, %[v]\n\tmov r5, %[v]\n\tmov r6, %[v]\n\tmov r7, %[v]\n"
        "1:\n\tstmia %[w]!, {r4, r5, r6, r7}\n\tstmia %[w]!, {r4, r5, r6, r7}\n\tcmp %[w], %[e]\n\tbne 1b"
        : [w] "+r"(w)
        : [v] "r"(word), [e] "r"(end)
        : "r4", "r5", "r6", "r7", "cc", "memory");
    n %= 32;
  }
  for (; n >= 4; n -= 4) *w++ = word;
  p = reinterpret_cast<unsigned char*>(w);
  for (; n > 0; --n) *p++ = byte;
  return dst;
}
