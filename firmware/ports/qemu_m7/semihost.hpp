// ARM semihosting: exit with a result, and file I/O on the host (QEMU with -semihosting-config
// enable=on), so test images take their inputs and give their outputs as files in QEMU's folder.
#pragma once
#include <stddef.h>
#include <stdint.h>
#include <string.h>

namespace tf::qemu {

inline uint32_t semihost_call(uint32_t op, const void* args) {
  register uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = args;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

[[noreturn]] inline void semihost_exit(int code) {
  const uint32_t block[2] = {0x20026u, static_cast<uint32_t>(code)};  // ADP_Stopped_ApplicationExit
  semihost_call(0x20, block);                                         // SYS_EXIT_EXTENDED
  for (;;) {
  }
}

// Returns a handle, or -1. mode: 1 = "rb", 5 = "wb".
inline int semihost_open(const char* path, uint32_t mode) {
  const uint32_t args[3] = {reinterpret_cast<uint32_t>(path), mode, static_cast<uint32_t>(strlen(path))};
  return static_cast<int>(semihost_call(0x01, args));  // SYS_OPEN
}

inline void semihost_close(int fd) {
  const uint32_t args[1] = {static_cast<uint32_t>(fd)};
  semihost_call(0x02, args);  // SYS_CLOSE
}

// Bytes read (the call itself returns how many were not).
inline size_t semihost_read(int fd, void* buf, size_t len) {
  const uint32_t args[3] = {static_cast<uint32_t>(fd), reinterpret_cast<uint32_t>(buf), static_cast<uint32_t>(len)};
  return len - semihost_call(0x06, args);  // SYS_READ
}

inline bool semihost_write(int fd, const void* buf, size_t len) {
  const uint32_t args[3] = {static_cast<uint32_t>(fd), reinterpret_cast<uint32_t>(buf), static_cast<uint32_t>(len)};
  return semihost_call(0x05, args) == 0;  // SYS_WRITE
}

}  // namespace tf::qemu
