#include "dfcont/core/monitors.hpp"

#include <algorithm>
#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::core {

const char* kind_name(SpecialKind k) {
  switch (k) {
    case SpecialKind::fold: return "fold";
    case SpecialKind::bound: return "bound";
    case SpecialKind::event: return "event";
    case SpecialKind::stability_change: return "stability_change";
    case SpecialKind::jump_up: return "jump_up";
    case SpecialKind::jump_down: return "jump_down";
    case SpecialKind::cusp: return "cusp";
  }
  return "special";
}

bool Monitor::crossed(const Sample& a, const Sample& b) const { return (test(a, a, b) < 0.0) != (test(b, a, b) < 0.0); }

std::string Monitor::stop_reason(const Sample&) const { return name(); }

namespace {

class Fold : public Monitor {
 public:
  Fold(int i, std::string n) : i_(i), name_(std::move(n)) {}
  SpecialKind kind() const override { return SpecialKind::fold; }
  std::string name() const override { return "fold in " + name_; }
  // A branch running straight across the unknown (a linear system's vertical line of limit
  // cycles) has that tangent component at rounding level: its sign is noise, so neither a flip
  // along the line nor the corner where the branch leaves it is a fold. But a step from (or to)
  // such a stretch whose other end's tangent clearly points back against the step turned within
  // it (an exact branch leaving the neutral family and folding at once): there the flat samples
  // count as lying before the turn. "Clearly": kTurned, so that the step's secant is far above
  // the stretch's noise.
  double test(const Sample& s, const Sample& a, const Sample& b) const override {
    const double t = s.tangent(i_), ta = a.tangent(i_), tb = b.tangent(i_);
    if (!flat(t) || flat(ta) == flat(tb)) return t;
    return -std::copysign(kFlat, flat(ta) ? tb : ta);
  }
  bool crossed(const Sample& a, const Sample& b) const override {
    const double ta = a.tangent(i_), tb = b.tangent(i_);
    if (flat(ta) && flat(tb)) return false;
    if (!flat(ta) && !flat(tb)) return (ta < 0.0) != (tb < 0.0);
    const double t = flat(ta) ? tb : ta;
    return std::abs(t) > kTurned && t * (b.x(i_) - a.x(i_)) < 0.0;
  }
  static constexpr double kFlat = 1e-9, kTurned = 1e-6;  // of the unit tangent
  static bool flat(double t) { return std::abs(t) <= kFlat; }
  int turning() const override { return i_; }

 private:
  int i_;
  std::string name_;
};

class Bound : public Monitor {
 public:
  Bound(int i, double lo, double hi, std::string n) : i_(i), lo_(lo), hi_(hi), name_(std::move(n)) {}
  SpecialKind kind() const override { return SpecialKind::bound; }
  std::string name() const override { return name_; }
  bool crossed(const Sample& a, const Sample& b) const override {
    (void)a;
    return !(b.x(i_) >= lo_ && b.x(i_) <= hi_);
  }
  // Distance to the edge the step leaves by.
  double test(const Sample& s, const Sample&, const Sample& b) const override { return s.x(i_) - edge(b); }
  bool stops() const override { return true; }
  bool needs_tangent() const override { return false; }
  std::string stop_reason(const Sample& b) const override { return "reached " + name_ + " = " + fmt(edge(b)); }
  double edge(const Sample& b) const { return b.x(i_) < lo_ ? lo_ : hi_; }
  // To 1e-9 of the step's span: 1e-12 absolute is below the corrector's own accuracy.
  double tolerance(const Sample&, const Sample&, double ga, double gb) const override {
    return std::max(1e-12, 1e-9 * std::max(std::fabs(ga), std::fabs(gb)));
  }

 private:
  int i_;
  double lo_, hi_;
  std::string name_;
};

class Event : public Monitor {
 public:
  Event(std::string n, std::function<double(const Eigen::VectorXd&)> g, bool stop, double relative)
      : name_(std::move(n)), g_(std::move(g)), stop_(stop), relative_(relative) {}
  SpecialKind kind() const override { return SpecialKind::event; }
  std::string name() const override { return name_; }
  double test(const Sample& s, const Sample&, const Sample&) const override { return g_(s.x); }
  bool stops() const override { return stop_; }
  bool needs_tangent() const override { return false; }
  std::string stop_reason(const Sample&) const override { return "event " + name_; }
  double tolerance(const Sample& a, const Sample& b, double ga, double gb) const override {
    return relative_ > 0.0 ? relative_ * std::max(std::fabs(ga), std::fabs(gb)) : Monitor::tolerance(a, b, ga, gb);
  }
  double bracket() const override { return relative_ > 0.0 ? relative_ : Monitor::bracket(); }

 private:
  std::string name_;
  std::function<double(const Eigen::VectorXd&)> g_;
  bool stop_;
  double relative_;
};

class StabilityChange : public Monitor {
 public:
  SpecialKind kind() const override { return SpecialKind::stability_change; }
  std::string name() const override { return "stability change"; }
  bool needs_spectrum() const override { return true; }
  // Located relative to the margins at the step's ends, to 1e-5 of the step: a verdict is only
  // as sharp as its method (Table 4-1 perturbs the amplitude by xi = 1e-4). Margins below the
  // spectra's resolution are round-off: any point of the step is as good (one iterate).
  double tolerance(const Sample& a, const Sample& b, double ga, double gb) const override {
    const double floor = std::max(a.spectrum ? a.spectrum->resolution : 0.0, b.spectrum ? b.spectrum->resolution : 0.0);
    return std::max(1e-5 * std::max(std::fabs(ga), std::fabs(gb)), floor);
  }
  double bracket() const override { return 1e-5; }
  bool crossed(const Sample& a, const Sample& b) const override {
    return a.spectrum && b.spectrum && a.spectrum->known() && b.spectrum->known() &&
           a.spectrum->unstable != b.spectrum->unstable;
  }
  double test(const Sample& s, const Sample& a, const Sample& b) const override {
    const std::size_t k = static_cast<std::size_t>(std::min(a.spectrum->unstable, b.spectrum->unstable));
    if (!s.spectrum || k >= s.spectrum->margins.size()) throw Error("stability monitor: no spectrum at a sample");
    return s.spectrum->margins[k];
  }
};

}  // namespace

MonitorPtr fold_monitor(int index, std::string name) { return std::make_shared<Fold>(index, std::move(name)); }

MonitorPtr bound_monitor(int index, double lo, double hi, std::string name) {
  return std::make_shared<Bound>(index, lo, hi, std::move(name));
}

MonitorPtr event_monitor(std::string name, std::function<double(const Eigen::VectorXd&)> g, bool stop, double relative) {
  return std::make_shared<Event>(std::move(name), std::move(g), stop, relative);
}

MonitorPtr stability_monitor() { return std::make_shared<StabilityChange>(); }

}  // namespace dfcont::core
