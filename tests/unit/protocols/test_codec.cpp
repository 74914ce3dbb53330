// Codec tests: message-set consistency, round trips at the range limits for every message,
// refusal of out-of-range values, rejection of wrong ids/lengths/formats/CRCs, no allocation.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "protocols/channel.hpp"
#include "protocols/codec.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::proto;
using uvp::hal::CanFrame;

namespace {

enum class Fill { min, max, mid };

// Sets every field of a message to its signal's min, max or midpoint.
struct Setter {
  Fill mode;
  template <typename T>
  bool operator()(T& v, const SignalDef& s) {
    double p = mode == Fill::min ? s.min : mode == Fill::max ? s.max : 0.5 * (s.min + s.max);
    if constexpr (std::is_same_v<T, std::uint64_t>) {
      v = mode == Fill::min ? 0u : mode == Fill::max ? std::numeric_limits<std::uint64_t>::max()
                                                     : 0x0123456789ABCDEFull;
    } else if constexpr (std::is_same_v<T, bool>) {
      v = mode == Fill::max;
    } else if constexpr (std::is_enum_v<T>) {
      v = static_cast<T>(static_cast<std::underlying_type_t<T>>(std::llround(std::floor(p))));
    } else if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(p);
    } else {
      v = static_cast<T>(std::llround(std::floor(p)));
    }
    return true;
  }
};

// Collects the fields of a message as doubles (exact for 64-bit ints through a side array).
struct Collector {
  double values[32] = {};
  std::uint64_t exact[32] = {};
  double tol[32] = {};
  std::size_t n = 0;
  template <typename T>
  bool operator()(const T& v, const SignalDef& s) {
    if constexpr (std::is_same_v<T, std::uint64_t>) {
      exact[n] = v;
    } else if constexpr (std::is_enum_v<T>) {
      values[n] = static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
    } else {
      values[n] = static_cast<double>(v);
    }
    tol[n] = 0.5 * s.factor + 1e-6 * std::fabs(values[n]);
    ++n;
    return true;
  }
};

template <typename Msg>
void roundTrip(Fill mode) {
  Msg in{};
  Setter setter{mode};
  REQUIRE(visitFields(in, setter));
  CanFrame f;
  const MessageDef& def = messageDef<Msg>();
  INFO(def.name << " fill " << static_cast<int>(mode));
  REQUIRE(encode(in, 7, f) == CodecStatus::ok);
  CHECK(f.id == def.id);
  CHECK(f.fd == def.fd);
  CHECK(f.len == def.len);
  Msg out{};
  std::uint8_t counter = 0;
  REQUIRE(decode(f, out, counter) == CodecStatus::ok);
  CHECK(counter == 7);
  Collector a, b;
  REQUIRE(visitFields(in, a));
  REQUIRE(visitFields(out, b));
  REQUIRE(a.n == def.signal_count);
  for (std::size_t i = 0; i < a.n; ++i) {
    INFO("signal " << def.signals[i].name);
    CHECK(a.exact[i] == b.exact[i]);
    CHECK(std::fabs(a.values[i] - b.values[i]) <= a.tol[i]);
  }
}

template <typename Msg>
void roundTripAll() {
  roundTrip<Msg>(Fill::min);
  roundTrip<Msg>(Fill::max);
  roundTrip<Msg>(Fill::mid);
}

NavStateMsg sampleNav() {
  NavStateMsg n;
  n.north_m = 12345.67f;
  n.east_m = -31999.99f;
  n.depth_m = 1.5f;
  n.yaw_rad = -3.1f;
  n.roll_rad = 0.05f;
  n.pitch_rad = -0.02f;
  n.surge_mps = 0.4f;
  n.valid = true;
  n.time_of_validity_us = 1234567890123ull;
  return n;
}

}  // namespace

