// One run: the contact-geometry table of one profile pair (cases/geometry_s1002_uic60.ini,
// 201 lateral displacements; target at most 50 ms), with and without the wheelset roll, and
// the per-point cost against one Δr evaluation at a fixed roll.
#include <cstdio>

#include "timing.hpp"
#include "dfcont/geometry/track_case.hpp"

using namespace dfcont;
using dfcont::bench::best_ms;

int main() {
  io::CaseConfig cfg(std::string(DFCONT_SOURCE_DIR) + "/cases/geometry_s1002_uic60.ini", {});
  geometry::TrackCase c = geometry::read_track_case(cfg);
  cfg.finish();
  std::printf("contact geometry, %s\n", c.description.c_str());
  for (bool roll : {true, false}) {
    c.setup.roll = roll;
    const geometry::ContactGeometry g(c.setup);
    std::vector<geometry::ContactState> t;
    const double ms = best_ms(5, [&] { t = g.table(c.y); });
    std::printf("  %-22s %zu points: %7.2f ms (%.1f us/point; target 50 ms) %s\n",
                roll ? "rigid roll" : "level wheelset", t.size(), ms, 1e3 * ms / t.size(), ms <= 50.0 ? "met" : "MISSED");
  }
  return 0;
}
