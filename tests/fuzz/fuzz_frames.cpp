// fuzz_frames: arbitrary CAN frames (identifier, format, FD flag, length, payload, receive time)
// through the decoder of every message of the set, each behind its own RxChannel (codec + E2E
// checker), plus the bit-field primitives and a free-standing E2E checker.
//
// Input: a sequence of frame records
//   flags(1): bit0 extended, bit1 fd, bit2 brs, bit3 identifier from the message table
//             (bits 4..7 pick the message) instead of 4 raw bytes, bit 3 of the next byte...
//   [id(4)]   when bit3 is clear
//   len(1)    any 0..255 (a frame claiming more than 64 bytes must be rejected, not read)
//   dt(1)     receive-time step in ms
//   fix(1)    bit0: write the correct CRC for the message the id names (so the fuzzer gets past
//             the CRC to the range checks and the counter logic); bits 1..4: counter nibble
//   data(min(len, 64))
// Invariants checked per frame:
//   - decode of a message other than the one the id names never succeeds;
//   - a frame that decodes re-encodes (encode accepts every decoded value) and encode o decode is
//     idempotent (the re-encoded frame decodes and re-encodes to the same bytes);
//   - each RxChannel's counters add up: E2E ok + jumps + repeated = frames decoded, bad_crc =
//     frames with bad CRC, rejected = the other codec errors; a usable frame refreshes lastRxUs;
//   - putBits / getBits round-trip any field that fits, bit i of it at payload bit start + i.
// fuzz-libs: uvp_protocols
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <tuple>

#include "hal/can_frame.hpp"
#include "protocols/channel.hpp"
#include "protocols/codec.hpp"
#include "protocols/crc8.hpp"
#include "protocols/e2e.hpp"
#include "protocols/message_set.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace uvp;
using namespace uvp::proto;

namespace {

// Per message type: its channel and what the channel's counters must add up to.
template <typename Msg>
struct Probe {
  RxChannel<Msg> rx{};
  std::uint32_t decoded = 0;    // codec ok
  std::uint32_t bad_crc = 0;
  std::uint32_t rejected = 0;   // every other codec error
  std::uint32_t usable = 0;

  void run(const hal::CanFrame& f, std::int64_t now_us) {
    // 1. Pure decode and the encode round trip.
    Msg m{};
    std::uint8_t counter = 0xFF;
    const CodecStatus s = decode(f, m, counter);
    const MessageDef& def = messageDef<Msg>();
    if (fuzz::debugEnabled() && (s == CodecStatus::ok || f.id == def.id)) {
      std::fprintf(stderr, "%s: %s\n", def.name, describe(s));
    }
    if (s == CodecStatus::ok) {
      UVP_FUZZ_CHECK(f.id == def.id && f.extended == def.extended && f.fd == def.fd);
      UVP_FUZZ_CHECK(f.len == def.len);
      UVP_FUZZ_CHECK(counter <= kCounterMask);
      UVP_FUZZ_CHECK(findMessage(f.id, f.extended) ==
                     static_cast<std::size_t>(MessageTraits<Msg>::kIndex));
      hal::CanFrame f1{};
      const CodecStatus e1 = encode(m, counter, f1);
      UVP_FUZZ_CHECK(e1 == CodecStatus::ok);
      UVP_FUZZ_CHECK(hal::validFrame(f1));
      Msg m2{};
      std::uint8_t c2 = 0xFF;
      UVP_FUZZ_CHECK(decode(f1, m2, c2) == CodecStatus::ok);
      UVP_FUZZ_CHECK(c2 == counter);
      hal::CanFrame f2{};
      UVP_FUZZ_CHECK(encode(m2, c2, f2) == CodecStatus::ok);
      UVP_FUZZ_CHECK(f1.len == f2.len);
      UVP_FUZZ_CHECK(std::memcmp(f1.data.data(), f2.data.data(), f1.len) == 0);
    } else {
      UVP_FUZZ_CHECK(counter == 0xFF);  // untouched on error
    }

    // 2. The channel: decode + E2E classification, counted.
    Msg out{};
    const RxResult r = rx.receive(f, out);
    UVP_FUZZ_CHECK(r.codec == s);
    if (s == CodecStatus::ok) {
      ++decoded;
    } else if (s == CodecStatus::bad_crc) {
      ++bad_crc;
      UVP_FUZZ_CHECK(r.e2e == E2eStatus::bad_crc);
    } else {
      ++rejected;
    }
    if (r.usable()) {
      ++usable;
      UVP_FUZZ_CHECK(rx.e2e().lastRxUs() == f.timestamp_us);
      UVP_FUZZ_CHECK(!rx.e2e().isStale());
    }
    const E2eCounters& c = rx.e2e().counters();
    UVP_FUZZ_CHECK(c.ok + c.jumps + c.repeated == decoded);
    UVP_FUZZ_CHECK(c.ok + c.jumps == usable);
    UVP_FUZZ_CHECK(c.bad_crc == bad_crc);
    UVP_FUZZ_CHECK(rx.rejected() == rejected);
    UVP_FUZZ_CHECK(c.lost_frames <= 14u * c.jumps);

    // 3. Timeout supervision at the current time.
    const E2eStatus p = rx.poll(now_us);
    if (!rx.e2e().everReceived()) UVP_FUZZ_CHECK(p == E2eStatus::no_data);
    if (p == E2eStatus::stale) {
      UVP_FUZZ_CHECK(def.timeout_ms > 0);
      UVP_FUZZ_CHECK(rx.e2e().isStale());
    }
  }
};

template <typename... Msgs>
struct AllProbes {
  std::tuple<Probe<Msgs>...> probes;
  void run(const hal::CanFrame& f, std::int64_t now_us) {
    std::apply([&](auto&... p) { (p.run(f, now_us), ...); }, probes);
  }
};

#define UVP_FUZZ_MSG_TYPE(Name, ...) Name##Msg,
// The trailing type repeats the first one: the macro list leaves a trailing comma.
using Probes = AllProbes<UVP_MESSAGES(UVP_FUZZ_MSG_TYPE) MissionControlMsg>;
#undef UVP_FUZZ_MSG_TYPE

void bitFields(fuzz::Reader& in) {
  std::array<std::uint8_t, hal::kCanFdMaxLen> buf{};
  in.bytes(buf.data(), buf.size());
  const std::size_t len = in.u8() % (hal::kCanFdMaxLen + 1);
  const std::uint16_t start = in.u16() % 600;
  const std::uint8_t bits = in.u8() % 70;
  const std::uint64_t raw = in.u64();
  std::array<std::uint8_t, hal::kCanFdMaxLen> before = buf;
  const bool put = putBits(buf.data(), len, start, bits, raw);
  const bool fits = bits >= 1 && bits <= 64 && static_cast<std::size_t>(start) + bits <= len * 8;
  UVP_FUZZ_CHECK(put == fits);
  if (!put) {
    UVP_FUZZ_CHECK(buf == before);
    return;
  }
  std::uint64_t back = 0;
  UVP_FUZZ_CHECK(getBits(buf.data(), len, start, bits, back));
  const std::uint64_t mask = bits == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1u);
  UVP_FUZZ_CHECK(back == (raw & mask));
  // Field bit i is payload bit start + i (Intel order); bits outside the field are untouched.
  for (std::size_t bit = 0; bit < buf.size() * 8; ++bit) {
    if (bit >= start && bit < static_cast<std::size_t>(start) + bits) {
      const bool in_field = ((buf[bit / 8] >> (bit % 8)) & 1u) != 0;
      UVP_FUZZ_CHECK(in_field == (((raw >> (bit - start)) & 1u) != 0));
      continue;
    }
    const bool a = ((buf[bit / 8] >> (bit % 8)) & 1u) != 0;
    const bool b = ((before[bit / 8] >> (bit % 8)) & 1u) != 0;
    UVP_FUZZ_CHECK(a == b);
  }
}

