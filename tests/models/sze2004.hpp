#pragma once
/// @file The published end-shear cantilever table of Sze, Liu & Lo (2004),
/// "Popular benchmark problems for geometric nonlinear analysis of shells",
/// section 3.1, kept in the repository as
/// tests/data/sze2004-cantilever-end-shear.csv (its comment lines cite it):
/// L = 10, b = 1, EI = 100, P_max = 4, i.e. α = P L² / EI = 4 P/P_max. Read by
/// the tests of the elastica, of fem-shell and of the mass-spring models.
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

/// Where the table is: under $PAGETURN_SOURCE_DIR when that is set, else under
/// the source directory compiled into the test (PAGETURN_TEST_SOURCE_DIR, which
/// tests/CMakeLists.txt's pageturn_add_test defines).
inline std::string sze2004_path() {
  const char* root = std::getenv("PAGETURN_SOURCE_DIR");
  return std::string(root ? root : PAGETURN_TEST_SOURCE_DIR) +
         "/tests/data/sze2004-cantilever-end-shear.csv";
}

/// The table's rows (20); empty when the file cannot be read (the callers
/// assert on the count, naming sze2004_path()).
inline std::vector<SzeRow> read_sze2004() {
  std::ifstream in(sze2004_path());
  if (!in) return {};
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

}  // namespace pageturn::reference
