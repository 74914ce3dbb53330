// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final xor 0xFF, no reflection), as AUTOSAR E2E
// profile 1 and 11 use. Check value: crc8J1850("123456789") == 0x4B.
// Table-driven, constexpr, O(n), cannot fail, thread-safe (pure).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace uvp::proto {

inline constexpr std::uint8_t kCrc8Poly = 0x1D;
inline constexpr std::uint8_t kCrc8Init = 0xFF;
inline constexpr std::uint8_t kCrc8XorOut = 0xFF;

namespace detail {
constexpr std::array<std::uint8_t, 256> makeCrc8Table() {
  std::array<std::uint8_t, 256> t{};
  for (std::size_t i = 0; i < 256; ++i) {
    std::uint8_t c = static_cast<std::uint8_t>(i);
    for (int b = 0; b < 8; ++b) {
      c = static_cast<std::uint8_t>((c & 0x80u) != 0 ? (c << 1) ^ kCrc8Poly : (c << 1));
    }
    t[i] = c;
  }
  return t;
}
inline constexpr std::array<std::uint8_t, 256> kCrc8Table = makeCrc8Table();
}  // namespace detail

// Continues a CRC register over `n` bytes (no init, no final xor): for chaining.
constexpr std::uint8_t crc8Update(std::uint8_t reg, const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) reg = detail::kCrc8Table[reg ^ data[i]];
  return reg;
}

// Whole CRC over one buffer.
constexpr std::uint8_t crc8J1850(const std::uint8_t* data, std::size_t n) {
  return static_cast<std::uint8_t>(crc8Update(kCrc8Init, data, n) ^ kCrc8XorOut);
}

// The E2E CRC of a frame: over the data id (low byte, high byte) then payload[1..len).
constexpr std::uint8_t e2eCrc(std::uint16_t data_id, const std::uint8_t* payload, std::size_t len) {
  const std::uint8_t id[2] = {static_cast<std::uint8_t>(data_id & 0xFFu),
                              static_cast<std::uint8_t>(data_id >> 8)};
  std::uint8_t reg = crc8Update(kCrc8Init, id, 2);
  if (len > 1) reg = crc8Update(reg, payload + 1, len - 1);
  return static_cast<std::uint8_t>(reg ^ kCrc8XorOut);
}

}  // namespace uvp::proto
