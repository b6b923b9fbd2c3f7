// protocol/vectors on the Cortex-M7: every golden and negative vector through the core's codec,
// the result printed on UART0, and QEMU's exit code set through semihosting (0 = all passed).
#include <stdio.h>
#include <string.h>

#include <cstring>

#include "../../core/cobs.hpp"
#include "../../core/framer.hpp"
#include "../../core/messages.hpp"
#include "cmsdk_uart.hpp"
#include "semihost.hpp"
#include "../../tests/vector_outcome.hpp"

namespace {
int g_checks = 0, g_failed = 0;
void record(bool ok) {
  ++g_checks;
  if (!ok) ++g_failed;
}
}  // namespace

#define CHECK(x) record(static_cast<bool>(x))

struct GoldenDeviceVector {
  const char* name;
  const char* hex;
  size_t (*build)(uint8_t*, size_t);
};
struct GoldenCommandVector {
  const char* name;
  const char* hex;
  void (*check)(const tf::msg::Command&);
};
struct NegativeVector {
  const char* name;
  const char* hex;
  const char* expect;
};

#include "vectors_generated.inc"

namespace {
tf::qemu::CmsdkUart uart(0x40004000);

size_t from_hex(const char* hex, uint8_t* out, size_t cap) {
  size_t n = 0;
  auto nib = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (; hex[0] && hex[1] && n < cap; hex += 2) out[n++] = static_cast<uint8_t>(nib(hex[0]) << 4 | nib(hex[1]));
  return n;
}

void print(const char* s) { uart.write(reinterpret_cast<const uint8_t*>(s), strlen(s)); }
}  // namespace

int main() {
  uart.begin();
  // twice the longest frame: the oversize vector runs past one
  static uint8_t bytes[2 * tf::kMaxFrame], out[tf::kMaxFrame];
  int golden = 0, negative = 0, failed_vectors = 0;
  for (const auto& v : kGoldenDevice) {
    const size_t n = from_hex(v.hex, bytes, sizeof(bytes));
    const size_t m = v.build(out, sizeof(out));
    const bool ok = n == m && memcmp(bytes, out, n) == 0;
    record(ok);
    failed_vectors += !ok;
    ++golden;
  }
  for (const auto& v : kGoldenCommand) {
    const int before = g_failed;
    const size_t n = from_hex(v.hex, bytes, sizeof(bytes));
    tf::FrameSplitter s;
    tf::FrameStatus st = tf::FrameStatus::kNone;
    for (size_t i = 0; i < n; ++i) st = s.push(bytes[i]);
    tf::msg::Command c;
    const bool framed = st == tf::FrameStatus::kFrame &&
                        tf::msg::decode_command(s.payload(), s.payload_len(), c) == tf::msg::DecodeError::kOk;
    record(framed);
    if (framed) v.check(c);
    failed_vectors += g_failed != before;
    ++golden;
  }
  for (const auto& v : kNegative) {
    char got[256] = "";
    const size_t n = from_hex(v.hex, bytes, sizeof(bytes));
    tf::FrameSplitter s;
    for (size_t i = 0; i < n; ++i) {
      const auto st = s.push(bytes[i]);
      if (st == tf::FrameStatus::kNone) continue;
      if (got[0]) strncat(got, ",", sizeof(got) - strlen(got) - 1);
      strncat(got, vector_outcome(st, s), sizeof(got) - strlen(got) - 1);
    }
    const bool ok = strcmp(got, v.expect) == 0;
    record(ok);
    failed_vectors += !ok;
    ++negative;
  }
  char line[160];
  snprintf(line, sizeof(line), "cortex-m7 vectors: %d golden, %d negative, %d checks\n%d passed, %d failed\n", golden,
           negative, g_checks, golden + negative - failed_vectors, failed_vectors);
  print(line);
  tf::qemu::semihost_exit(g_failed ? 1 : 0);
}
