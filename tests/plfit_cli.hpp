// Debian's plfit CLI (/usr/bin/plfit) as an independent oracle for the power-law fits
// (docs/statistics.md §4.2, §10.2): one run of `plfit -b FLAGS FILE` and its one-line answer
// "FILE: kind alpha xmin L D [p]".
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace crackle::test {

constexpr const char* kPlfit = "/usr/bin/plfit";

struct PlfitOut {
  char kind = '?';  ///< D (discrete) or C (continuous); '?' when plfit gave no answer
  double alpha = 0, xmin = 0, L = 0, D = 0;
  double p = std::nan("");  ///< the p-value, when plfit printed one (-p)
};

inline PlfitOut run_plfit(const std::string& file, const std::string& flags = "") {
  const std::string cmd = std::string(kPlfit) + " -b " + flags + " '" + file + "'";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {};
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  pclose(pipe);
  PlfitOut r;
  const auto colon = out.rfind(": ");
  if (colon == std::string::npos) return r;
  std::istringstream is(out.substr(colon + 2));
  std::string ps;
  is >> r.kind >> r.alpha >> r.xmin >> r.L >> r.D >> ps;
  if (!ps.empty() && ps != "nan") r.p = std::atof(ps.c_str());
  return r;
}

}  // namespace crackle::test