TEST_CASE("PROTO-01 message set is consistent: unique ids and data ids, signals inside their frame, no overlaps",
          "[protocols][PROTO-01]") {
  for (std::size_t i = 0; i < kMessageCount; ++i) {
    const MessageDef& m = kMessages[i];
    INFO("message " << m.name);
    CHECK(uvp::hal::validLength(m.fd, m.len));
    CHECK(m.id <= (m.extended ? uvp::hal::kCanExtIdMax : uvp::hal::kCanStdIdMax));
    CHECK(m.len >= 2);
    CHECK(m.receivers != 0);
    CHECK((m.receivers & nodeBit(m.sender)) == 0);
    if (m.period_ms > 0) CHECK(m.timeout_ms > m.period_ms);
    for (std::size_t j = i + 1; j < kMessageCount; ++j) {
      CHECK(m.id != kMessages[j].id);
      CHECK(m.data_id != kMessages[j].data_id);
    }
    // Bit occupancy: E2E header (16 bits) plus every signal, each bit used once.
    bool used[512] = {};
    for (int b = 0; b < 16; ++b) used[b] = true;
    for (std::size_t k = 0; k < m.signal_count; ++k) {
      const SignalDef& s = m.signals[k];
      INFO("signal " << s.name);
      REQUIRE(s.bits >= 1);
      REQUIRE(s.bits <= 64);
      REQUIRE(s.start_bit + s.bits <= m.len * 8);
      for (int b = s.start_bit; b < s.start_bit + s.bits; ++b) {
        CHECK_FALSE(used[b]);
        used[b] = true;
      }
      CHECK(s.min <= s.max);
      CHECK(s.factor > 0.0);
      // The raw field can hold every value in [min, max].
      if (s.bits < 64) {
        const double span = std::ldexp(1.0, s.bits);
        const double raw_min = std::round((s.min - s.offset) / s.factor);
        const double raw_max = std::round((s.max - s.offset) / s.factor);
        if (s.is_signed) {
          CHECK(raw_min >= -0.5 * span);
          CHECK(raw_max <= 0.5 * span - 1);
        } else {
          CHECK(raw_min >= 0);
          CHECK(raw_max <= span - 1);
        }
      }
    }
  }
}

TEST_CASE("PROTO-02 every message round-trips at its range limits and midpoint", "[protocols][PROTO-02]") {
#define UVP_TEST_ROUNDTRIP(Name, ...) roundTripAll<Name##Msg>();
  UVP_MESSAGES(UVP_TEST_ROUNDTRIP)
#undef UVP_TEST_ROUNDTRIP
}

TEST_CASE("PROTO-02 value ranges required by the mission: +-32 km at 1 cm, 200 m box", "[protocols][PROTO-02]") {
  NavStateMsg n = sampleNav();
  CanFrame f;
  REQUIRE(encode(n, 0, f) == CodecStatus::ok);
  NavStateMsg d;
  REQUIRE(decode(f, d) == CodecStatus::ok);
  CHECK(std::fabs(d.north_m - 12345.67f) < 0.006f);
  CHECK(std::fabs(d.east_m + 31999.99f) < 0.006f);
  CHECK(d.time_of_validity_us == 1234567890123ull);
  CHECK(d.valid);
  MissionConfigureMsg c;
  c.origin_north_m = -32000.0f;
  c.origin_east_m = 32000.0f;
  c.size_north_m = 200.0f;
  c.size_east_m = 200.0f;
  c.resolution_m = 0.5f;
  c.depth_m = 1.5f;
  c.camera_side = uvp::CameraSide::right;
  REQUIRE(encode(c, 1, f) == CodecStatus::ok);
  MissionConfigureMsg cd;
  REQUIRE(decode(f, cd) == CodecStatus::ok);
  CHECK(cd.size_north_m == Approx(200.0f).margin(0.005));
  CHECK(cd.resolution_m == Approx(0.5f).margin(0.0005));
  CHECK(cd.camera_side == uvp::CameraSide::right);
  CHECK(cd.origin_north_m == Approx(-32000.0f).margin(0.005));
}

TEST_CASE("PROTO-03 encode refuses out-of-range, non-finite values and bad counters, frame untouched",
          "[protocols][PROTO-03]") {
  CanFrame f;
  f.id = 0x7AB;
  NavStateMsg n = sampleNav();
  n.north_m = 32000.1f;
  CHECK(encode(n, 0, f) == CodecStatus::out_of_range);
  n = sampleNav();
  n.yaw_rad = std::numeric_limits<float>::quiet_NaN();
  CHECK(encode(n, 0, f) == CodecStatus::not_finite);
  n = sampleNav();
  n.depth_m = -10.5f;
  CHECK(encode(n, 0, f) == CodecStatus::out_of_range);
  CHECK(encode(sampleNav(), 16, f) == CodecStatus::bad_counter);
  SetpointsMsg sp;
  sp.surge_mps = 2.1f;
  CHECK(encode(sp, 0, f) == CodecStatus::out_of_range);
  MissionControlMsg mc;
  mc.command = MissionCommand::configure;  // 0 is outside MissionControl's [1, 4]
  CHECK(encode(mc, 0, f) == CodecStatus::out_of_range);
  CHECK(f.id == 0x7AB);
}

