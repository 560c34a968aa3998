// One run: the chapter-5 study (cases/study_chapter5.ini, 27 hunting loci with their profile
// geometry) on 1 and on 2 threads, into fresh directories, PNGs off. Targets: at most 2 s on
// 2 cores, threaded speed-up at least 1.8.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "dfcont/analysis/study.hpp"

using namespace dfcont;

int main() {
  setenv("DFCONT_PNG", "0", 1);
  io::CaseConfig cfg(std::string(DFCONT_SOURCE_DIR) + "/cases/study_chapter5.ini", {});
  const analysis::Study s = analysis::read_study(cfg);
  cfg.finish();
  const auto points = analysis::study_points(s);
  const auto base = std::filesystem::temp_directory_path() / ("dfcont_bench_study_" + std::to_string(::getpid()));
  double ms[3] = {0, 0, 0};
  for (int threads : {1, 2}) {
    std::filesystem::remove_all(base);
    analysis::StudyRunOptions o;
    o.threads = threads, o.quiet = true, o.command_line = "bench";
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = analysis::run_study_points(s, points, base.string(), o);
    ms[threads] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    int ok = 0;
    for (const auto& r : res) ok += r.status == "ok";
    std::printf("chapter-5 study, %d thread%s: %zu points (%d with a locus) in %.0f ms\n", threads, threads > 1 ? "s" : "",
                points.size(), ok, ms[threads]);
  }
  std::filesystem::remove_all(base);
  std::printf("threaded speed-up %.2f (target 1.8): %s; 2 threads %.2f s (target 2 s): %s\n", ms[1] / ms[2],
              ms[1] / ms[2] >= 1.8 ? "met" : "MISSED", ms[2] / 1e3, ms[2] <= 2000 ? "met" : "MISSED");
  return 0;
}
