// Reading and writing the event log (events.csv, force.csv) and small tidy result tables.
// This is the only file I/O of crackle_analysis; every statistic elsewhere is a pure function.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "model/events.hpp"

namespace crackle::analysis {

using model::BreakEvent;
using model::ForceSample;

/// events.csv: a header line naming the columns, then one row per break. Columns are matched by
/// name (any order; unknown columns are ignored): step,t,beam,rank,y,eps,theta1,theta2,mode,energy.
/// `mode` is 0/1 or the words "stretching"/"bending". Throws std::runtime_error with the line
/// number on a malformed row or a missing required column (step, t, rank, y).
std::vector<BreakEvent> read_events_csv(std::istream& in);
std::vector<BreakEvent> read_events_csv(const std::string& path);
void write_events_csv(std::ostream& out, const std::vector<BreakEvent>& events);
/// The header and one row of events.csv, as write_events_csv writes them (for streaming writers).
inline constexpr const char* events_csv_header = "step,t,beam,rank,y,eps,theta1,theta2,mode,energy\n";
std::string events_csv_row(const BreakEvent& e);
void write_events_csv(const std::string& path, const std::vector<BreakEvent>& events);

/// force.csv: step,t,deflection,f_elastic,f_damping (header matched by name; step and t required).
std::vector<ForceSample> read_force_csv(std::istream& in);
std::vector<ForceSample> read_force_csv(const std::string& path);
void write_force_csv(std::ostream& out, const std::vector<ForceSample>& samples);
/// The header and one row of force.csv; `equilibrium_column` as write_force_csv decides it (some
/// sample is an equilibrium: the quasi-static driving).
std::string force_csv_header(bool equilibrium_column);
std::string force_csv_row(const ForceSample& s, bool equilibrium_column);
void write_force_csv(const std::string& path, const std::vector<ForceSample>& samples);

/// A tidy table: named columns of doubles, one observation per row. Written as CSV with
/// full round-trip precision (%.17g); integers come out without a decimal point.
struct TidyTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  void add_row(std::vector<double> row);  ///< throws if the width differs from columns.size()
};
void write_tidy_csv(std::ostream& out, const TidyTable& table);
void write_tidy_csv(const std::string& path, const TidyTable& table);

/// One number per line (comments '#' and blank lines skipped); used for reference data files.
std::vector<double> read_numbers(const std::string& path);

}  // namespace crackle::analysis
