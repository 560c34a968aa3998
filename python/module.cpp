// The Python face of dfcont (pybind11): a case read from a file or a string, every analysis the
// CLI runs, and results as NumPy arrays and dicts under the CLI's column and key names (the
// same record_table and record_json the CSV and summary.json come from). Computations release
// the GIL; progress reaches a Python callback through io::ProgressSink. dfcont::Error arrives
// as dfcont.Error (a ValueError) with the CLI's message.
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <exception>
#include <optional>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/geometry.hpp"
#include "dfcont/analysis/restart.hpp"
#include "dfcont/analysis/simulate.hpp"
#include "dfcont/analysis/validation.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/io/provenance.hpp"
#include "dfcont/io/record_writer.hpp"

namespace py = pybind11;
using namespace dfcont;
using namespace pybind11::literals;

namespace {

py::object to_py(const io::Json& j) { return py::module_::import("json").attr("loads")(j.dump(-1)); }

// A result with what produced it (written into summary.json by Record.write).
struct PyRecord {
  core::BranchRecord r;
  io::Json provenance;
};

// An argument as T, or a TypeError naming it and what it must be (pybind11 says only "Unable to
// cast Python instance to C++ type").
template <class T>
T arg(const py::handle& v, const char* name, const char* expected) {
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
  } catch (const py::type_error&) {
  }
  throw py::type_error(std::string(name) + " must be " + expected + ", not " +
                       py::str(py::type::of(v).attr("__name__")).cast<std::string>());
}

// --set overrides from Python: {"V": 120, "hunting.A_max": 0.5}, ["V=120"], or "V=120".
std::string override_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::sequence>(v)) {
    std::string out;
    for (const auto& item : v.cast<py::sequence>()) out += (out.empty() ? "" : ", ") + override_value(item);
    return out;
  }
  return py::str(v).cast<std::string>();  // numbers: Python's shortest round-trip text
}

std::vector<std::string> overrides_from(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [k, v] : set.cast<py::dict>()) out.push_back(py::str(k).cast<std::string>() + "=" + override_value(v));
  } else if (py::isinstance<py::str>(set)) {
    out.push_back(set.cast<std::string>());
  } else {
    for (const auto& item : arg<py::sequence>(set, "set", "a dict, a str or a list of str")) out.push_back(py::str(item).cast<std::string>());
  }
  return out;
}

bool quiet_for(const py::object& progress) {
  return progress.is_none() || (py::isinstance<py::bool_>(progress) && !progress.cast<bool>());
}

// Runs f without the GIL. progress: None or False (silent), True (stderr, as the CLI), or a
// callable given a dict per step (label, done, total, what, elapsed_s, left_s). At every step
// Ctrl-C is looked for; it, or an exception the callback raises, stops the computation and is
// raised again here. The sink is this thread's (and its study threads'): calls on other Python
// threads keep their own, and it ends with this call.
template <class F>
auto run(const py::object& progress, F&& f) -> decltype(f()) {
  std::exception_ptr raised;
  const bool callable = !progress.is_none() && !py::isinstance<py::bool_>(progress);
  if (callable && !PyCallable_Check(progress.ptr())) throw Error("progress must be None, True, False or a callable");
  auto fn = std::make_shared<io::ProgressSinkFn>();
  fn->replaces_stderr = callable;
  fn->fn = [&progress, &raised, callable](const io::ProgressEvent& e) {
    py::gil_scoped_acquire gil;
    if (raised) throw Error("stopped by the progress callback");
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callable || e.quiet) return;
      py::dict d;
      d["label"] = e.label, d["what"] = e.what, d["done"] = e.done, d["total"] = e.total;
      d["elapsed_s"] = e.elapsed;
      d["left_s"] = e.left < 0 ? py::object(py::none()) : py::object(py::float_(e.left));
      progress(d);
    } catch (py::error_already_set&) {
      raised = std::current_exception();
      throw Error("stopped by the progress callback");
    }
  };
  const io::ProgressSink sink(fn);
  try {
    py::gil_scoped_release nogil;
    return f();
  } catch (...) {
    if (raised) std::rethrow_exception(raised);
    throw;
  }
}

