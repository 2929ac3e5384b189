#pragma once
// Guards shared by the text readers against hostile input (issue 11): bad tokens are quoted as a
// short printable excerpt (a 256 MiB token of NUL bytes must not be copied into a message), and
// binary junk (a NUL byte) is refused with the line it is on.
#include <string>
#include <string_view>

namespace dda {

/// 'token' in single quotes, at most `max_chars` characters of it; bytes outside printable ASCII
/// are written as \xHH, a longer token ends in "..." and says how long it was.
std::string excerpt(std::string_view token, size_t max_chars = 40);

/// Throws InputError "name:line: NUL byte (binary data, not a text file)" at the first NUL byte.
void check_no_nul(std::string_view text, const std::string& name);

/// 1-based line number of byte `offset` of `text`.
long line_of_offset(std::string_view text, size_t offset);

}  // namespace dda
