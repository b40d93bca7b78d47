#include "evade/codegen/quoting.hpp"

#include <cstdio>
#include <cstring>

namespace evade {
namespace {

bool is_plain(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         std::strchr("_./=:,+@%-", c) != nullptr;
}
bool is_printable(unsigned char c) {
  return c >= 0x20 && c <= 0x7e;
}

}  // namespace

std::string shell_quote(const std::string& word) {
  bool plain = !word.empty(), printable = true;
  for (const char ch : word) {
    const auto c = static_cast<unsigned char>(ch);
    plain = plain && c != 0 && is_plain(c);
    printable = printable && is_printable(c);
  }
  if (plain) return word;
  if (printable) {
    std::string quoted = "'";
    for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
  }
  std::string quoted = "$'";
  for (const char ch : word) {
    const auto c = static_cast<unsigned char>(ch);
    if (is_printable(c) && c != '\'' && c != '\\') {
      quoted += ch;
    } else {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\x%02x", static_cast<unsigned>(c));
      quoted += escape;
    }
  }
  return quoted + "'";
}

std::string shell_command(const std::vector<std::string>& words) {
  std::string command;
  for (const std::string& word : words) command += (command.empty() ? "" : " ") + shell_quote(word);
  return command;
}

std::string cpp_string_body(const std::string& text) {
  std::string body;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\' || c == '"') {
      body += '\\';
      body += ch;
    } else if (is_printable(c)) {
      body += ch;
    } else {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\%03o", static_cast<unsigned>(c));
      body += escape;
    }
  }
  return body;
}

}  // namespace evade
