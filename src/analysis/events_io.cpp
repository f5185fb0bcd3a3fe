#include <algorithm>
#include "analysis/events_io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace crackle::analysis {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = line.find(',', start);
    out.push_back(trim(line.substr(start, pos == std::string_view::npos ? pos : pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

[[noreturn]] void fail(std::size_t line_no, const std::string& what) {
  throw std::runtime_error(fmt::format("csv line {}: {}", line_no, what));
}

double to_double(std::string_view s, std::size_t line_no) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size()) fail(line_no, fmt::format("not a number: '{}'", s));
  return v;
}

template <class U>
U to_unsigned(std::string_view s, std::size_t line_no) {
  U v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size()) fail(line_no, fmt::format("not an unsigned integer: '{}'", s));
  return v;
}

/// Reads a header and the rows; calls `row(cells, column index map, line number)`.
template <class F>
void read_table(std::istream& in, const std::vector<std::string>& required, F&& row) {
  std::string line;
  std::size_t line_no = 0;
  std::map<std::string, std::size_t, std::less<>> col;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty() || trim(line).front() == '#') continue;
    const auto cells = split(line);
    for (std::size_t i = 0; i < cells.size(); ++i) col.emplace(std::string(cells[i]), i);
    break;
  }
  for (const auto& r : required)
    if (!col.contains(r)) fail(line_no, fmt::format("missing column '{}'", r));
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto cells = split(line);
    if (cells.size() < col.size()) fail(line_no, fmt::format("{} cells, header has {}", cells.size(), col.size()));
    row(cells, col, line_no);
  }
}

std::optional<std::string_view> cell(const std::vector<std::string_view>& cells,
                                     const std::map<std::string, std::size_t, std::less<>>& col,
                                     std::string_view name) {
  const auto it = col.find(name);
  if (it == col.end()) return std::nullopt;
  return cells[it->second];
}

std::ifstream open_in(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  return f;
}
std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

}  // namespace

std::vector<BreakEvent> read_events_csv(std::istream& in) {
  std::vector<BreakEvent> out;
  read_table(in, {"step", "t", "rank", "y"}, [&](const auto& cells, const auto& col, std::size_t ln) {
    BreakEvent e;
    e.step = to_unsigned<std::uint64_t>(*cell(cells, col, "step"), ln);
    e.t = to_double(*cell(cells, col, "t"), ln);
    e.rank = to_unsigned<std::uint32_t>(*cell(cells, col, "rank"), ln);
    e.y = to_double(*cell(cells, col, "y"), ln);
    if (auto c = cell(cells, col, "beam")) e.beam = to_unsigned<std::uint32_t>(*c, ln);
    if (auto c = cell(cells, col, "eps")) e.eps = to_double(*c, ln);
    if (auto c = cell(cells, col, "theta1")) e.theta1 = to_double(*c, ln);
    if (auto c = cell(cells, col, "theta2")) e.theta2 = to_double(*c, ln);
    if (auto c = cell(cells, col, "energy")) e.energy = to_double(*c, ln);
    if (auto c = cell(cells, col, "mode")) {
      if (*c == "0" || *c == "stretching") e.mode = model::BreakMode::stretching;
      else if (*c == "1" || *c == "bending") e.mode = model::BreakMode::bending;
      else fail(ln, fmt::format("bad mode '{}'", *c));
    }
    out.push_back(e);
  });
  return out;
}

std::vector<BreakEvent> read_events_csv(const std::string& path) {
  auto f = open_in(path);
  return read_events_csv(f);
}

std::string events_csv_row(const BreakEvent& e) {
  return fmt::format("{},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g}\n", e.step, e.t, e.beam, e.rank, e.y,
                     e.eps, e.theta1, e.theta2, static_cast<int>(e.mode), e.energy);
}

void write_events_csv(std::ostream& out, const std::vector<BreakEvent>& events) {
  out << events_csv_header;
  for (const auto& e : events) out << events_csv_row(e);
}

void write_events_csv(const std::string& path, const std::vector<BreakEvent>& events) {
  auto f = open_out(path);
  write_events_csv(f, events);
}

std::vector<ForceSample> read_force_csv(std::istream& in) {
  std::vector<ForceSample> out;
  read_table(in, {"step", "t"}, [&](const auto& cells, const auto& col, std::size_t ln) {
    ForceSample s;
    s.step = to_unsigned<std::uint64_t>(*cell(cells, col, "step"), ln);
    s.t = to_double(*cell(cells, col, "t"), ln);
    if (auto c = cell(cells, col, "deflection")) s.deflection = to_double(*c, ln);
    if (auto c = cell(cells, col, "f_elastic")) s.f_elastic = to_double(*c, ln);
    if (auto c = cell(cells, col, "f_damping")) s.f_damping = to_double(*c, ln);
    if (auto c = cell(cells, col, "equilibrium")) s.equilibrium = to_double(*c, ln) != 0.0;
    out.push_back(s);
  });
  return out;
}

std::vector<ForceSample> read_force_csv(const std::string& path) {
  auto f = open_in(path);
  return read_force_csv(f);
}

void write_force_csv(std::ostream& out, const std::vector<ForceSample>& samples) {
  // The equilibrium column only where a run has equilibria (the quasi-static driving).
  const bool eq = std::any_of(samples.begin(), samples.end(), [](const ForceSample& s) { return s.equilibrium; });
  out << force_csv_header(eq);
  for (const auto& s : samples) out << force_csv_row(s, eq);
}

std::string force_csv_header(bool equilibrium_column) {
  return std::string("step,t,deflection,f_elastic,f_damping") + (equilibrium_column ? ",equilibrium\n" : "\n");
}

std::string force_csv_row(const ForceSample& s, bool equilibrium_column) {
  return fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g}", s.step, s.t, s.deflection, s.f_elastic, s.f_damping) +
         (equilibrium_column ? (s.equilibrium ? ",1\n" : ",0\n") : "\n");
}

void write_force_csv(const std::string& path, const std::vector<ForceSample>& samples) {
  auto f = open_out(path);
  write_force_csv(f, samples);
}

void TidyTable::add_row(std::vector<double> row) {
  if (row.size() != columns.size())
    throw std::invalid_argument(fmt::format("tidy row has {} values, table has {} columns", row.size(), columns.size()));
  rows.push_back(std::move(row));
}

void write_tidy_csv(std::ostream& out, const TidyTable& table) {
  for (std::size_t i = 0; i < table.columns.size(); ++i) out << (i ? "," : "") << table.columns[i];
  out << '\n';
  for (const auto& r : table.rows) {
    for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << fmt::format("{:.17g}", r[i]);
    out << '\n';
  }
}

void write_tidy_csv(const std::string& path, const TidyTable& table) {
  auto f = open_out(path);
  write_tidy_csv(f, table);
}

std::vector<double> read_numbers(const std::string& path) {
  auto f = open_in(path);
  std::vector<double> out;
  std::string line;
  std::size_t ln = 0;
  while (std::getline(f, line)) {
    ++ln;
    const auto s = trim(line);
    if (s.empty() || s.front() == '#') continue;
    out.push_back(to_double(s, ln));
  }
  return out;
}

}  // namespace crackle::analysis
