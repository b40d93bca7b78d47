#include "evade/codegen/identifier.hpp"

#include <cstring>

namespace evade {
namespace {

// C++17 keywords and alternative tokens ([lex.key], [lex.digraph]), plus C++20 ones a later
// compiler of the generated code would refuse.
constexpr const char* kReserved[] = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
    "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept",
    "const", "consteval", "constexpr", "constinit", "const_cast", "continue", "co_await",
    "co_return", "co_yield", "decltype", "default", "delete", "do", "double", "dynamic_cast",
    "else", "enum", "explicit", "export", "extern", "false", "float", "for", "friend", "goto", "if",
    "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq", "nullptr",
    "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
    "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast",
    "struct", "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef",
    "typeid", "typename", "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t",
    "while", "xor", "xor_eq",
    // Names the generated code itself relies on.
    "evade", "std"};

bool is_letter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

bool is_valid_policy_name(const std::string& name, std::string* why) {
  if (name.empty()) {
    *why = "is empty";
    return false;
  }
  if (name.size() > kMaxPolicyNameLength) {
    *why = "is longer than " + std::to_string(kMaxPolicyNameLength) + " characters";
    return false;
  }
  if (!(is_letter(name[0]) || name[0] == '_')) {
    *why = "must start with a letter or '_'";
    return false;
  }
  for (const char c : name) {
    if (!(is_letter(c) || is_digit(c) || c == '_')) {
      *why = "may only contain ASCII letters, digits and '_'";
      return false;
    }
  }
  if (name[0] == '_' || name.find("__") != std::string::npos) {
    *why = "is reserved for the implementation (leading '_' or '__')";
    return false;
  }
  for (const char* word : kReserved) {
    if (name == word) {
      *why = "is a C++ keyword or a namespace the generated code uses";
      return false;
    }
  }
  return true;
}

}  // namespace evade
