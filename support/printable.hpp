// User text as an error message may echo it: a key, a value or a file name typed by a user can
// hold terminal escape sequences ("\x1b[2J") or be 75 MB long, and neither may reach stderr as is.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace isac {

// `text` made safe to print: ASCII control bytes are escaped (\n, \t, \r, else \x1b), so are
// bytes that are not valid UTF-8 (\xff) and the Unicode controls a terminal may act on (C1
// controls U+0080-U+009F, bidirectional overrides U+202A-U+202E, U+2066-U+2069: \u202e).
// Other UTF-8 (e.g. "é") is kept. A text longer than `max_chars` characters is cut there and
// ends with "... (N bytes)", N the length of the whole text.
std::string printable(std::string_view text, std::size_t max_chars = 60);

}  // namespace isac
