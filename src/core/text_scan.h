#pragma once

// Fast scanning of whitespace-separated text files (OBJ, MakeHuman targets): the whole file is
// read once and tokens are parsed with std::from_chars, with no stream per number.

#include <string>
#include <string_view>

namespace bodies {

// The whole file; InputError "PATH: cannot open file" when it cannot be read.
std::string ReadWholeFile(const std::string& path);

// Splits off the next token (separated by spaces, tabs or '\r') of `rest`; empty at the end.
std::string_view NextToken(std::string_view& rest);

// Whole-token parses: false unless the entire token is a (finite) number.
bool ParseDouble(std::string_view token, double& value);
bool ParseInt(std::string_view token, int& value);

}  // namespace bodies
