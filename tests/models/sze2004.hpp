#pragma once
/// @file The published end-shear cantilever table of Sze, Liu & Lo (2004),
/// section 3.1 (`../shared/reference/sze2004-cantilever-end-shear.csv`): L = 10,
/// b = 1, EI = 100, P_max = 4, i.e. α = P L² / EI = 4 P/P_max. Read by the
/// tests of the elastica, of fem-shell and of the mass-spring models.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pageturn::reference {

struct SzeRow {
  double load_ratio = 0;  ///< P / P_max
  double u = 0;           ///< tip displacement along the length (inward), of L = 10
  double w = 0;           ///< tip deflection, of L = 10
};
inline constexpr double kSzeLength = 10.0, kSzeBending = 100.0, kSzeMaxLoad = 4.0;

/// The table's rows (20), from $PAGETURN_SOURCE_DIR/../shared/reference or
/// /work/shared/reference; empty if neither has it.
inline std::vector<SzeRow> read_sze2004() {
  std::vector<std::string> candidates;
  if (const char* root = std::getenv("PAGETURN_SOURCE_DIR"))
    candidates.push_back(std::string(root) + "/../shared/reference/sze2004-cantilever-end-shear.csv");
  candidates.push_back("/work/shared/reference/sze2004-cantilever-end-shear.csv");
  for (const auto& path : candidates) {
    std::ifstream in(path);
    if (!in) continue;
    std::vector<SzeRow> rows;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line[0] == 'p') continue;
      SzeRow r;
      char c1 = 0, c2 = 0;
      std::istringstream ss(line);
      if (ss >> r.load_ratio >> c1 >> r.u >> c2 >> r.w) rows.push_back(r);
    }
    return rows;
  }
  return {};
}

}  // namespace pageturn::reference
