// dfcont df ELEMENT: tabulate an element's describing functions over amplitude.
#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>
#include <map>

#include "dfcont/cli/commands.hpp"
#include "dfcont/elements/catalog.hpp"
#include "dfcont/elements/numeric_df.hpp"
#include "dfcont/elements/tabulated.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;
using namespace dfcont::elements;

namespace {

void list_elements(std::ostream& os) {
  for (const auto& e : element_catalog()) {
    os << e.kind << ": " << e.summary << " (seed " << e.seed_ref << ")\n";
    for (const auto& p : e.params)
      os << "    " << p.name << " = " << (p.default_value.empty() ? "(required)" : p.default_value) << "  "
         << p.help << "\n";
  }
}

std::map<std::string, std::string> parse_sets(const std::vector<std::string>& sets) {
  std::map<std::string, std::string> out;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set '" + s + "': expected name=value");
    out[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return out;
}

// Default amplitude range: a few times the largest breakpoint, inside a table's grid.
double default_amax(const Element& e) {
  if (auto* t = dynamic_cast<const Tabulated*>(&e)) return std::min(std::fabs(t->lower()), std::fabs(t->upper()));
  double m = 0.0;
  for (double k : e.amplitude_kinks()) m = std::max(m, std::fabs(k));
  return m > 0.0 ? 5.0 * m : 5.0;
}

}  // namespace

int run_df(const std::vector<std::string>& args) {
  po::options_description opts("dfcont df ELEMENT [options]");
  std::vector<std::string> sets;
  std::string kind, out_dir;
  double amin = 0, amax = 0, omega = 1, bias = 0;
  int points = 200;
  opts.add_options()("help", "this text")("list", "list element kinds and their parameters")(
      "set", po::value(&sets)->composing(), "element parameter name=value (repeatable)")(
      "out", po::value(&out_dir), "output directory (default out/df/ELEMENT)")(
      "amin", po::value(&amin), "smallest amplitude, element input units (default amax/200)")(
      "amax", po::value(&amax), "largest amplitude, element input units (default 5x the largest breakpoint)")(
      "points", po::value(&points)->default_value(200), "number of amplitudes (spaced logarithmically when amax/amin >= 10)")(
      "omega", po::value(&omega)->default_value(1.0), "frequency w for rate-dependent elements, rad/s")(
      "bias", po::value(&bias)->default_value(0.0), "input bias B, element input units (bias + sinusoid DF)")(
      "quiet", "no progress on stderr");
  const po::variables_map vm = parse_args(args, opts, "element", kind);
  if (print_help(vm, opts, "Writes DIR/df.csv (amplitude, gain_in_phase, gain_quadrature, mean_output,\n"
                         "numeric_in_phase, numeric_quadrature, sigma, gain, damping_gain) and DIR/df.svg.\n"
                         "Example: dfcont df deadband --set K=3 --set delta=1\n")) return 0;
  if (vm.count("list")) {
    list_elements(std::cout);
    return 0;
  }
  if (kind.empty()) throw Error("no ELEMENT given (dfcont df --list shows the kinds)");
  const ElementPtr e = make_element(kind, kind, parse_sets(sets));
  if (!std::isfinite(omega) || !(omega > 0.0)) throw Error("--omega " + fmt(omega) + " must be > 0");
  if (!std::isfinite(bias)) throw Error("--bias must be finite");
  if (points < 2 || points > 100000) throw Error("--points " + std::to_string(points) + " must be in 2..100000");
  if (!vm.count("amax")) amax = default_amax(*e);
  if (!vm.count("amin")) amin = amax / 200.0;
  if (!(amin > 0.0) || !(amax > amin) || !std::isfinite(amax))
    throw Error("amplitude range [" + fmt(amin) + ", " + fmt(amax) + "] must satisfy 0 < amin < amax");
  if (out_dir.empty()) out_dir = "out/df/" + kind;
  const bool quiet = vm.count("quiet") > 0;
  io::check_writable(out_dir);  // before the computation, not after it
  std::string command_line = "dfcont df";
  for (const auto& s : args)
    if (s != "--quiet") command_line += " " + s;

  io::Csv csv({"amplitude", "gain_in_phase", "gain_quadrature", "mean_output", "numeric_in_phase",
               "numeric_quadrature", "sigma", "gain", "damping_gain"},
              {"dfcont df " + kind + ": describing functions of " + e->label(), "omega = " + fmt(omega) +
                   ", bias = " + fmt(bias) + "; Gaussian columns use sigma = amplitude, sigma_dot = omega*sigma",
               "units: amplitude and sigma in input units; gains in output units per input unit"});
  io::Series np{{}, {}, "N_p (in phase)", io::palette(0)}, nq{{}, {}, "N_q (quadrature)", io::palette(1), true};
  io::Series rg{{}, {}, "Gaussian gain vs sigma", io::palette(2)};
  io::Series num{{}, {}, "numeric path", "#000000", false, true};
  double max_q = 0.0;
  const bool log_spacing = amax / amin >= 10.0;  // amplitudes spanning a decade or more: a log axis
  for (int i = 0; i < points; ++i) {
    const double f = static_cast<double>(i) / (points - 1);
    const double A = log_spacing ? amin * std::pow(amax / amin, f) : amin + (amax - amin) * f;
    const BiasSineDF d = bias == 0.0 ? BiasSineDF{e->didf(0.0, A, omega).mean, e->sidf(A, omega)}
                                     : e->didf(bias, A, omega);
    const BiasSineDF n = numeric_didf(*e, bias, A, omega);
    const GaussianDF g = e->ridf(bias, A, omega * A);
    csv.row({A, d.gain.real(), d.gain.imag(), d.mean, n.gain.real(), n.gain.imag(), A, g.k, g.c});
    np.x.push_back(A), np.y.push_back(d.gain.real());
    nq.x.push_back(A), nq.y.push_back(d.gain.imag());
    if (e->uses_position() || e->state_size() > 0) rg.x.push_back(A), rg.y.push_back(g.k);
    if (i % std::max(1, points / 25) == 0) num.x.push_back(A), num.y.push_back(n.gain.real());
    max_q = std::max(max_q, std::fabs(d.gain.imag()));
    if (!quiet && i % 50 == 49) std::cerr << "df " << kind << ": " << i + 1 << "/" << points << " amplitudes\r";
  }
  if (!quiet) std::cerr << "\n";
  io::SvgPlot plot("Describing function of " + kind + (bias != 0.0 ? " (bias " + fmt(bias) + ")" : ""),
                   "amplitude A of the element input (Gaussian: sigma), input units",
                   "gain N, output units per input unit");
  plot.log_x(log_spacing);
  plot.add(np);
  if (max_q > 0.0) plot.add(nq);
  if (!rg.x.empty()) plot.add(rg);
  plot.add(num);
  const auto claim = io::claim_output_dir(out_dir, command_line);
  io::write_set({{out_dir + "/df.csv", csv.str()}, {out_dir + "/df.svg", plot.str()}});
  std::cout << "wrote " << out_dir << "/df.csv and " << out_dir << "/df.svg\n";
  return 0;
}

}  // namespace dfcont::cli
