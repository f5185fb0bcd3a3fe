#include "analysis/fit/input.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace crackle::analysis::fit {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (const char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
      continue;
    }
    if (ch == sep && !quoted) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(trim(cur));
  return out;
}

std::string shorten(const std::string& s) { return s.size() > 40 ? s.substr(0, 37) + "..." : s; }

}  // namespace

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  if (end == b || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  out = v;
  return true;
}

Sample read_sample(const std::string& path, const std::string& column) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec))
    throw InputError(path + ": is a folder, expected a file of numbers");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read");
  Sample s;
  s.source = path;
  s.column = column;
  std::string line;
  std::size_t ln = 0;
  if (column.empty()) {
    while (std::getline(in, line)) {
      ++ln;
      const std::string t = trim(line);
      if (t.empty() || t.front() == '#') continue;
      double v = 0.0;
      if (!parse_number(t, v)) {
        const bool csv = t.find_first_of(",;\t ") != std::string::npos;
        throw InputError(path + ":" + std::to_string(ln) + ": expected one number per line, got '" +
                         shorten(t) + "'" +
                         (csv ? " (a table? choose a column with --column NAME|K)" : ""));
      }
      s.x.push_back(v);
      s.line.push_back(ln);
    }
  } else {
    double k_num = 0.0;
    const bool by_number = parse_number(column, k_num);
    if (by_number && (k_num < 1.0 || k_num != std::floor(k_num)))
      throw InputError("--column " + column +
                       ": expected a header name or a column number 1, 2, ...");
    char sep = ',';
    std::size_t index = by_number ? static_cast<std::size_t>(k_num) - 1 : 0;
    bool first = true;
    while (std::getline(in, line)) {
      ++ln;
      const std::string t = trim(line);
      if (t.empty() || t.front() == '#') continue;
      if (first) {
        sep = t.find(',') != std::string::npos
                  ? ','
                  : (t.find('\t') != std::string::npos
                         ? '\t'
                         : (t.find(';') != std::string::npos ? ';' : ' '));
      }
      std::vector<std::string> f;
      if (sep == ' ') {
        std::string cur;
        for (const char ch : t) {
          if (ch == ' ' || ch == '\t') {
            if (!cur.empty()) f.push_back(cur);
            cur.clear();
          } else {
            cur += ch;
          }
        }
        if (!cur.empty()) f.push_back(cur);
      } else {
        f = split(t, sep);
      }
      if (first) {
        first = false;
        if (!by_number) {
          std::size_t i = 0;
          for (; i < f.size() && f[i] != column; ++i) {
          }
          if (i == f.size()) {
            std::string names;
            for (const auto& n : f) names += (names.empty() ? "" : ", ") + n;
            throw InputError(path + ":" + std::to_string(ln) + ": no column '" + column +
                             "' in the header (columns: " + shorten(names) + ")");
          }
          index = i;
          continue;
        }
        double v = 0.0;
        if (index < f.size() && !parse_number(f[index], v)) continue;  // a header line
      }
      if (index >= f.size())
        throw InputError(path + ":" + std::to_string(ln) + ": only " + std::to_string(f.size()) +
                         " fields, expected column " + column);
      double v = 0.0;
      if (!parse_number(f[index], v))
        throw InputError(path + ":" + std::to_string(ln) + ": column " + column +
                         ": expected a number, got '" + shorten(f[index]) + "'");
      s.x.push_back(v);
      s.line.push_back(ln);
    }
  }
  if (s.x.empty()) throw InputError(path + ": no numbers in the file");
  return s;
}

}  // namespace crackle::analysis::fit
