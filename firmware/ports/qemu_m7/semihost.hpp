// ARM semihosting exit, so a test image can end QEMU with its result (-semihosting-config enable=on).
#pragma once
#include <stdint.h>

namespace tf::qemu {

[[noreturn]] inline void semihost_exit(int code) {
  const uint32_t block[2] = {0x20026u, static_cast<uint32_t>(code)};  // ADP_Stopped_ApplicationExit
  register uint32_t r0 __asm("r0") = 0x20;                            // SYS_EXIT_EXTENDED
  register const uint32_t* r1 __asm("r1") = block;
  __asm volatile("bkpt 0xAB" : : "r"(r0), "r"(r1) : "memory");
  for (;;) {
  }
}

}  // namespace tf::qemu
