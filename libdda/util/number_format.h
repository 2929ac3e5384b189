#pragma once
// Shortest round-trip text for doubles (std::to_chars) and strict parsing (std::from_chars).
// format -> parse gives back the same double bit for bit; parse accepts only a complete, finite
// decimal number ("1", "-2.5", "3e-7"): no leading '+', no whitespace, no trailing characters,
// no "nan"/"inf", no values that overflow a double.
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace dda {

/// Appends the shortest text that reads back as exactly `v` (e.g. "0.1", "1e+20", "-0").
/// Non-finite values come out as "nan"/"inf"/"-inf", which parse_double rejects.
inline void append_double(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline std::string format_double(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

inline void append_int(std::string& out, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// Parses [first, last) completely as a finite double; false if anything is wrong.
inline bool parse_double(const char* first, const char* last, double& out) {
  if (first == last) return false;
  double v = 0;
  const auto r = std::from_chars(first, last, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != last || !std::isfinite(v)) return false;
  out = v;
  return true;
}

inline std::optional<double> parse_double(std::string_view s) {
  double v = 0;
  if (!parse_double(s.data(), s.data() + s.size(), v)) return std::nullopt;
  return v;
}

/// Parses [first, last) completely as a decimal integer (optional '-') that fits `long long`.
inline bool parse_int(const char* first, const char* last, long long& out) {
  if (first == last) return false;
  long long v = 0;
  const auto r = std::from_chars(first, last, v, 10);
  if (r.ec != std::errc() || r.ptr != last) return false;
  out = v;
  return true;
}

inline std::optional<long long> parse_int(std::string_view s) {
  long long v = 0;
  if (!parse_int(s.data(), s.data() + s.size(), v)) return std::nullopt;
  return v;
}

}  // namespace dda
