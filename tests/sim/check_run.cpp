// check_run: assertions on a simulator run's outputs, for the CTest tests of tests/sim and
// tests/vcan/mission (host test tool).
//
//   check_run metrics METRICS.json [--end-reason R] [--max-collisions N] [--min-coverage X]
//   check_run same-labels A.labels.pgm B.labels.pgm
//   check_run replay-identical REPLAY.json   (every recorded firmware frame was reproduced)
//
// Prints one PASS/FAIL line per check; exit 0 when all pass, 1 when one fails, 2 for bad input.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

int g_fail = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what.c_str());
  if (!ok) ++g_fail;
}

// Binary PGM (P5, maxval <= 255): width, height, pixels. False when unreadable.
bool readPgm(const std::string& path, int& w, int& h, std::vector<unsigned char>& px) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::string magic;
  int maxval = 0;
  f >> magic;
  auto skipComments = [&]() {
    f >> std::ws;
    while (f.peek() == '#') {
      std::string line;
      std::getline(f, line);
      f >> std::ws;
    }
  };
  skipComments();
  f >> w;
  skipComments();
  f >> h;
  skipComments();
  f >> maxval;
  if (magic != "P5" || w <= 0 || h <= 0 || maxval <= 0 || maxval > 255) return false;
  f.get();  // the single whitespace after maxval
  px.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  f.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  return static_cast<std::size_t>(f.gcount()) == px.size();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.size() >= 2 && a[0] == "metrics") {
    std::ifstream f(a[1]);
    if (!f) {
      std::cerr << "check_run: " << a[1] << ": cannot open\n";
      return 2;
    }
    nlohmann::json j;
    try {
      f >> j;
    } catch (const std::exception& e) {
      std::cerr << "check_run: " << a[1] << ": " << e.what() << "\n";
      return 2;
    }
    std::printf("metrics: end_reason %s, coverage %.4f, collisions %d, views_within_5deg %.3f, mission_time_s %.1f\n",
                j.value("end_reason", std::string("?")).c_str(), j.value("coverage", -1.0),
                j.value("collisions", -1), j.value("views_within_5deg", -1.0), j.value("mission_time_s", -1.0));
    for (std::size_t i = 2; i + 1 < a.size(); i += 2) {
      const std::string& k = a[i];
      const std::string& v = a[i + 1];
      if (k == "--end-reason") {
        check(j.value("end_reason", std::string()) == v, "end_reason is " + v);
      } else if (k == "--max-collisions") {
        check(j.value("collisions", 1 << 30) <= std::stoi(v), "collisions <= " + v);
      } else if (k == "--min-coverage") {
        check(j.value("coverage", -1.0) >= std::stod(v), "coverage >= " + v);
      } else {
        std::cerr << "check_run: unknown check " << k << "\n";
        return 2;
      }
    }
  } else if (a.size() == 2 && a[0] == "replay-identical") {
    std::ifstream f(a[1]);
    nlohmann::json j;
    try {
      f >> j;
    } catch (const std::exception& e) {
      std::cerr << "check_run: " << a[1] << ": " << e.what() << "\n";
      return 2;
    }
    const auto rec = j.value("firmware_frames_recorded", -1LL);
    const auto rep = j.value("firmware_frames_replayed", -2LL);
    const auto same = j.value("firmware_frames_matching", -3LL);
    check(rec > 0 && rec == rep && rec == same,
          "replayed firmware frames identical to the recording: " + std::to_string(same) + " of " +
              std::to_string(rec) + " (replayed " + std::to_string(rep) + ")");
  } else if (a.size() == 3 && a[0] == "same-labels") {
    int wa = 0, ha = 0, wb = 0, hb = 0;
    std::vector<unsigned char> pa, pb;
    if (!readPgm(a[1], wa, ha, pa) || !readPgm(a[2], wb, hb, pb)) {
      std::cerr << "check_run: cannot read " << a[1] << " or " << a[2] << " as binary PGM\n";
      return 2;
    }
    check(wa == wb && ha == hb, "same grid size (" + std::to_string(wa) + "x" + std::to_string(ha) + " vs " +
                                    std::to_string(wb) + "x" + std::to_string(hb) + ")");
    if (wa == wb && ha == hb) {
      std::size_t differ = 0, first = pa.size();
      for (std::size_t i = 0; i < pa.size(); ++i) {
        if (pa[i] != pb[i]) {
          if (differ == 0) first = i;
          ++differ;
        }
      }
      std::string where;
      if (differ > 0) {
        where = " (first at row " + std::to_string(first / static_cast<std::size_t>(wa)) + " column " +
                std::to_string(first % static_cast<std::size_t>(wa)) + ")";
      }
      check(differ == 0, "every cell label equal: " + std::to_string(differ) + " of " + std::to_string(pa.size()) +
                             " cells differ" + where);
    }
  } else {
    std::cerr << "usage: check_run metrics FILE [--end-reason R] [--max-collisions N] [--min-coverage X]\n"
                 "       check_run same-labels A.pgm B.pgm\n";
    return 2;
  }
  return g_fail == 0 ? 0 : 1;
}
