// Checks that a --name can be a C++ namespace of its own.
#pragma once

#include <string>

namespace evade {

constexpr size_t kMaxPolicyNameLength = 64;

// True if name is an ASCII C++ identifier: [A-Za-z_][A-Za-z0-9_]*, at most kMaxPolicyNameLength
// characters, not a keyword or alternative token, not reserved (leading "_" + capital, any "__",
// or a leading "_"), and not a namespace the generated code uses ("evade", "std").
// Otherwise false, with *why saying what is wrong.
bool is_valid_policy_name(const std::string& name, std::string* why);

}  // namespace evade
