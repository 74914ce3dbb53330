#include "host/bench/bench_registry.hpp"

#include <algorithm>

namespace uvp::bench {
namespace {
std::vector<Section>& registry() {
  static std::vector<Section> r;  // function-local: safe from static-initialisation order
  return r;
}
}  // namespace

bool registerSection(const char* name, const char* summary, SectionFn fn) {
  registry().push_back(Section{name, summary, fn});
  return true;
}

std::vector<Section> sections() {
  std::vector<Section> s = registry();
  std::sort(s.begin(), s.end(), [](const Section& a, const Section& b) { return a.name < b.name; });
  return s;
}
}  // namespace uvp::bench