TEST_CASE("PROTO-04 decode rejects wrong id, format, length and range, and unknown ids", "[protocols][PROTO-04]") {
  CanFrame f;
  REQUIRE(encode(sampleNav(), 3, f) == CodecStatus::ok);
  NavStateMsg n;
  CanFrame g = f;
  g.id = 0x051;
  CHECK(decode(g, n) == CodecStatus::wrong_id);
  g = f;
  g.extended = true;
  CHECK(decode(g, n) == CodecStatus::wrong_id);
  g = f;
  g.fd = false;
  CHECK(decode(g, n) == CodecStatus::wrong_format);
  for (std::uint8_t len : {0, 8, 24, 48, 64}) {
    g = f;
    g.len = len;
    CHECK(decode(g, n) == CodecStatus::wrong_length);
  }
  // A valid CRC over an out-of-range value (command 9): rejected by range, not trusted.
  MissionControlMsg mc;
  mc.command = MissionCommand::start;
  REQUIRE(encode(mc, 0, g) == CodecStatus::ok);
  g.data[3] = 9;
  g.data[0] = e2eCrc(messageDef<MissionControlMsg>().data_id, g.data.data(), g.len);
  CHECK(decode(g, mc) == CodecStatus::out_of_range);
  CHECK(findMessage(0x7FF, false) == kMessageCount);
  CHECK(findMessage(0x050, true) == kMessageCount);
  CHECK(findMessage(0x050, false) == static_cast<std::size_t>(MessageIndex::NavState));
}

TEST_CASE("PROTO-05 every single-bit error and every byte error is caught by the CRC", "[protocols][PROTO-05]") {
  CanFrame f;
  REQUIRE(encode(sampleNav(), 5, f) == CodecStatus::ok);
  NavStateMsg n;
  for (int bit = 0; bit < f.len * 8; ++bit) {
    CanFrame g = f;
    g.data[bit / 8] = static_cast<std::uint8_t>(g.data[bit / 8] ^ (1u << (bit % 8)));
    INFO("bit " << bit);
    CHECK(decode(g, n) == CodecStatus::bad_crc);
  }
  for (int byte = 1; byte < f.len; ++byte) {
    for (int v = 1; v < 256; v += 37) {
      CanFrame g = f;
      g.data[byte] = static_cast<std::uint8_t>(g.data[byte] ^ v);
      CHECK(decode(g, n) == CodecStatus::bad_crc);
    }
  }
}

TEST_CASE("PROTO-05 the data id is part of the CRC: a frame relabelled as another message fails", "[protocols][PROTO-05]") {
  SetpointsMsg sp;
  sp.surge_mps = 0.3f;
  sp.heading_rad = 1.0f;
  sp.depth_m = 2.0f;
  CanFrame f;
  REQUIRE(encode(sp, 1, f) == CodecStatus::ok);
  f.id = messageDef<ServoCommandMsg>().id;  // same length, same format
  ServoCommandMsg sc;
  CHECK(decode(f, sc) == CodecStatus::bad_crc);
}

TEST_CASE("PROTO-06 CRC-8 SAE J1850 matches the published check values", "[protocols][PROTO-06]") {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(crc8J1850(check, sizeof check) == 0x4B);
  // AUTOSAR SWS CRC Library, CRC8 (SAE J1850) examples.
  const std::uint8_t a[] = {0x00, 0x00, 0x00, 0x00};
  const std::uint8_t b[] = {0xF2, 0x01, 0x83};
  const std::uint8_t c[] = {0x0F, 0xAA, 0x00, 0x55};
  const std::uint8_t d[] = {0xFF, 0xFF, 0xFF, 0xFF};
  CHECK(crc8J1850(a, sizeof a) == 0x59);
  CHECK(crc8J1850(b, sizeof b) == 0x37);
  CHECK(crc8J1850(c, sizeof c) == 0x79);
  CHECK(crc8J1850(d, sizeof d) == 0x74);
  // The E2E CRC is the plain CRC of data id (LE) followed by bytes 1..n-1.
  const std::uint8_t frame[] = {0x00, 0x11, 0x22, 0x33};
  const std::uint8_t manual[] = {0x50, 0x55, 0x11, 0x22, 0x33};
  CHECK(e2eCrc(0x5550, frame, sizeof frame) == crc8J1850(manual, sizeof manual));
}