// A case's source (file or text), its overrides and the case read from them; analyses that
// change how the case is read (harmonics) read it again with extra overrides.
struct PyCase {
  std::string path, text, dir;
  bool is_text = false;
  std::vector<std::string> overrides;
  std::optional<analysis::Case> c;  // set once read
  const analysis::Case& cs() const { return *c; }

  analysis::Case read(const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> all = overrides;
    all.insert(all.end(), extra.begin(), extra.end());
    if (is_text) {
      io::CaseConfig cfg = io::CaseConfig::from_text(text, path, dir, all);
      return analysis::read_case(cfg);
    }
    io::CaseConfig cfg(path, all);
    return analysis::read_case(cfg);
  }
  io::Json provenance(const std::string& call, const model::Model& m) const {
    io::Source s{"python: dfcont.Case(" + path + ")." + call, path, std::nullopt, overrides};
    if (is_text) s.case_text = text;
    return io::provenance(s, m.data_files);
  }
  PyRecord record(core::BranchRecord r, const std::string& call, const model::Model& m) const {
    return {std::move(r), provenance(call, m)};
  }
};

// Overrides asking for harmonic balance in SECTION (None: as the case says), like --harmonics.
std::vector<std::string> harmonic_sets(const std::string& section, const py::object& H, const py::object& N) {
  std::vector<std::string> extra;
  if (!H.is_none()) extra.push_back(section + ".harmonics=" + py::str(H).cast<std::string>());
  if (!N.is_none()) extra.push_back(section + ".samples=" + py::str(N).cast<std::string>());
  return extra;
}

void require(const analysis::Case& c, const PyCase& pc, const std::string& section) {
  analysis::require_section(c, pc.path, section);
}

py::dict columns(const core::BranchRecord& r) {
  const io::RecordTable t = io::record_table(r);
  const auto n = static_cast<py::ssize_t>(t.values.size());
  py::dict d;
  d["branch"] = py::array_t<long>(n, std::vector<long>(t.branch.begin(), t.branch.end()).data());
  d["point"] = py::array_t<long>(n, std::vector<long>(t.point.begin(), t.point.end()).data());
  d["label"] = py::module_::import("numpy").attr("array")(t.label, "dtype"_a = "str");
  for (std::size_t k = 3; k < t.header.size(); ++k) {
    py::array_t<double> a(n);
    auto v = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) v(i) = t.values[static_cast<std::size_t>(i)][k - 3];
    d[py::str(t.header[k])] = a;
  }
  return d;
}

py::dict column_units(const core::BranchRecord& r) {
  py::dict d;
  for (const auto& c : r.columns) d[py::str(c.name)] = c.unit;
  return d;
}

py::list spectra(const core::BranchRecord& r) {
  py::list out;
  for (const auto& row : r.rows) out.append(py::array_t<std::complex<double>>(static_cast<py::ssize_t>(row.spectrum.values.size()),
                                                                             row.spectrum.values.data()));
  return out;
}

py::list unknowns(const core::BranchRecord& r) {
  py::list out;
  for (const auto& row : r.rows) out.append(py::array_t<double>(row.x.size(), row.x.data()));
  return out;
}

std::string repr(const core::BranchRecord& r) {
  return "<dfcont.Record " + r.analysis + ": model " + r.model + ", " + std::to_string(r.rows.size()) + " rows, " +
         std::to_string(r.branches.size()) + " branches>";
}

py::dict time_history(const analysis::TimeHistory& h, const model::Model& m) {
  const auto rows = static_cast<py::ssize_t>(h.t.size()), n = static_cast<py::ssize_t>(m.n());
  py::array_t<double> q({rows, static_cast<py::ssize_t>(n)}), v({rows, static_cast<py::ssize_t>(n)});
  auto qa = q.mutable_unchecked<2>();
  auto va = v.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < rows; ++k)
    for (py::ssize_t j = 0; j < n; ++j) qa(k, j) = h.y(k, j), va(k, j) = h.y(k, n + j);
  py::dict d;
  d["t"] = py::array_t<double>(rows, h.t.data());
  d["q"] = q, d["v"] = v;
  d["dofs"] = m.dofs(), d["dof_units"] = m.dof_units;
  d["events"] = h.events, d["steps"] = h.steps;
  return d;
}

}  // namespace

