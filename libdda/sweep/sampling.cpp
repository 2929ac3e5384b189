// Latin hypercube / Monte Carlo draws of a sweep's parameters and the scenario table (docs/sweep.md).
#include "sweep/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"
#include "util/text_check.h"

namespace dda {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

// The parameter's own stream: std::mt19937_64's sequence is fixed by the C++ standard, and only its
// raw 64-bit outputs are used (the standard's distributions differ between libraries).
class Stream {
 public:
  Stream(unsigned long long seed, const std::string& name) : g_(splitmix64(splitmix64(seed) ^ fnv1a(name))) {}
  double uniform_open() { return (static_cast<double>(g_() >> 11) + 0.5) * 0x1.0p-53; }  // in (0, 1)
  std::uint64_t below(std::uint64_t n) { return g_() % n; }

 private:
  std::mt19937_64 g_;
};

// N numbers in (0, 1): one per stratum [k/N, (k+1)/N) in a random order (LHS), or independent.
std::vector<double> unit_draws(const SweepSpec& s, const SweepParameter& p) {
  Stream r(s.seed, p.name);
  const size_t n = static_cast<size_t>(s.scenarios);
  std::vector<double> u(n);
  if (s.method == SweepMethod::MonteCarlo) {
    for (double& v : u) v = r.uniform_open();
    return u;
  }
  std::vector<size_t> perm(n);
  for (size_t i = 0; i < n; ++i) perm[i] = i;
  for (size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[r.below(i)]);  // Fisher-Yates
  for (size_t i = 0; i < n; ++i) u[i] = (static_cast<double>(perm[i]) + r.uniform_open()) / static_cast<double>(n);
  return u;
}

double truncated_normal(double u, double mean, double sd, double lo, double hi) {
  const double pa = lo > -1e300 ? normal_cdf((lo - mean) / sd) : 0.0;
  const double pb = hi < 1e300 ? normal_cdf((hi - mean) / sd) : 1.0;
  double p = pa + u * (pb - pa);
  p = std::min(std::max(p, 1e-300), 1 - 0x1.0p-53);
  const double x = mean + sd * normal_quantile(p);
  return std::min(std::max(x, lo), hi);
}

std::string draw_text(const SweepParameter& p, double u) {
  switch (p.dist) {
    case Distribution::Uniform:
      return format_double(p.a + u * (p.b - p.a));
    case Distribution::Normal:
      return format_double(truncated_normal(u, p.a, p.b, p.lo, p.hi));
    case Distribution::LogNormal: {
      const double lo = p.lo > 0 ? std::log(p.lo) : -1e308, hi = p.hi < 1e300 ? std::log(p.hi) : 1e308;
      return format_double(std::exp(truncated_normal(u, std::log(p.a), p.b, lo, hi)));
    }
    case Distribution::Choice: {
      double total = 0;
      for (double w : p.weights) total += w;
      double cum = 0;
      for (size_t i = 0; i < p.choices.size(); ++i) {
        cum += p.weights[i];
        if (u * total < cum) return p.choices[i];
      }
      return p.choices.back();
    }
  }
  return {};
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double plow = 0.02425;
  double x;
  if (p < plow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // one Halley step on Phi(x) - p
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

ScenarioTable expand_sweep(const SweepSpec& s) {
  ScenarioTable t;
  const size_t n = static_cast<size_t>(s.scenarios);
  for (long i = 1; i <= s.scenarios; ++i) t.ids.push_back(scenario_id(i, s.scenarios));
  t.rows.assign(n, {});
  for (const SweepParameter& p : s.params) {
    t.columns.push_back(p.name);
    const std::vector<double> u = unit_draws(s, p);
    for (size_t i = 0; i < n; ++i) t.rows[i].push_back(draw_text(p, u[i]));
  }
  return t;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r ") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string table_csv(const ScenarioTable& t) {
  std::string out = "scenario";
  for (const std::string& c : t.columns) out += "," + csv_field(c);
  out += "\n";
  for (size_t i = 0; i < t.ids.size(); ++i) {
    out += t.ids[i];
    for (const std::string& v : t.rows[i]) out += "," + csv_field(v);
    out += "\n";
  }
  return out;
}

namespace {

// One CSV record's fields (RFC 4180 quoting; no newlines inside fields).
std::vector<std::string> split_csv(const std::string& line, const std::string& name, long n) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') f.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else f.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  if (quoted) throw input_error(name, n, "unterminated quoted field");
  return f;
}

}  // namespace

ScenarioTable parse_table_csv(const std::string& text, const std::string& name) {
  check_no_nul(text, name);
  ScenarioTable t;
  std::istringstream in(text);
  std::string line;
  long n = 0;
  std::set<std::string> seen;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f = split_csv(line, name, n);
    if (n == 1) {
      if (f[0] != "scenario") throw input_error(name, n, "the first column must be 'scenario' (a scenario table)");
      t.columns.assign(f.begin() + 1, f.end());
      continue;
    }
    if (f.size() != t.columns.size() + 1)
      throw input_error(name, n, std::to_string(f.size()) + " fields, the header has " + std::to_string(t.columns.size() + 1));
    if (f[0].empty()) throw input_error(name, n, "empty scenario id");
    if (!seen.insert(f[0]).second) throw input_error(name, n, "scenario " + excerpt(f[0]) + " appears twice");
    t.ids.push_back(f[0]);
    t.rows.emplace_back(f.begin() + 1, f.end());
  }
  if (n == 0) throw InputError(name + ": empty file (expected a scenario table)");
  return t;
}

ScenarioTable read_table_csv(const std::string& path) { return parse_table_csv(read_all(path), path); }

}  // namespace dda
