// Sweep file parser (docs/sweep.md, "The sweep file").
#include "sweep/sweep_file.h"

#include <cctype>
#include <cmath>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"
#include "util/text_check.h"

namespace dda {
namespace {

constexpr long kMaxScenarios = 10000000;

struct Line {
  const std::string& file;
  long n;
  std::vector<std::string> tok;
  InputError err(const std::string& what) const { return input_error(file, n, what); }
  double number(size_t i, const char* what) const {
    if (i >= tok.size()) throw err(std::string("missing ") + what);
    const auto v = parse_double(tok[i]);
    if (!v) throw err(std::string(what) + ": expected a number, got " + excerpt(tok[i]));
    return *v;
  }
};

// normal / lognormal: "A B [min X] [max Y]" from token i on.
void parse_bounds(const Line& l, size_t i, SweepParameter& p) {
  for (; i < l.tok.size(); i += 2) {
    if (l.tok[i] != "min" && l.tok[i] != "max")
      throw l.err("expected 'min VALUE' or 'max VALUE' after the distribution's parameters, got " + excerpt(l.tok[i]));
    (l.tok[i] == "min" ? p.lo : p.hi) = l.number(i + 1, l.tok[i] == "min" ? "min" : "max");
  }
  if (!(p.lo < p.hi)) throw l.err("min must be below max");
}

SweepParameter parse_param(const Line& l) {
  // param NAME TARGET KEY [scale] DIST ARGS...
  const auto& t = l.tok;
  if (t.size() < 5) throw l.err("expected 'param NAME obj2blk|cutblocks|run KEY [scale] DISTRIBUTION VALUES...'");
  SweepParameter p;
  p.line = l.n;
  p.name = t[1];
  for (char c : p.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      throw l.err("parameter name " + excerpt(p.name) + ": use letters, digits, '_', '-' and '.' only (it is a CSV column)");
  if (p.name == "scenario") throw l.err("'scenario' is the table's first column; name the parameter otherwise");
  if (t[2] == "obj2blk") p.target = SweepTarget::Obj2blk;
  else if (t[2] == "cutblocks") p.target = SweepTarget::Cutblocks;
  else if (t[2] == "run") p.target = SweepTarget::RunControl;
  else throw l.err("target " + excerpt(t[2]) + ": expected obj2blk, cutblocks or run");
  p.key = t[3];
  if (p.target != SweepTarget::RunControl && p.key.rfind("--", 0) != 0)
    throw l.err("option " + excerpt(p.key) + " of " + t[2] + ": expected a long option such as --friction-angle");
  if (p.target == SweepTarget::RunControl && (p.key.empty() || p.key[0] == '-'))
    throw l.err("run-control key " + excerpt(p.key) + ": expected a key of run.ctl such as penalty");
  size_t i = 4;
  if (t[i] == "scale") {
    p.scale = true;
    ++i;
  }
  if (i >= t.size()) throw l.err("missing the distribution (uniform, normal, lognormal or choice)");
  const std::string& d = t[i];
  if (d == "uniform") {
    p.dist = Distribution::Uniform;
    p.a = l.number(i + 1, "min");
    p.b = l.number(i + 2, "max");
    if (t.size() > i + 3) throw l.err("uniform takes MIN MAX only");
    if (!(p.a < p.b)) throw l.err("uniform: min must be below max");
  } else if (d == "normal" || d == "lognormal") {
    p.dist = d == "normal" ? Distribution::Normal : Distribution::LogNormal;
    p.a = l.number(i + 1, d == "normal" ? "mean" : "median");
    p.b = l.number(i + 2, d == "normal" ? "standard deviation" : "sigma of ln");
    if (!(p.b > 0)) throw l.err(d + ": the spread must be > 0");
    if (p.dist == Distribution::LogNormal && !(p.a > 0)) throw l.err("lognormal: the median must be > 0");
    parse_bounds(l, i + 3, p);
  } else if (d == "choice") {
    p.dist = Distribution::Choice;
    size_t j = i + 1;
    for (; j < t.size() && t[j] != "weights"; ++j) p.choices.push_back(t[j]);
    if (p.choices.empty()) throw l.err("choice: give at least one value");
    if (j < t.size()) {
      for (size_t k = j + 1; k < t.size(); ++k) {
        const double w = l.number(k, "weight");
        if (!(w > 0)) throw l.err("choice: weights must be > 0");
        p.weights.push_back(w);
      }
      if (p.weights.size() != p.choices.size())
        throw l.err("choice: " + std::to_string(p.choices.size()) + " values but " + std::to_string(p.weights.size()) +
                    " weights");
    } else {
      p.weights.assign(p.choices.size(), 1.0);
    }
    if (p.scale)
      for (const std::string& c : p.choices)
        if (!parse_double(c)) throw l.err("choice with scale: the value " + excerpt(c) + " is not a number");
  } else {
    throw l.err("distribution " + excerpt(d) + ": expected uniform, normal, lognormal or choice");
  }
  return p;
}

}  // namespace

SweepSpec parse_sweep(const std::string& text, const std::string& name) {
  check_no_nul(text, name);
  SweepSpec s;
  s.file = name;
  bool have_n = false, have_seed = false, have_method = false;
  std::istringstream in(text);
  std::string raw;
  long n = 0;
  while (std::getline(in, raw)) {
    ++n;
    const std::string body = raw.substr(0, raw.find('#'));
    Line l{name, n, {}};
    std::istringstream ws(body);
    for (std::string w; ws >> w;) l.tok.push_back(w);
    if (l.tok.empty()) continue;
    const std::string& k = l.tok[0];
    if (k == "scenarios") {
      if (have_n) throw l.err("scenarios given twice");
      if (l.tok.size() != 2) throw l.err("expected 'scenarios N'");
      const auto v = parse_int(l.tok[1]);
      if (!v || *v < 1 || *v > kMaxScenarios)
        throw l.err("scenarios: expected a whole number from 1 to " + std::to_string(kMaxScenarios) + ", got " +
                    excerpt(l.tok[1]));
      s.scenarios = static_cast<long>(*v);
      have_n = true;
    } else if (k == "seed") {
      if (have_seed) throw l.err("seed given twice");
      const auto v = l.tok.size() == 2 ? parse_int(l.tok[1]) : std::nullopt;
      if (!v || *v < 0) throw l.err("expected 'seed N' with N a whole number >= 0");
      s.seed = static_cast<unsigned long long>(*v);
      have_seed = true;
    } else if (k == "method") {
      if (have_method) throw l.err("method given twice");
      if (l.tok.size() != 2 || (l.tok[1] != "lhs" && l.tok[1] != "monte-carlo"))
        throw l.err("expected 'method lhs' (Latin hypercube) or 'method monte-carlo'");
      s.method = l.tok[1] == "lhs" ? SweepMethod::LatinHypercube : SweepMethod::MonteCarlo;
      have_method = true;
    } else if (k == "param") {
      SweepParameter p = parse_param(l);
      for (const SweepParameter& q : s.params) {
        if (q.name == p.name) throw l.err("parameter " + p.name + " already defined on line " + std::to_string(q.line));
        if (q.target == p.target && q.key == p.key)
          throw l.err(p.key + " is already drawn by parameter " + q.name + " (line " + std::to_string(q.line) + ")");
      }
      s.params.push_back(std::move(p));
    } else if (k == "drop") {
      if (l.tok.size() != 3 || (l.tok[1] != "obj2blk" && l.tok[1] != "cutblocks") || l.tok[2].rfind("--", 0) != 0)
        throw l.err("expected 'drop obj2blk|cutblocks --OPTION'");
      (l.tok[1] == "obj2blk" ? s.drop_obj2blk : s.drop_cutblocks).push_back(l.tok[2]);
    } else if (k == "threshold") {
      if (l.tok.size() < 3) throw l.err("expected 'threshold thickness|speed|pressure VALUE...'");
      std::vector<double>* into = l.tok[1] == "thickness" ? &s.thresholds.thickness
                                  : l.tok[1] == "speed"   ? &s.thresholds.speed
                                  : l.tok[1] == "pressure" ? &s.thresholds.pressure
                                                           : nullptr;
      if (!into) throw l.err("threshold " + excerpt(l.tok[1]) + ": expected thickness (m), speed (m/s) or pressure (Pa)");
      for (size_t i = 2; i < l.tok.size(); ++i) {
        const double v = l.number(i, "threshold");
        if (!(v >= 0)) throw l.err("thresholds must be >= 0");
        into->push_back(v);
      }
    } else {
      throw l.err("unknown directive " + excerpt(k) + " (expected method, scenarios, seed, param, drop or threshold)");
    }
  }
  if (!have_n) throw InputError(name + ": no 'scenarios N' line: say how many scenarios to draw");
  if (s.params.empty()) throw InputError(name + ": no 'param' line: a sweep needs at least one parameter");
  return s;
}

SweepSpec read_sweep(const std::string& path) { return parse_sweep(read_all(path), path); }

std::string scenario_id(long i, long scenarios) {
  int width = 4;
  for (long m = 10000; m <= scenarios; m *= 10) ++width;
  std::string d = std::to_string(i);
  return "s" + std::string(d.size() < size_t(width) ? width - d.size() : 0, '0') + d;
}

}  // namespace dda
