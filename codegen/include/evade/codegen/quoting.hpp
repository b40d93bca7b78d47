// Text from the command line (paths, file names) made safe to put into generated C++: a hostile
// or odd path must not end a comment, splice lines or break a string literal.
#pragma once

#include <string>
#include <vector>

namespace evade {

// One shell word: as is if it only has [A-Za-z0-9_./=:,+@%-] characters, else '...' (with '\''
// for quotes), or $'...' with \xNN escapes if it holds control or non-ASCII bytes. The result
// never contains a newline and never ends in a backslash.
std::string shell_quote(const std::string& word);
std::string shell_command(const std::vector<std::string>& words);

// The body of a C++ string literal for text: \\ \" and \ooo (three octal digits) for bytes
// outside printable ASCII.
std::string cpp_string_body(const std::string& text);

}  // namespace evade
