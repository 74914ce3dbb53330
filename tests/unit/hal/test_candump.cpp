// candump -l log lines: exact format, round trips, rejection of bad lines, file writer/reader.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include <unistd.h>

#include "hal/candump_log.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::hal;

namespace {
CanFrame mk(std::uint32_t id, bool ext, bool fd, bool brs, std::initializer_list<int> bytes,
            std::int64_t t) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.fd = fd;
  f.brs = brs;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  f.timestamp_us = t;
  return f;
}
std::string fmt(const CanFrame& f, const char* iface = "vcan0") {
  char buf[kCandumpMaxLine];
  const std::size_t n = formatCandump(f, iface, buf, sizeof buf);
  return std::string(buf, n);
}
}  // namespace

TEST_CASE("HAL-06 candump lines are written exactly in candump -l format", "[hal][HAL-06]") {
  CHECK(fmt(mk(0x123, false, false, false, {0xDE, 0xAD, 0xBE, 0xEF}, 1700000000123456)) ==
        "(1700000000.123456) vcan0 123#DEADBEEF\n");
  CHECK(fmt(mk(0x1ABCDEF0, true, false, false, {0x01}, 5)) == "(0.000005) vcan0 1ABCDEF0#01\n");
  CHECK(fmt(mk(0x050, false, true, true, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xAA, 0xBB, 0xCC}, 2000000),
            "can1") == "(2.000000) can1 050##1112233445566778899AABBCC\n");
  CHECK(fmt(mk(0x7FF, false, false, false, {}, 0)) == "(0.000000) vcan0 7FF#\n");
  char tiny[10];
  CHECK(formatCandump(mk(0x123, false, false, false, {1, 2}, 0), "vcan0", tiny, sizeof tiny) == 0);
  CHECK(fmt(mk(0x123, false, false, false, {1}, 0), "a_name_far_too_long") == "");
}

TEST_CASE("HAL-07 candump lines parse back to the same frame (random classic/FD, std/ext)", "[hal][HAL-07]") {
  std::mt19937 rng(42);
  const std::uint8_t fd_lens[] = {0, 1, 5, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int k = 0; k < 500; ++k) {
    CanFrame f;
    f.extended = (rng() & 1u) != 0;
    f.fd = (rng() & 1u) != 0;
    f.brs = f.fd && (rng() & 1u) != 0;
    f.id = rng() & (f.extended ? kCanExtIdMax : kCanStdIdMax);
    f.len = f.fd ? fd_lens[rng() % sizeof fd_lens] : static_cast<std::uint8_t>(rng() % 9);
    for (std::uint8_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
    f.timestamp_us = static_cast<std::int64_t>(rng()) * 1000 + (rng() % 1000);
    const std::string line = fmt(f, "vcan1");
    REQUIRE_FALSE(line.empty());
    CanFrame g;
    char iface[kCandumpMaxIface];
    REQUIRE(parseCandump(line.c_str(), line.size(), g, iface, sizeof iface) == LogStatus::ok);
    CHECK(std::string(iface) == "vcan1");
    CHECK(g.id == f.id);
    CHECK(g.extended == f.extended);
    CHECK(g.fd == f.fd);
    CHECK(g.brs == f.brs);
    CHECK(g.len == f.len);
    CHECK(std::memcmp(g.data.data(), f.data.data(), f.len) == 0);
    CHECK(g.timestamp_us == f.timestamp_us);
  }
}

TEST_CASE("HAL-07 malformed and unsupported candump lines are rejected", "[hal][HAL-07]") {
  CanFrame g;
  const char* bad[] = {"", "garbage", "(17.12345) vcan0 123#00", "(17.123456) vcan0 12#00",
                       "(17.123456) vcan0 123#0", "(17.123456) vcan0 123#0011223344556677889",
                       "(17.123456) vcan0 800#00", "(17.123456) vcan0 123##X00", "(17.123456)  123#00",
                       "(17.123456) vcan0 123##1" "0011223344556677" "88",  // FD length 9
                       "(17.123456) vcan0 123#zz"};
  for (const char* line : bad) {
    INFO(line);
    CHECK(parseCandump(line, 200, g, nullptr, 0) == LogStatus::malformed);
  }
  CHECK(parseCandump("(17.123456) vcan0 123#R", 200, g, nullptr, 0) == LogStatus::unsupported);
  CHECK(parseCandump("(17.123456) vcan0 20000080#0000000000000000", 200, g, nullptr, 0) == LogStatus::unsupported);
  CHECK(parseCandump("(17.123456) vcan0 123#00\r\n", 200, g, nullptr, 0) == LogStatus::ok);
}

TEST_CASE("HAL-08 candump file writer and reader round-trip a log", "[hal][HAL-08]") {
  char path[] = "/tmp/uvp_candump_XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  (void)close(fd);
  {
    CandumpWriter w;
    REQUIRE(w.open(path) == LogStatus::ok);
    for (int i = 0; i < 50; ++i) {
      const bool fd_frame = (i % 3) == 0;
      CanFrame f = mk(static_cast<std::uint32_t>(0x40 + i), i % 2 == 1, fd_frame, fd_frame,
                      {i, i + 1, i + 2, i + 3, i + 4, i + 5, i + 6, i + 7}, 1000000LL * i + i);
      REQUIRE(w.write(f, "vcan0") == LogStatus::ok);
    }
    CHECK(w.lines() == 50);
  }
  CandumpReader r;
  REQUIRE(r.open(path) == LogStatus::ok);
  CanFrame g;
  char iface[kCandumpMaxIface];
  int n = 0;
  while (r.next(g, iface, sizeof iface) == LogStatus::ok) {
    CHECK(g.id == static_cast<std::uint32_t>(0x40 + n));
    CHECK(g.timestamp_us == 1000000LL * n + n);
    CHECK(g.data[7] == n + 7);
    ++n;
  }
  CHECK(n == 50);
  CHECK(r.next(g, iface, sizeof iface) == LogStatus::end);
  std::remove(path);
  CandumpReader missing;
  CHECK(missing.open("/nonexistent/dir/x.log") == LogStatus::io_error);
}

TEST_CASE("HAL-08 formatting and parsing lines never allocate", "[hal][HAL-08]") {
  CanFrame f = mk(0x123, false, true, true, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, 123456789);
  char buf[kCandumpMaxLine];
  CanFrame g;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100; ++i) {
      const std::size_t n = formatCandump(f, "vcan0", buf, sizeof buf);
      if (parseCandump(buf, n, g, nullptr, 0) != LogStatus::ok) break;
    }
  });
  CHECK(g.len == 12);
}
