#include "protocols/codec.hpp"

namespace uvp::proto {

const char* describe(CodecStatus status) {
  switch (status) {
    case CodecStatus::ok: return "ok";
    case CodecStatus::wrong_id: return "wrong identifier";
    case CodecStatus::wrong_format: return "wrong frame format (classic/FD)";
    case CodecStatus::wrong_length: return "wrong length";
    case CodecStatus::bad_crc: return "bad E2E CRC";
    case CodecStatus::out_of_range: return "value out of range";
    case CodecStatus::not_finite: return "value not finite";
    case CodecStatus::bad_counter: return "counter above 15";
    case CodecStatus::bad_definition: return "signal does not fit its frame (message-set error)";
  }
  return "unknown codec status";
}

namespace {
// Calls piece(byte, shift, take, done) for each byte-aligned piece of the field [start_bit,
// start_bit + bits): `take` bits of the value, from value bit `done` on, go to byte `byte` from
// its bit `shift` on (little-endian bit order, DBC @1, Intel). At most 9 pieces for 64 bits.
template <typename Piece>
void forEachBytePiece(std::uint16_t start_bit, std::uint8_t bits, Piece&& piece) {
  std::size_t pos = start_bit;
  unsigned done = 0;
  while (done < bits) {  // bound: bits / 8 + 2 pieces
    const unsigned shift = static_cast<unsigned>(pos % 8u);
    const unsigned left = bits - done;
    const unsigned take = left < 8u - shift ? left : 8u - shift;
    piece(pos / 8u, shift, take, done);
    pos += take;
    done += take;
  }
}
}  // namespace

bool putBits(std::uint8_t* data, std::size_t len, std::uint16_t start_bit, std::uint8_t bits,
             std::uint64_t raw) {
  if (bits == 0 || bits > 64) return false;
  if (static_cast<std::size_t>(start_bit) + bits > len * 8u) return false;
  forEachBytePiece(start_bit, bits,
                   [&](std::size_t byte, unsigned shift, unsigned take, unsigned done) {
                     const unsigned mask = ((1u << take) - 1u) << shift;
                     const unsigned chunk = (static_cast<unsigned>(raw >> done) << shift) & mask;
                     data[byte] = static_cast<std::uint8_t>((data[byte] & ~mask) | chunk);
                   });
  return true;
}

bool getBits(const std::uint8_t* data, std::size_t len, std::uint16_t start_bit, std::uint8_t bits,
             std::uint64_t& raw) {
  if (bits == 0 || bits > 64) return false;
  if (static_cast<std::size_t>(start_bit) + bits > len * 8u) return false;
  std::uint64_t v = 0;
  forEachBytePiece(
      start_bit, bits, [&](std::size_t byte, unsigned shift, unsigned take, unsigned done) {
        const unsigned field = (static_cast<unsigned>(data[byte]) >> shift) & ((1u << take) - 1u);
        v |= static_cast<std::uint64_t>(field) << done;
      });
  raw = v;
  return true;
}

namespace {
// Half a resolution step of tolerance: a value that rounds onto the limit is accepted.
bool inRange(double phys, const SignalDef& s) {
  const double tol = 0.5 * s.factor;
  return phys >= s.min - tol && phys <= s.max + tol;
}
}  // namespace

CodecStatus physToRaw(double phys, const SignalDef& s, std::uint64_t& raw) {
  if (!std::isfinite(phys)) return CodecStatus::not_finite;
  if (s.factor <= 0.0 || s.bits == 0 || s.bits > 63) return CodecStatus::bad_definition;
  if (!inRange(phys, s)) return CodecStatus::out_of_range;
  const double scaled = std::round((phys - s.offset) / s.factor);
  const double span = std::ldexp(1.0, s.bits);  // 2^bits
  if (s.is_signed) {
    if (scaled < -0.5 * span || scaled > 0.5 * span - 1.0) return CodecStatus::out_of_range;
    const auto v = static_cast<std::int64_t>(scaled);
    raw = static_cast<std::uint64_t>(v) & ((std::uint64_t{1} << s.bits) - 1u);
  } else {
    if (scaled < 0.0 || scaled > span - 1.0) return CodecStatus::out_of_range;
    raw = static_cast<std::uint64_t>(scaled);
  }
  return CodecStatus::ok;
}

CodecStatus rawToPhys(std::uint64_t raw, const SignalDef& s, double& phys) {
  if (s.factor <= 0.0 || s.bits == 0 || s.bits > 63) return CodecStatus::bad_definition;
  double v = 0.0;
  if (s.is_signed) {
    const std::uint64_t sign = std::uint64_t{1} << (s.bits - 1);
    // Two's complement sign extension of a `bits`-wide field.
    const std::int64_t sv = static_cast<std::int64_t>((raw ^ sign)) - static_cast<std::int64_t>(sign);
    v = static_cast<double>(sv);
  } else {
    v = static_cast<double>(raw);
  }
  const double p = v * s.factor + s.offset;
  if (!inRange(p, s)) return CodecStatus::out_of_range;
  phys = p;
  return CodecStatus::ok;
}

std::size_t findMessage(std::uint32_t id, bool extended) {
  for (std::size_t i = 0; i < kMessageCount; ++i) {
    if (kMessages[i].id == id && kMessages[i].extended == extended) return i;
  }
  return kMessageCount;
}

std::size_t rxFilters(Node node, hal::CanFilter* out, std::size_t cap) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kMessageCount && n < cap; ++i) {
    const MessageDef& m = kMessages[i];
    if ((m.receivers & nodeBit(node)) == 0) continue;
    out[n++] = hal::exactFilter(m.id, m.extended);
  }
  return n;
}

}  // namespace uvp::proto
