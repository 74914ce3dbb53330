// Encoding and decoding of the message set (protocols/message_set.hpp) into CAN frames.
//
//   hal::CanFrame f;
//   NavStateMsg nav{...};
//   CodecStatus s = encode(nav, counter, f);     // f: id, fd, len, payload, CRC, counter
//   CodecStatus d = decode(f, nav, counter);     // checks id, format, length, CRC, ranges
//
// Both walk the message's signal table: every signal is range-checked and written or read bit by
// bit within the frame's fixed length, so neither can overrun (a table error — a signal outside
// the frame — is caught by a static check in the unit tests and reported as bad_definition).
// O(total signal bits) <= 512 steps, never allocate, pure apart from the output arguments
// (thread-safe on distinct objects). The counter checks (repeats, jumps, staleness) are stateful
// and live in e2e.hpp; decode() only hands the counter out.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "hal/can_frame.hpp"
#include "protocols/crc8.hpp"
#include "protocols/message_set.hpp"

namespace uvp::proto {

enum class CodecStatus : std::uint8_t {
  ok = 0,
  wrong_id,        // decode: frame identifier/format (std/ext) is not this message's
  wrong_format,    // decode: classic frame for an FD message or the reverse
  wrong_length,    // decode: frame length differs from the message's length
  bad_crc,         // decode: E2E CRC mismatch
  out_of_range,    // a value outside its signal's [min, max] (encode refuses, decode rejects)
  not_finite,      // encode: NaN or infinity
  bad_counter,     // encode: counter > 15
  bad_definition,  // a signal does not fit its frame (a message-set error, never at run time)
};
const char* describe(CodecStatus status);

inline constexpr std::uint8_t kCounterMask = 0x0F;  // 4-bit rolling counter
inline constexpr std::uint16_t kFirstSignalBit = 16;

// Bit-level access within a payload (little endian / Intel). `bits` 1..64. Both return false
// when the field would leave the `len`-byte buffer (nothing written then).
bool putBits(std::uint8_t* data, std::size_t len, std::uint16_t start_bit, std::uint8_t bits,
             std::uint64_t raw);
bool getBits(const std::uint8_t* data, std::size_t len, std::uint16_t start_bit, std::uint8_t bits,
             std::uint64_t& raw);

// Physical value -> raw field bits for one signal, with range checks (ok, out_of_range,
// not_finite, bad_definition); raw -> physical (ok, out_of_range).
CodecStatus physToRaw(double phys, const SignalDef& s, std::uint64_t& raw);
CodecStatus rawToPhys(std::uint64_t raw, const SignalDef& s, double& phys);

// Index of the message with this identifier, or kMessageCount when unknown. O(messages).
std::size_t findMessage(std::uint32_t id, bool extended);

// Acceptance filters for everything `node` receives (exact ids). Returns how many were written
// (at most `cap`; all of them when cap >= kMessageCount). O(messages).
std::size_t rxFilters(Node node, hal::CanFilter* out, std::size_t cap);

namespace detail {

template <typename T>
double toDouble(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
  } else {
    return static_cast<double>(v);
  }
}

template <typename T>
CodecStatus fromDouble(double phys, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    out = phys != 0.0;
  } else if constexpr (std::is_enum_v<T>) {
    out = static_cast<T>(static_cast<std::underlying_type_t<T>>(std::llround(phys)));
  } else if constexpr (std::is_floating_point_v<T>) {
    out = static_cast<T>(phys);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    out = static_cast<std::uint64_t>(phys);  // not used: 64-bit fields take the exact path
  } else {
    out = static_cast<T>(std::llround(phys));
  }
  return CodecStatus::ok;
}

struct Packer {
  std::uint8_t* data;
  std::size_t len;
  CodecStatus status = CodecStatus::ok;
  template <typename T>
  bool operator()(const T& v, const SignalDef& s) {
    std::uint64_t raw = 0;
    if constexpr (std::is_same_v<T, std::uint64_t> || std::is_same_v<T, std::int64_t>) {
      // 64-bit integers stay exact (a double has 53 bits); only unit-factor fields are allowed.
      if (s.bits != 64 || s.factor != 1.0 || s.offset != 0.0) {
        status = CodecStatus::bad_definition;
        return false;
      }
      raw = static_cast<std::uint64_t>(v);
    } else {
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(v)) {
          status = CodecStatus::not_finite;
          return false;
        }
      }
      status = physToRaw(toDouble(v), s, raw);
      if (status != CodecStatus::ok) return false;
    }
    if (!putBits(data, len, s.start_bit, s.bits, raw)) {
      status = CodecStatus::bad_definition;
      return false;
    }
    return true;
  }
};

struct Unpacker {
  const std::uint8_t* data;
  std::size_t len;
  CodecStatus status = CodecStatus::ok;
  template <typename T>
  bool operator()(T& v, const SignalDef& s) {
    std::uint64_t raw = 0;
    if (!getBits(data, len, s.start_bit, s.bits, raw)) {
      status = CodecStatus::bad_definition;
      return false;
    }
    if constexpr (std::is_same_v<T, std::uint64_t> || std::is_same_v<T, std::int64_t>) {
      v = static_cast<T>(raw);
      return true;
    } else {
      double phys = 0.0;
      status = rawToPhys(raw, s, phys);
      if (status != CodecStatus::ok) return false;
      status = fromDouble(phys, v);
      return status == CodecStatus::ok;
    }
  }
};

}  // namespace detail

// Encodes `msg` with rolling counter `counter` (0..15) into `frame` (id, format, length, data,
// CRC; timestamp 0). On any error `frame` is left untouched. O(signal bits).
template <typename Msg>
CodecStatus encode(const Msg& msg, std::uint8_t counter, hal::CanFrame& frame) {
  const MessageDef& def = messageDef<Msg>();
  if (counter > kCounterMask) return CodecStatus::bad_counter;
  hal::CanFrame f{};
  f.id = def.id;
  f.extended = def.extended;
  f.fd = def.fd;
  f.brs = def.fd;
  f.len = def.len;
  detail::Packer packer{f.data.data(), def.len};
  if (!visitFields(msg, packer)) return packer.status;
  f.data[1] = static_cast<std::uint8_t>(counter & kCounterMask);
  f.data[0] = e2eCrc(def.data_id, f.data.data(), def.len);
  frame = f;
  return CodecStatus::ok;
}

// Decodes `frame` into `msg` and hands out its rolling counter. Checks, in this order:
// identifier and format, FD flag, length, CRC, every signal's range. On any error `msg` and
// `counter` are left untouched. O(signal bits).
template <typename Msg>
CodecStatus decode(const hal::CanFrame& frame, Msg& msg, std::uint8_t& counter) {
  const MessageDef& def = messageDef<Msg>();
  if (frame.id != def.id || frame.extended != def.extended) return CodecStatus::wrong_id;
  if (frame.fd != def.fd) return CodecStatus::wrong_format;
  if (frame.len != def.len) return CodecStatus::wrong_length;
  if (e2eCrc(def.data_id, frame.data.data(), def.len) != frame.data[0]) return CodecStatus::bad_crc;
  Msg out{};
  detail::Unpacker unpacker{frame.data.data(), def.len};
  if (!visitFields(out, unpacker)) return unpacker.status;
  msg = out;
  counter = static_cast<std::uint8_t>(frame.data[1] & kCounterMask);
  return CodecStatus::ok;
}

template <typename Msg>
CodecStatus decode(const hal::CanFrame& frame, Msg& msg) {
  std::uint8_t counter = 0;
  return decode(frame, msg, counter);
}

}  // namespace uvp::proto
