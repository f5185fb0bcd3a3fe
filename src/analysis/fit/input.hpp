// Reading a data set for `crackle fit`: one number per line, or one column of a CSV (comma, tab or
// semicolon separated, chosen by the header line), with the line number of every value kept so
// that later checks (negative values, non-integers under --discrete) can name it.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace crackle::analysis::fit {

/// Bad input: the message names the file, the line or option, and what was expected. The
/// command maps it to exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Sample {
  std::string source;  ///< the file name, for messages
  std::string column;  ///< the column's header name or number ("" = one per line)
  std::vector<double> x;
  std::vector<std::size_t> line;  ///< 1-based line of each value
};

/// Reads `path`. column empty: every non-blank line that is not a '#' comment must hold exactly
/// one number. Otherwise `column` is a header name or a 1-based column number K; the first line
/// is a header when a name is given or when its K-th field is not a number. Empty fields, text,
/// nan and inf are refused with the line number; an empty result is refused too.
Sample read_sample(const std::string& path, const std::string& column = "");

/// Parses a whole string as a finite double (no trailing characters).
bool parse_number(const std::string& s, double& out);

}  // namespace crackle::analysis::fit
