#include "io/option_values.h"

#include <array>
#include <charconv>
#include <cmath>

#include "util/error.h"

namespace dda {

Vec3 parse_vec3_option(const std::string& s, const std::string& what) {
  std::array<double, 3> v{};
  size_t pos = 0;
  for (size_t i = 0; i < 3; ++i) {
    const size_t end = i < 2 ? s.find(',', pos) : s.size();
    if (end == std::string::npos) throw InputError(what + ": expected x,y,z, got '" + s + "'");
    const std::string tok = s.substr(pos, end - pos);
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v[i]);
    if (tok.empty() || r.ec != std::errc() || r.ptr != tok.data() + tok.size() || !std::isfinite(v[i]))
      throw InputError(what + ": '" + tok + "' is not a number (expected x,y,z)");
    pos = end + 1;
  }
  return {v[0], v[1], v[2]};
}

}  // namespace dda
