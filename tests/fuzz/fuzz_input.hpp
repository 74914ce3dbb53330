// Helpers shared by the fuzz targets: a byte reader over the fuzzer's input that never fails
// (reads past the end return zeros, so every input is a complete, deterministic scenario), a
// float source that mostly yields values in a meaningful range but can yield NaN, infinities,
// huge, tiny and raw bit patterns, and the check macro every target uses.
//
// Test code (host): may abort; nothing here allocates.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace uvp::fuzz {

// A failed invariant is a finding: print where and abort so libFuzzer records the input.
#define UVP_FUZZ_CHECK(cond)                                                              \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "UVP_FUZZ_CHECK failed: %s at %s:%d\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)

// UVP_FUZZ_DEBUG=1 in the environment: targets print what an input did (for checking that the
// seeds reach what they are meant to; never set during fuzzing).
inline bool debugEnabled() {
  static const bool on = std::getenv("UVP_FUZZ_DEBUG") != nullptr;
  return on;
}

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }

  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() {
    const auto lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::uint64_t u64() {
    const std::uint64_t lo = u32();
    return lo | (static_cast<std::uint64_t>(u32()) << 32);
  }
  bool flag() { return (u8() & 1u) != 0; }
  // Copies up to n bytes (zeros past the end).
  void bytes(std::uint8_t* out, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) out[i] = u8();
  }
  float rawFloat() {
    const std::uint32_t bits = u32();
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  // Uniform in [lo, hi] from 16 bits.
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * (static_cast<float>(u16()) / 65535.0f);
  }
  // One selector byte: mostly uniform in [lo, hi]; sometimes a special value.
  float value(float lo, float hi) {
    const std::uint8_t sel = u8();
    if (sel < 224) return uniform(lo, hi);
    switch (sel & 15u) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -std::numeric_limits<float>::infinity();
      case 3: return 3.0e38f;
      case 4: return -3.0e38f;
      case 5: return 1.0e-40f;  // denormal
      case 6: return -0.0f;
      case 7: return lo;
      case 8: return hi;
      case 9: return 1.0e7f;
      case 10: return -1.0e7f;
      default: return rawFloat();
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace uvp::fuzz
