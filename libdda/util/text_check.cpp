#include "util/text_check.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "util/error.h"

namespace dda {

std::string excerpt(std::string_view t, size_t max_chars) {
  std::string s = "'";
  const size_t n = std::min(t.size(), max_chars);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c >= 0x20 && c < 0x7f) {
      s += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      s += buf;
    }
  }
  s += "'";
  if (t.size() > n) s += "... (" + std::to_string(t.size()) + " bytes)";
  return s;
}

long line_of_offset(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

void check_no_nul(std::string_view text, const std::string& name) {
  const void* z = std::memchr(text.data(), '\0', text.size());
  if (!z) return;
  const size_t at = static_cast<size_t>(static_cast<const char*>(z) - text.data());
  throw input_error(name, line_of_offset(text, at), "NUL byte (binary data: not a text file, or junk after its end)");
}

}  // namespace dda