TEST_CASE("PROTO-07 rx filters of a node are exactly the messages it receives", "[protocols][PROTO-07]") {
  uvp::hal::CanFilter flt[kMessageCount];
  const std::size_t n = rxFilters(Node::fw, flt, kMessageCount);
  std::size_t expected = 0;
  for (const MessageDef& m : kMessages) expected += (m.receivers & nodeBit(Node::fw)) != 0 ? 1 : 0;
  CHECK(n == expected);
  CHECK(n == 5);  // MissionControl, MissionConfigure, ServoStatus, SonarBeam, NavState
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t idx = findMessage(flt[i].id, flt[i].extended);
    REQUIRE(idx < kMessageCount);
    CHECK((kMessages[idx].receivers & nodeBit(Node::fw)) != 0);
    CHECK(flt[i].mask == uvp::hal::kCanStdIdMax);
  }
  CHECK(rxFilters(Node::fw, flt, 2) == 2);  // never writes beyond cap
}

TEST_CASE("PROTO-08 encode, decode and channels never allocate", "[protocols][PROTO-08]") {
  CanFrame f;
  NavStateMsg n = sampleNav();
  TxChannel<NavStateMsg> tx;
  RxChannel<NavStateMsg> rx;
  NavStateMsg out;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100; ++i) {
      if (tx.encode(n, f) != CodecStatus::ok) break;
      f.timestamp_us = i * 100000;
      if (!rx.receive(f, out).usable()) break;
      (void)rx.poll(i * 100000);
    }
  });
  CHECK(tx.encoded() == 100);
  CHECK(rx.e2e().counters().ok == 100);
  CHECK(out.time_of_validity_us == n.time_of_validity_us);
}

TEST_CASE("PROTO-13 putBits and getBits agree with a bit-by-bit reference at every position",
          "[protocols][PROTO-13]") {
  // Every start bit of an FD payload and every field width that fits, with a value that has
  // both bit states in every byte lane, over a background of another pattern: field bit i must
  // be payload bit start + i (Intel order), and no other bit may change.
  constexpr std::size_t kLen = 64;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state]() {  // xorshift64: a different value for every field
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  std::size_t fields = 0, mismatches = 0;
  for (unsigned start = 0; start < kLen * 8; ++start) {
    for (unsigned bits = 1; bits <= 64 && start + bits <= kLen * 8; ++bits) {
      std::uint8_t buf[kLen], before[kLen];
      for (std::size_t i = 0; i < kLen; ++i) before[i] = buf[i] = static_cast<std::uint8_t>(next());
      const std::uint64_t raw = next();
      REQUIRE(putBits(buf, kLen, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits), raw));
      for (unsigned bit = 0; bit < kLen * 8; ++bit) {
        const bool got = ((buf[bit / 8] >> (bit % 8)) & 1u) != 0;
        const bool want = bit >= start && bit < start + bits ? ((raw >> (bit - start)) & 1u) != 0
                                                             : ((before[bit / 8] >> (bit % 8)) & 1u) != 0;
        if (got != want) ++mismatches;
      }
      std::uint64_t back = 0;
      REQUIRE(getBits(buf, kLen, static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(bits), back));
      const std::uint64_t mask = bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1u;
      if (back != (raw & mask)) ++mismatches;
      ++fields;
    }
  }
  CHECK(fields == 30752);  // 64 widths at each of the first 449 starts, then 63 down to 1
  CHECK(mismatches == 0);
  // Fields that leave the buffer, or have no width or more than 64 bits, are refused untouched.
  std::uint8_t buf[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  std::uint64_t raw = 0;
  CHECK_FALSE(putBits(buf, 8, 60, 5, ~std::uint64_t{0}));
  CHECK_FALSE(putBits(buf, 8, 0, 0, 1));
  CHECK_FALSE(putBits(buf, 8, 0, 65, 1));
  CHECK_FALSE(getBits(buf, 8, 57, 8, raw));
  const std::uint8_t expected[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(std::memcmp(buf, expected, 8) == 0);
}