PYBIND11_MODULE(_dfcont, m) {
  m.doc() = "dfcont: describing-function analysis of nonlinear rail-vehicle dynamics";
  m.attr("__version__") = DFCONT_VERSION;
  m.def("build_commit", &io::build_commit, "the git commit dfcont was built from");
  py::register_exception<Error>(m, "Error", PyExc_ValueError);

  py::class_<PyRecord>(m, "Record", "One result of any analysis: the CLI's branch.csv and summary.json in memory.")
      .def_property_readonly("analysis", [](const PyRecord& p) { return p.r.analysis; })
      .def_property_readonly("model", [](const PyRecord& p) { return p.r.model; })
      .def_property_readonly("units", [](const PyRecord& p) { return p.r.units; })
      .def_property_readonly("tolerance", [](const PyRecord& p) { return p.r.tolerance; },
                             "residual every row met (0 for a table such as a PSD)")
      .def_property_readonly("columns", [](const PyRecord& p) { return columns(p.r); },
                             "dict of the branch.csv columns: branch, point (int64), label (str), the rest float64, "
                             "each of shape (rows,)")
      .def_property_readonly("column_units", [](const PyRecord& p) { return column_units(p.r); })
      .def_property_readonly("results", [](const PyRecord& p) {
        py::dict d;
        for (const auto& s : p.r.results) d[py::str(s.name)] = s.value ? py::object(py::float_(*s.value)) : py::none();
        return d;
      }, "headline results: name -> float, or None where there is none (see summary['results'] for notes)")
      .def_property_readonly("result_units", [](const PyRecord& p) {
        py::dict d;
        for (const auto& s : p.r.results) d[py::str(s.name)] = s.unit;
        return d;
      })
      .def_property_readonly("summary", [](const PyRecord& p) {
        io::Json j = io::record_json(p.r);
        j.set("provenance", p.provenance);
        return to_py(j);
      }, "summary.json as a dict")
      .def_property_readonly("branches", [](const PyRecord& p) { return to_py(io::record_json(p.r)).attr("__getitem__")("branches"); })
      .def_property_readonly("special_points",
                             [](const PyRecord& p) { return to_py(io::record_json(p.r)).attr("__getitem__")("special_points"); })
      .def_property_readonly("spectra", [](const PyRecord& p) { return spectra(p.r); },
                             "per row, the eigenvalues or Floquet multipliers (complex128) its stability came from")
      .def_property_readonly("unknowns", [](const PyRecord& p) { return unknowns(p.r); },
                             "per row, the problem's unknowns (float64)")
      .def("csv", [](const PyRecord& p) { return io::record_csv(p.r); }, "branch.csv as text")
      .def("write", [](const PyRecord& p, const std::string& dir) {
        // The CLI's rule: a directory another command (or call) wrote is refused, never replaced.
        io::check_writable(dir);
        const auto claim = io::claim_output_dir(dir, p.provenance.native().value("command_line", std::string("python")));
        io::write_record(p.r, dir, io::Json::object().set("provenance", p.provenance));
      }, "dir"_a, "writes the CLI's files (CSV, summary.json, SVG and PNG) into dir; a directory another command "
                  "wrote is refused (dfcont.Error), one this call wrote is replaced")
      .def("__len__", [](const PyRecord& p) { return p.r.rows.size(); })
      .def("__repr__", [](const PyRecord& p) { return repr(p.r); });

  m.def("geometry", [](const std::string& path, const py::object& set) {
    const std::vector<std::string> sets = overrides_from(set);
    io::CaseConfig cfg(path, sets);
    const geometry::TrackCase c = geometry::read_track_case(cfg);
    cfg.finish();
    std::string stem = path.substr(path.find_last_of('/') + 1);
    stem = stem.substr(0, stem.rfind(".ini"));
    analysis::GeometryRecords g = run(py::none(), [&] { return analysis::geometry_records(c, stem); });
    const io::Json prov = io::provenance({"python: dfcont.geometry(" + path + ")", path, std::nullopt, sets}, analysis::profile_files(c));
    py::dict d;
    d["geometry"] = PyRecord{std::move(g.table), prov};
    d["conicity"] = PyRecord{std::move(g.conicity), prov};
    d["describing_functions"] = PyRecord{std::move(g.dfs), prov};
    return d;
  }, "path"_a, "set"_a = py::none(),
     "contact geometry of a geometry case (dfcont geometry): {'geometry', 'conicity', 'describing_functions'} Records");

  py::class_<PyCase>(m, "Case", "A case file read whole, every key checked (as the CLI reads it).")
      .def(py::init([](const std::string& path, const py::object& set) {
             PyCase pc;
             pc.path = path;
             pc.overrides = overrides_from(set);
             pc.c.emplace(run(py::none(), [&] { return pc.read(); }));
             return pc;
           }),
           "path"_a, "set"_a = py::none(),
           "set: overrides as {key: value} or ['key=value', ...], like --set")
      .def_static("from_string", [](const std::string& text, const std::string& directory, const py::object& set,
                                    const std::string& name) {
        PyCase pc;
        pc.is_text = true;
        pc.text = text, pc.dir = directory, pc.path = name;
        pc.overrides = overrides_from(set);
        pc.c.emplace(run(py::none(), [&] { return pc.read(); }));
        return pc;
      }, "text"_a, "directory"_a = ".", "set"_a = py::none(), "name"_a = "<string>",
         "a case given as text; relative data paths are resolved in `directory`; `name` stands for the file in messages")
      .def_property_readonly("model", [](const PyCase& p) { return p.cs().model.name(); })
      .def_property_readonly("dofs", [](const PyCase& p) { return p.cs().model.dofs(); })
      .def_property_readonly("dof_units", [](const PyCase& p) { return p.cs().model.dof_units; })
      .def_property_readonly("parameter", [](const PyCase& p) { return p.cs().model.parameter(); },
                             "the continuation parameter's name")
      .def_property_readonly("parameters", [](const PyCase& p) {
        py::dict d;
        for (const auto& q : p.cs().model.parameters().all())
          d[py::str(q.name)] = py::dict("value"_a = q.value, "unit"_a = q.unit, "description"_a = q.description);
        return d;
      })
      .def_property_readonly("sections", [](const PyCase& p) {
        std::vector<std::string> s;
        if (p.cs().hunting) s.push_back("hunting");
        if (p.cs().forced) s.push_back("forced");
        if (p.cs().random) s.push_back("random");
        if (p.cs().design) s.push_back("optimize");
        return s;
      }, "the analysis sections the case has")
      .def("keys", [](const PyCase& p) {
        if (p.is_text) throw Error("keys(): the case was given as text; keys reads the comments of a case file");
        py::list out;
        for (const auto& k : analysis::case_key_docs(p.path, p.overrides))
          out.append(py::dict("key"_a = k.key, "value"_a = k.value, "unit"_a = k.unit, "meaning"_a = k.meaning,
                              "default"_a = k.is_default));
        return out;
      }, "every key the case's model and sections accept that has a value, with unit and meaning (dfcont keys)")
      .def("hunting", [](const PyCase& p, const std::string& method, int steps, const py::object& harmonics,
                         const py::object& samples, const py::object& start, const py::object& progress) {
        std::vector<std::string> extra = harmonic_sets("hunting", harmonics, samples);
        std::optional<analysis::SavedRow> row;
        if (!start.is_none()) {
          row = analysis::read_saved_row(arg<std::string>(start, "start", "a str"));
          const auto held = analysis::restart_overrides(*row, p.cs().model.parameter());
          extra.insert(extra.end(), held.begin(), held.end());
        }
        analysis::Case c = extra.empty() ? p.cs() : p.read(extra);
        require(c, p, "hunting");
        if (method != "continuation" && method != "eigen") throw Error("method '" + method + "' must be continuation or eigen");
        if (method == "eigen" && (c.hunting->harmonics || row)) throw Error("method 'eigen' takes neither harmonics nor start");
        if (row) c.hunting->start = analysis::restart_point(*row, c.model);
        c.hunting->quiet = quiet_for(progress);
        auto r = run(progress, [&] {
          return method == "eigen" ? analysis::eigen_hunting(c.model, *c.hunting, steps) : analysis::trace_hunting(c.model, *c.hunting);
        });
        return p.record(std::move(r), "hunting()", c.model);
      }, "method"_a = "continuation", "steps"_a = 100, "harmonics"_a = py::none(), "samples"_a = py::none(),
         "start"_a = py::none(), "progress"_a = py::none(),
         "hunting locus (dfcont hunting); harmonics=H for harmonic balance with H harmonics; start='DIR:ROW' (or "
         "'DIR:fold') restarts from a saved locus, like --start")
      .def("ipopt_critical", [](const PyCase& p) {
        require(p.cs(), p, "hunting");
        const analysis::CriticalPoint cp = run(py::none(), [&] { return analysis::ipopt_critical(p.cs().model, *p.cs().hunting); });
        return py::dict("ok"_a = cp.ok, "speed"_a = cp.p, "amplitude"_a = cp.A, "omega"_a = cp.w, "residual"_a = cp.residual,
                        "iterations"_a = cp.iterations, "at_amplitude_bound"_a = cp.at_amplitude_bound, "status"_a = cp.status);
      }, "nonlinear critical speed by Ipopt (dfcont hunting --ipopt); omega in rad/s")
      .def("critical_speed_curve", [](const PyCase& p, const std::string& name, double lo, double hi, const py::object& progress) {
        require(p.cs(), p, "hunting");
        analysis::HuntingOptions o = *p.cs().hunting;
        o.quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::hunting_fold_curve(p.cs().model, o, name, lo, hi); });
        return p.record(std::move(r), "critical_speed_curve(" + name + ")", p.cs().model);
      }, "name"_a, "lo"_a, "hi"_a, "progress"_a = py::none(),
         "the nonlinear critical speed continued in parameter `name` over [lo, hi] (dfcont hunting --two-parameter)")
      .def("optimize", [](const PyCase& p, const py::object& vary, const py::object& constraints, const py::object& goal,
                          const py::object& tol, const py::object& progress) {
        require(p.cs(), p, "hunting");
        analysis::DesignOptions d = p.cs().design.value_or(analysis::DesignOptions{});
        if (py::isinstance<py::dict>(vary)) {
          d.vary.clear();
          for (const auto& [k, v] : arg<py::dict>(vary, "vary", "a dict or a list of str")) {
            const auto lh = arg<std::vector<double>>(v, "a vary range", "(lo, hi) numbers");
            if (lh.size() != 2) throw Error("vary['" + k.cast<std::string>() + "'] must be (lo, hi)");
            d.vary.push_back(analysis::parse_vary(k.cast<std::string>() + "=[" + fmt(lh[0]) + "," + fmt(lh[1]) + "]", "vary"));
          }
        } else if (!vary.is_none()) {
          std::string all;
          for (const auto& v : arg<std::vector<std::string>>(vary, "vary", "a dict or a list of str")) all += (all.empty() ? "" : ",") + v;
          d.vary = analysis::parse_vary_list(all, "vary");
        }
        if (!constraints.is_none()) {
          d.constraints.clear();
          for (const auto& c : arg<std::vector<std::string>>(constraints, "constraints", "a list of str")) d.constraints.push_back(analysis::parse_constraint(c, "constraints"));
        }
        if (!goal.is_none()) {
          const std::string g = arg<std::string>(goal, "goal", "a str");
          if (g != "maximize" && g != "minimize") throw Error("goal '" + g + "' must be maximize or minimize");
          d.maximize = g == "maximize";
        }
        if (!tol.is_none()) d.tol = arg<double>(tol, "tol", "a number");
        d.quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::optimize_design(p.cs().model, *p.cs().hunting, d); });
        return p.record(std::move(r), "optimize()", p.cs().model);
      }, "vary"_a = py::none(), "constraints"_a = py::none(), "goal"_a = py::none(), "tol"_a = py::none(),
         "progress"_a = py::none(),
         "the best nonlinear critical speed over model parameters (dfcont optimize): vary {name: (lo, hi)} or "
         "['NAME=[LO,HI]', ...], constraints ['EXPR <= V', ...]; None keeps the case's [optimize]")
      .def("forced", [](const PyCase& p, const py::object& sweep, const py::object& harmonics, const py::object& samples,
                        const py::object& progress) {
        std::vector<std::string> extra = harmonic_sets("forced", harmonics, samples);
        if (!sweep.is_none()) extra.push_back("forced.sweep=" + arg<std::string>(sweep, "sweep", "a str"));
        analysis::Case c = extra.empty() ? p.cs() : p.read(extra);
        require(c, p, "forced");
        c.forced->quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::trace_forced(c.model, *c.forced); });
        return p.record(std::move(r), "forced()", c.model);
      }, "sweep"_a = py::none(), "harmonics"_a = py::none(), "samples"_a = py::none(), "progress"_a = py::none(),
         "forced-response branches with jumps (dfcont forced); sweep: frequency | amplitude")
      .def("jump_curve", [](const PyCase& p, const py::object& progress) {
        require(p.cs(), p, "forced");
        analysis::ForcedOptions o = *p.cs().forced;
        o.quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::fold_curve(p.cs().model, o); });
        return p.record(std::move(r), "jump_curve()", p.cs().model);
      }, "progress"_a = py::none(), "the fold (jump) curve in frequency and input amplitude with its cusp (dfcont forced --two-parameter)")
      .def("random", [](const PyCase& p, const py::object& progress) {
        require(p.cs(), p, "random");
        analysis::RandomOptions o = *p.cs().random;
        o.quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::random_record(p.cs().model, o, analysis::random_response(p.cs().model, o)); });
        return p.record(std::move(r), "random()", p.cs().model);
      }, "progress"_a = py::none(), "statistical linearization: PSD table, rms results of both solvers (dfcont random)")
      .def("random_sweep", [](const PyCase& p, double lo, double hi, const py::object& progress) {
        require(p.cs(), p, "random");
        analysis::RandomOptions o = *p.cs().random;
        o.quiet = quiet_for(progress);
        auto r = run(progress, [&] { return analysis::random_branch(p.cs().model, o, lo, hi); });
        return p.record(std::move(r), "random_sweep()", p.cs().model);
      }, "lo"_a, "hi"_a, "progress"_a = py::none(),
         "the random fixed point continued in the model parameter (dfcont random --sweep)")
      .def("shoot", [](const PyCase& p, const py::object& which, int segments, const std::string& derivatives,
                       double rtol, int max_points, const py::object& progress) {
        analysis::Case c = p.cs();
        const std::string a = which.is_none() ? (c.hunting ? "hunting" : "forced") : arg<std::string>(which, "analysis", "a str or None");
        if (a != "hunting" && a != "forced") throw Error("analysis '" + a + "' must be hunting or forced");
        require(c, p, a);
        analysis::ShootOptions so;
        if (derivatives == "sensitivities") so.derivatives = simulation::Derivatives::sensitivities;
        else if (derivatives == "differences") so.derivatives = simulation::Derivatives::differences;
        else throw Error("derivatives '" + derivatives + "' must be sensitivities or differences");
        if (segments < 1 || segments > 1000) throw Error("segments " + std::to_string(segments) + " must be in 1..1000");
        if (!(rtol >= 1e-14 && rtol <= 1e-4)) throw Error("rtol " + fmt(rtol) + " must be in [1e-14, 1e-4]");
        so.segments = segments, so.rtol = rtol, so.steps.max_points = max_points;
        so.steps.check();
        so.quiet = quiet_for(progress);
        if (c.hunting) c.hunting->harmonics.reset(), c.hunting->quiet = true;
        if (c.forced) c.forced->harmonics.reset(), c.forced->quiet = true;
        auto r = run(progress, [&] {
          return a == "hunting" ? analysis::shoot_hunting(c.model, *c.hunting, analysis::trace_hunting(c.model, *c.hunting), so)
                                : analysis::shoot_forced(c.model, *c.forced, analysis::trace_forced(c.model, *c.forced), so);
        });
        return p.record(std::move(r), "shoot()", c.model);
      }, "analysis"_a = py::none(), "segments"_a = 1, "derivatives"_a = "sensitivities", "rtol"_a = 1e-10,
         "max_points"_a = 300, "progress"_a = py::none(), "exact periodic orbits by shooting (dfcont shoot)")
      .def("simulate", [](const PyCase& p, double t_end, const py::object& y0, double frequency, double amplitude,
                          int samples, const py::object& progress, bool force_large) {
        analysis::SimulateOptions so;
        so.cli = false, so.force_large = force_large;
        so.t_end = t_end, so.frequency = frequency, so.amplitude = amplitude, so.samples = samples;
        if (!y0.is_none()) so.y0 = arg<std::vector<double>>(y0, "y0", "a list of numbers");
        so.quiet = quiet_for(progress);
        const analysis::TimeHistory h = run(progress, [&] { return analysis::simulate_case(p.cs(), so); });
        return time_history(h, p.cs().model);
      }, "t_end"_a = 10.0, "y0"_a = py::none(), "frequency"_a = 0.0, "amplitude"_a = 0.0, "samples"_a = 4000,
         "progress"_a = py::none(), "force_large"_a = false,
         "time integration of the exact equations (dfcont simulate): dict t (samples+1,), q and v (samples+1, n), "
         "dofs, dof_units, events, steps")
      .def("validate", [](const PyCase& p, const py::object& which, int points, const py::object& progress) {
        analysis::Case c = p.cs();
        const std::string a = which.is_none() ? (c.hunting ? "hunting" : c.forced ? "forced" : "random") : arg<std::string>(which, "analysis", "a str or None");
        if (a != "hunting" && a != "forced" && a != "random") throw Error("analysis '" + a + "' must be hunting, forced or random");
        require(c, p, a);
        if (points < 1 || points > 1000) throw Error("points = " + std::to_string(points) + " must be in [1, 1000]");
        c.sim.quiet = quiet_for(progress);
        if (c.random) c.random->quiet = c.sim.quiet;
        if (a == "random") {
          const auto& o = *c.random;
          if (o.input.kind == problems::RandomInput::Kind::spatial)
            throw Error("validate: no Monte Carlo for a spatial track spectrum (sample paths exist for white noise and "
                        "the first-order track filter only)");
          const io::Json j = run(progress, [&] {
            const auto sl = analysis::random_response(c.model, o);
            return analysis::monte_carlo_summary(
                c.model, analysis::monte_carlo(c.model, o, sl, c.sim, o.mc_samples, o.mc_duration, o.mc_step,
                                               static_cast<std::uint64_t>(o.mc_seed)));
          });
          return to_py(j);
        }
        if (c.hunting) c.hunting->harmonics.reset(), c.hunting->quiet = true;
        if (c.forced) c.forced->harmonics.reset(), c.forced->quiet = true;
        const analysis::Validation v = run(progress, [&] {
          return a == "hunting"
                     ? analysis::validate_hunting(c.model, *c.hunting, analysis::trace_hunting(c.model, *c.hunting), c.sim, points)
                     : analysis::validate_forced(c.model, *c.forced, analysis::trace_forced(c.model, *c.forced), c.sim, points);
        });
        py::dict d = to_py(analysis::validation_summary(c.model, a, v));
        d["exact"] = p.record(v.exact, "validate()", c.model);
        return py::object(d);
      }, "analysis"_a = py::none(), "points"_a = 10, "progress"_a = py::none(),
         "DF points against the exact periodic orbits (dfcont validate): validate's summary.json as a dict, with the "
         "exact branch as a Record under 'exact'; random cases: the Monte Carlo comparison")
      .def("__repr__", [](const PyCase& p) {
        return "<dfcont.Case " + p.path + ": model " + p.cs().model.name() + ", parameter " + p.cs().model.parameter() + ">";
      });
}