void freeChecker(fuzz::Reader& in) {
  // Any timeout (negative, zero, huge) and any sequence of events and times.
  E2eChecker chk(static_cast<std::int64_t>(in.u64()));
  std::int64_t t = static_cast<std::int64_t>(in.u32());
  std::uint32_t frames = 0;
  for (int i = 0; i < 64 && !in.empty(); ++i) {
    const std::uint8_t op = in.u8();
    t += static_cast<std::int64_t>(in.u16()) * 100;
    switch (op % 3) {
      case 0: {
        const E2eStatus s = chk.onFrame(op, t);
        ++frames;
        UVP_FUZZ_CHECK(s == E2eStatus::ok || s == E2eStatus::jump || s == E2eStatus::repeated);
        UVP_FUZZ_CHECK(chk.everReceived());
        break;
      }
      case 1: UVP_FUZZ_CHECK(chk.onBadCrc() == E2eStatus::bad_crc); break;
      default: {
        const E2eStatus s = chk.poll(t);
        UVP_FUZZ_CHECK(s == E2eStatus::stale || s == E2eStatus::fresh || s == E2eStatus::no_data);
        UVP_FUZZ_CHECK((s == E2eStatus::stale) == chk.isStale() || s != E2eStatus::stale);
        if ((op & 0x80u) != 0) chk.resync();
        break;
      }
    }
    const E2eCounters& c = chk.counters();
    UVP_FUZZ_CHECK(c.ok + c.jumps + c.repeated == frames);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);
  const std::uint8_t mode = in.u8();
  if (mode == 0xB1) {
    bitFields(in);
    return 0;
  }
  if (mode == 0xE2) {
    freeChecker(in);
    return 0;
  }
  // Frames into every channel. Static: about 1 KB of channels; re-made for every input so that
  // every input is an independent scenario.
  static Probes* probes = nullptr;
  alignas(Probes) static unsigned char storage[sizeof(Probes)];
  if (probes != nullptr) probes->~Probes();
  probes = new (storage) Probes{};

  std::int64_t now_us = 1000000;
  for (int n = 0; n < 256 && !in.empty(); ++n) {
    const std::uint8_t flags = in.u8();
    hal::CanFrame f{};
    f.extended = (flags & 1u) != 0;
    f.fd = (flags & 2u) != 0;
    f.brs = (flags & 4u) != 0;
    const MessageDef* def = nullptr;
    if ((flags & 8u) != 0) {
      def = &kMessages[(flags >> 4) % kMessageCount];
      f.id = def->id;
      // Mostly the message's real format, so that decoding gets past the first checks.
      if ((flags & 0x80u) == 0) {
        f.extended = def->extended;
        f.fd = def->fd;
      }
    } else {
      f.id = in.u32();
    }
    f.len = in.u8();
    now_us += static_cast<std::int64_t>(in.u8()) * 1000;
    f.timestamp_us = now_us;
    const std::uint8_t fix = in.u8();
    in.bytes(f.data.data(), f.len < hal::kCanFdMaxLen ? f.len : hal::kCanFdMaxLen);
    if (def != nullptr && (fix & 1u) != 0) {
      if ((fix & 0x40u) != 0) f.len = def->len;
      f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0u) | ((fix >> 1) & 0x0Fu));
      f.data[0] = e2eCrc(def->data_id, f.data.data(), def->len);
    }
    probes->run(f, now_us);
  }
  return 0;
}
