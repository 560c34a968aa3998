// dfcont study STUDY.ini: one analysis of a base case over a grid of points, on threads (or
// MPI ranks when built with DFCONT_MPI and started by mpirun).
#include <boost/program_options.hpp>
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <optional>
#ifdef DFCONT_HAVE_MPI
#include <mpi.h>
#if !defined(OPEN_MPI) && !defined(MPICH_VERSION)
#error "mpi.h is not a real MPI's (MUMPS's sequential stand-in came first on the include path)"
#endif
#endif

#include "dfcont/analysis/study.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/provenance.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

// This process's place among MPI ranks: {0, 1} unless built with MPI and started by mpirun.
struct Ranks {
  int rank = 0, size = 1;
#ifdef DFCONT_HAVE_MPI
  Ranks() {
    if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMI_SIZE") && !std::getenv("PMIX_RANK")) return;
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    active = true;
  }
  ~Ranks() {
    if (active) MPI_Finalize();
  }
  bool active = false;
#endif
  // Collective: the error of the lowest rank that has one (empty when none), on every rank, so
  // that all of them stop together instead of some waiting at the next collective call.
  std::string agree(const std::string& mine) const {
#ifdef DFCONT_HAVE_MPI
    if (!active || size == 1) return mine;
    const int flag = mine.empty() ? size : rank;
    int first = size;
    MPI_Allreduce(&flag, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == size) return "";
    int n = rank == first ? static_cast<int>(mine.size()) : 0;
    MPI_Bcast(&n, 1, MPI_INT, first, MPI_COMM_WORLD);
    std::string msg = rank == first ? mine : std::string(static_cast<std::size_t>(n), '\0');
    MPI_Bcast(msg.data(), n, MPI_CHAR, first, MPI_COMM_WORLD);
    return msg;
#else
    return mine;
#endif
  }
  // Every rank's outcomes on rank 0 (as JSON text); the others get their own back.
  std::vector<analysis::PointOutcome> gather(std::vector<analysis::PointOutcome> mine) const {
#ifdef DFCONT_HAVE_MPI
    if (!active || size == 1) return mine;
    io::Json arr = io::Json::array();
    for (const auto& o : mine) arr.push(analysis::outcome_json(o));
    const std::string text = arr.dump();
    int n = static_cast<int>(text.size());
    std::vector<int> sizes(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size));
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (rank == 0) {
      int total = 0;
      for (int r = 0; r < size; ++r) offsets[static_cast<std::size_t>(r)] = total, total += sizes[static_cast<std::size_t>(r)];
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(text.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (rank != 0) return mine;
    std::vector<analysis::PointOutcome> out;
    for (int r = 0; r < size; ++r)
      for (const auto& j : io::Json::Native::parse(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                                                              static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)]))))
        out.push_back(analysis::outcome_from_json(j));
    return out;
#else
    return mine;
#endif
  }
};

}  // namespace

int run_study(const std::vector<std::string>& args) {
  po::options_description opts("dfcont study STUDY.ini [options]");
  int threads = 0;
  opts.add_options()("threads", po::value(&threads)->default_value(0), "threads (0: the study's study.threads, else every core)");
  auto a = parse_case_args(
      "study", args, opts,
      "Runs the study's analysis (hunting, forced, random, shoot) at every grid point, in parallel;\n"
      "each point writes DIR/points/NNN/ (as the analysis command would), reused when complete on a\n"
      "rerun. Writes DIR/study.csv (each point's values, status, reason, headline results and\n"
      "directory), DIR/study.json and DIR/plots/ (one figure per family of curves, [plot] curves).\n"
      "Example: dfcont study cases/study_chapter5.ini\n");
  if (!a) return 0;
  if (threads < 0 || threads > 256) throw Error("--threads " + std::to_string(threads) + " must be in 0..256");
  // How many threads is not what the results are: a rerun on other threads takes the directory.
  for (const std::string flag : {" --threads " + std::to_string(threads), " --threads=" + std::to_string(threads)})
    if (const auto at = a->command_line.find(flag); at != std::string::npos) a->command_line.erase(at, flag.size());
  io::CaseConfig cfg(a->case_path, a->sets);
  const analysis::Study s = analysis::read_study(cfg);
  cfg.finish();
  const std::vector<analysis::StudyPoint> points = analysis::study_points(s);
  const Ranks ranks;
  // An error on any rank ends every rank (printed once, by rank 0; exit 2) instead of a hang.
  auto stop_together = [&ranks](const std::string& mine) {
    const std::string e = ranks.agree(mine);
    if (e.empty()) return false;
    if (ranks.rank == 0) throw Error(e);
    return true;
  };
  auto failure = [](auto&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::optional<io::OutputClaim> claim;
  if (stop_together(ranks.rank == 0 ? failure([&] { claim.emplace(claim_output(*a)); }) : "")) return 2;
  if (!a->quiet && ranks.rank == 0)
    std::cerr << "study: " << points.size() << " points of " << s.analysis << " on " << s.base
              << (ranks.size > 1 ? " over " + std::to_string(ranks.size) + " MPI ranks" : "") << "\n";
  analysis::StudyRunOptions o;
  o.threads = threads > 0 ? threads : ranks.size > 1 ? 1 : 0;  // one thread per rank unless asked
  o.quiet = a->quiet, o.command_line = a->command_line;
  if (ranks.size > 1) o.mine = [&](int id) { return id % ranks.size == ranks.rank; };
  std::vector<analysis::PointOutcome> mine;
  if (stop_together(failure([&] { mine = analysis::run_study_points(s, points, a->out_dir, o); }))) return 2;
  std::vector<analysis::PointOutcome> outcomes = ranks.gather(std::move(mine));
  if (ranks.rank != 0) return 0;
  std::sort(outcomes.begin(), outcomes.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
  const io::Json prov = io::provenance({a->command_line, a->case_path, std::nullopt, a->sets}, {s.base});
  analysis::write_study(s, points, outcomes, a->out_dir, prov);
  int failed = 0, results = 0;
  for (const auto& x : outcomes) failed += x.status == "failed", results += x.status == "ok" || x.status == "reused";
  std::cout << "wrote " << a->out_dir << "/study.csv, study.json" << (s.curves.empty() ? "" : " and plots/") << " ("
            << points.size() << " points, " << failed << " failed)\n";
  if (results) return 0;  // failed points are in the table with their reasons
  std::cerr << "dfcont study: no point gave a result\n";
  return 1;
}

}  // namespace dfcont::cli
