// uvp-bench: measures the firmware core and prints one JSON object on stdout.
//
//   uvp-bench [--only NAME[,NAME...]] [--seconds S] [--seed N] [--list]
//
// Without --only every registered section runs. Exit 0 on success, 2 on bad arguments.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include "host/bench/bench_registry.hpp"

namespace {
int usage(const std::string& why) {
  std::cerr << "uvp-bench: " << why
            << "\nusage: uvp-bench [--only NAME[,NAME...]] [--seconds S] [--seed N] [--list]\n";
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  using uvp::bench::Options;
  Options opt;
  std::set<std::string> only;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(std::string(flag) + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--only") {
        std::stringstream ss(value("--only"));
        std::string item;
        while (std::getline(ss, item, ',')) {
          if (!item.empty()) only.insert(item);
        }
      } else if (a == "--seconds") {
        opt.seconds_per_measurement = std::stod(value("--seconds"));
        if (!(opt.seconds_per_measurement > 0.0) || opt.seconds_per_measurement > 60.0) {
          return usage("--seconds must be in (0, 60]");
        }
      } else if (a == "--seed") {
        opt.seed = static_cast<std::uint32_t>(std::stoul(value("--seed")));
      } else if (a == "--list") {
        list = true;
      } else if (a == "--help" || a == "-h") {
        usage("help");
        return 0;
      } else {
        return usage("unknown argument '" + a + "'");
      }
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  const auto all = uvp::bench::sections();
  if (list) {
    for (const auto& s : all) std::cout << s.name << "\t" << s.summary << "\n";
    return 0;
  }
  for (const auto& name : only) {
    bool known = false;
    for (const auto& s : all) known = known || s.name == name;
    if (!known) return usage("unknown section '" + name + "' (see --list)");
  }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& s : all) {
    if (!only.empty() && only.count(s.name) == 0) continue;
    s.run(opt, out);
  }
  std::cout << out.dump(2) << std::endl;
  return 0;
}
