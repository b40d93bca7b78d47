// Strict parsing of numbers and lists for the command line: whole string, finite values.
#pragma once

#include <string>
#include <vector>

namespace evade::cli {

// Parses "v1,v2,...,vn" into exactly `count` finite doubles; throws CliError naming `what`.
std::vector<double> parse_double_list(const std::string& text, size_t count,
                                      const std::string& what);
// Parses a finite double; throws CliError naming `what`.
double parse_double(const std::string& text, const std::string& what);

}  // namespace evade::cli
