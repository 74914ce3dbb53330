// The allocation guard must catch every kind of heap use, or every "zero allocations" test
// built on it proves nothing.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace {
// Keeps the optimiser from removing an allocation whose result is unused.
void* volatile g_sink = nullptr;
}  // namespace

TEST_CASE("guard counts nothing in a scope that does not allocate", "[alloc_guard]") {
  uvp::test::AllocationGuard guard;
  int sum = 0;
  for (int i = 0; i < 100; ++i) sum += i;
  g_sink = &sum;
  REQUIRE(guard.allocations() == 0);
}

TEST_CASE("guard catches operator new and new[]", "[alloc_guard]") {
  uvp::test::AllocationGuard guard;
  int* one = new int(3);
  g_sink = one;
  delete one;
  int* many = new int[16];
  g_sink = many;
  delete[] many;
  REQUIRE(guard.allocations() == 2);
}

TEST_CASE("guard catches the malloc family", "[alloc_guard]") {
  uvp::test::AllocationGuard guard;
  void* a = std::malloc(32);
  g_sink = a;
  void* b = std::calloc(4, 8);
  g_sink = b;
  a = std::realloc(a, 4096);
  g_sink = a;
  std::free(a);
  std::free(b);
  REQUIRE(guard.allocations() == 3);
}

TEST_CASE("guard catches allocations hidden in standard containers", "[alloc_guard]") {
  uvp::test::AllocationGuard guard;
  std::vector<int> v;
  v.push_back(1);
  std::string s(100, 'x');
  g_sink = s.data();
  auto p = std::make_unique<double>(1.0);
  g_sink = p.get();
  REQUIRE(guard.allocations() >= 3);
}

TEST_CASE("guard counts per thread and the process counter sees all", "[alloc_guard]") {
  const std::uint64_t before = uvp::heap::totalAllocations();
  uvp::test::AllocationGuard guard;
  g_sink = std::malloc(8);
  std::free(g_sink);
  REQUIRE(guard.allocations() == 1);
  REQUIRE(uvp::heap::totalAllocations() >= before + 1);
}

TEST_CASE("the no-allocation macro passes a clean block", "[alloc_guard]") {
  int x = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({ x += 1; });
  REQUIRE(x == 1);
}
