#include "dfcont/elements/catalog.hpp"

#include <cstdlib>
#include <filesystem>

#include "dfcont/elements/builtin.hpp"
#include "dfcont/elements/tabulated.hpp"
#include "dfcont/error.hpp"
#include "dfcont/geometry/track_case.hpp"
#include "dfcont/io/table.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::elements {

namespace fs = std::filesystem;
using D = Domain;

std::string resolve_data_path(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  if (path.empty() || p.is_absolute() || base_dir.empty()) return path;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

namespace {

// The shipped synthetic geometry (for `dfcont df` without a file; case files name their own):
// from $DFCONT_DATA_DIR, else the installed data directory, else this build's source tree.
std::string default_geometry() {
  const char* file = "synthetic_wheelrail.csv";
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("DFCONT_DATA_DIR"); env && *env) dirs.push_back(env);
  dirs.push_back(DFCONT_INSTALL_DATA_DIR);
#ifdef DFCONT_SOURCE_DIR
  dirs.push_back(DFCONT_SOURCE_DIR "/cases/data");
#endif
  for (const auto& d : dirs)
    if (fs::exists(fs::path(d) / file)) return (fs::path(d) / file).string();
  return (fs::path(dirs.front()) / file).string();  // missing everywhere: the read names this path
}

// The table named by parameter 'file'; a read error also names the element and the parameter.
io::Table read_file_param(const Params& p) {
  try {
    return io::read_table(resolve_data_path(p.text("file")), {"label"});  // a record's branch.csv too
  } catch (const Error& e) {
    throw Error(p.owner() + ": parameter 'file' = '" + p.text("file") + "': " + e.what());
  }
}

ElementPtr make_table(const std::string& name, const Params& p) {
  const io::Table t = read_file_param(p);
  const std::string xcol = p.text("x").empty() ? t.names.at(0) : p.text("x");
  std::string fcol = p.text("f");
  if (fcol.empty()) {
    if (t.names.size() < 2) throw Error(p.owner() + ": " + t.source + " needs at least two columns");
    fcol = t.names.at(1);
  }
  std::vector<double> f = t.column(fcol);
  for (double& v : f) v *= p.num("scale");
  return std::make_shared<Tabulated>(name, "tabulated", t.column(xcol), f, parse_interp(p.owner(), p.text("interp")),
                                     parse_extrap(p.owner(), p.text("extrapolation")), t.source);
}

// Wheel/rail constraint functions (seed 3-15..3-19): the tabulated law whose DF is the named gain.
ElementPtr make_wheelrail(const std::string& name, const Params& p) {
  const std::string file = resolve_data_path(p.text("file"));
  const bool from_case = file.size() > 4 && file.compare(file.size() - 4, 4, ".ini") == 0;
  if (!from_case && !p.text("unit").empty()) p.fail("unit", "applies to a geometry case (.ini) only");
  if (!from_case && !p.text("set").empty()) p.fail("set", "applies to a geometry case (.ini) only");
  std::vector<std::string> sets;
  for (std::size_t a = 0, b; a < p.text("set").size(); a = b + 1) {
    b = std::min(p.text("set").find(';', a), p.text("set").size());
    if (const std::string o = io::trim(p.text("set").substr(a, b - a)); !o.empty()) sets.push_back(o);
  }
  io::Table t;
  try {
    t = from_case ? geometry::contact_table_for(file, p.text("unit"), sets) : read_file_param(p);
  } catch (const Error& e) {
    if (!from_case) throw;
    throw Error(p.owner() + ": parameter 'file' = '" + p.text("file") + "': " + e.what());
  }
  const std::string q = p.text("quantity");
  const double a = p.num("a"), W = p.num("W");
  const auto& y = t.column("y");
  std::vector<double> f(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (q == "conicity") f[i] = t.column("dr")[i] / 2.0;                   // DF = lambda(A), 3-15
    else if (q == "roll_coefficient") f[i] = t.column("dr")[i] / (2.0 * a);  // DF = lambda/a (seed Lambda)
    else if (q == "contact_angle") f[i] = a * t.column("ddelta")[i] / 2.0;   // DF = Delta_1(A), 3-16
    else if (q == "roll") f[i] = a * t.column("phi")[i];                     // DF = a_1(A), 3-17
    else if (q == "roll_rate") f[i] = t.column("phi")[i];                   // its rate, below
    else if (q == "gravitational") f[i] = W * (t.column("phi")[i] + t.column("ddelta")[i] / 2.0);  // DF = K_g, 3-19
    else
      p.fail("quantity", "must be conicity, roll_coefficient, contact_angle, roll, roll_rate or gravitational");
  }
  auto law = std::make_shared<Tabulated>(name, "wheelrail", y, f, parse_interp(p.owner(), p.text("interp")),
                                         parse_extrap(p.owner(), p.text("extrapolation")), t.source);
  if (q == "roll_rate") return std::make_shared<TabulatedRate>(name, "wheelrail", std::move(law));
  return law;
}

std::vector<ElementInfo> build_catalog() {
  std::vector<ElementInfo> c;
  c.push_back({"deadband", "deadband spring: 0 inside |z| < delta, slope K outside", "3-6, Fig. 2-2, 2-15",
               {{"K", "1", "spring rate outside the deadband", D::nonnegative},
                {"delta", "1", "half-width of the deadband", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<PiecewiseLinear>(n, "deadband", 0.0, p.num("K"), p.num("delta"));
               }});
  c.push_back({"hardening", "hardening/softening spring: slope K1 inside |z| < delta, K2 outside", "3-8, Fig. 2-3",
               {{"K1", "1", "inner spring rate", D::any},
                {"K2", "5", "outer spring rate", D::any},
                {"delta", "1", "half-range of the inner rate", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<PiecewiseLinear>(n, "hardening", p.num("K1"), p.num("K2"), p.num("delta"));
               }});
  c.push_back({"stop", "suspension stop: Ks inside |z| < delta, Ks + Kst outside", "Fig. 2-5",
               {{"Ks", "1", "nominal suspension stiffness", D::any},
                {"Kst", "10", "stop stiffness", D::nonnegative},
                {"delta", "1", "limit of linear travel", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<PiecewiseLinear>(n, "stop", p.num("Ks"), p.num("Ks") + p.num("Kst"),
                                                          p.num("delta"));
               }});
  c.push_back({"saturation", "creep-force saturation: slope f11 up to |F| = muN", "2-10, 2-11, Fig. 2-14b",
               {{"f11", "1", "creep coefficient (initial slope)", D::positive},
                {"muN", "1", "adhesion limit mu N", D::positive}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<PiecewiseLinear>(n, "saturation", p.num("f11"), 0.0,
                                                          p.num("muN") / p.num("f11"));
               }});
  c.push_back({"coulomb", "Coulomb friction F0 sgn(zdot)", "3-9, Fig. 2-4",
               {{"F0", "1", "breakout friction force", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<SpringCoulomb>(n, "coulomb", 0.0, p.num("F0"));
               }});
  c.push_back({"spring_coulomb", "linear spring Ks in parallel with Coulomb friction F0", "3-10, Fig. 2-17b",
               {{"Ks", "1", "spring rate", D::any}, {"F0", "1", "breakout friction force", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<SpringCoulomb>(n, "spring_coulomb", p.num("Ks"), p.num("F0"));
               }});
  c.push_back({"jenkins", "spring K in series with a Coulomb slider of breakout K psi0 (hysteretic)",
               "3-11, 3-31..3-37, Fig. 2-6, 2-17a",
               {{"K", "1", "series spring rate", D::positive},
                {"psi0", "1", "elastic half-range (breakout / K)", D::positive},
                {"Kbar", "2", "slope of the seed's sgn^-1 approximation (3-35), rate units", D::positive}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<Jenkins>(n, p.num("K"), p.num("psi0"), p.num("Kbar"));
               }});
  c.push_back({"cubic", "cubic spring beta z^3", "3-46, 3-55",
               {{"beta", "1", "cubic coefficient", D::any}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<Cubic>(n, p.num("beta"));
               }});
  c.push_back({"one_sided", "compression-only spring K max(z - clearance + preload/K, 0)", "Fig. 2-10",
               {{"K", "1", "contact stiffness", D::positive},
                {"clearance", "0", "gap before contact", D::nonnegative},
                {"preload", "0", "static force at z = 0 (closes the spring by preload/K)", D::nonnegative}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<OneSided>(n, p.num("K"), p.num("clearance"), p.num("preload"));
               }});
  c.push_back({"contact", "preloaded spring group that pushes but never pulls, from static equilibrium: K max(z, -d_st)",
               "2-19..2-24, Fig. 2-10",
               {{"K", "1", "spring rate while loaded", D::positive},
                {"d_st", "1", "static deflection (preload K d_st); the contact lifts at z = -d_st", D::positive}},
               [](const std::string& n, const Params& p) -> ElementPtr {
                 return std::make_shared<Contact>(n, p.num("K"), p.num("d_st"));
               }});
  c.push_back({"tabulated", "law f(z) from a CSV table", "3-5, 3-15..3-17",
               {{"file", default_geometry(), "CSV file (header row)", D::text},
                {"x", "", "grid column (default: first)", D::text},
                {"f", "", "value column (default: second)", D::text},
                {"scale", "1", "factor applied to the values", D::any},
                {"interp", "linear", "linear | pchip", D::text},
                {"extrapolation", "linear", "linear | constant | error", D::text}},
               make_table});
  c.push_back({"wheelrail", "wheel/rail constraint function from a geometry table (y, dr, ddelta, phi)",
               "3-15..3-19, 3-38..3-41",
               {{"file", default_geometry(),
                 "CSV with columns y, dr = rL - rR, ddelta = deltaL - deltaR, phi; or a geometry case (.ini) "
                 "whose profiles give the table",
                 D::text},
                {"unit", "", "length unit of a geometry case's table (mm, m, in, ft; default the case's own)", D::text},
                {"set", "", "overrides of a geometry case, KEY=VALUE separated by ';' (track.gauge=1422.4)", D::text},
                {"quantity", "conicity",
                 "conicity (dr/2) | roll_coefficient (dr/2a) | contact_angle (a ddelta/2) | roll (a phi) | "
                 "roll_rate ((phi'(z) - phi'(0)) z', the roll rate beyond its linear part) | "
                 "gravitational (W (phi + ddelta/2))",
                 D::text},
                {"a", "2.5", "half the lateral distance between contact points", D::positive},
                {"W", "30000", "axle load (gravitational stiffness)", D::nonnegative},
                {"interp", "linear", "linear | pchip", D::text},
                {"extrapolation", "linear", "linear | constant | error", D::text}},
               make_wheelrail});
  return c;
}
}  // namespace

const std::vector<ElementInfo>& element_catalog() {
  static const std::vector<ElementInfo> catalog = build_catalog();
  return catalog;
}

const ElementInfo& element_info(const std::string& kind) {
  for (const auto& e : element_catalog())
    if (e.kind == kind) return e;
  std::string known;
  for (const auto& e : element_catalog()) known += (known.empty() ? "" : ", ") + e.kind;
  throw Error("unknown element kind '" + kind + "' (known: " + known + ")");
}

ElementPtr make_element(const std::string& kind, const std::string& name,
                        const std::map<std::string, std::string>& given) {
  const ElementInfo& info = element_info(kind);
  const Params p("element '" + name + "' (" + kind + ")", info.params, given);
  return info.make(name, p);
}

}  // namespace dfcont::elements
