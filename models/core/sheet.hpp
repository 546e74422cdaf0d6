#pragma once
/// @file The sheet (page size), the grid it is sampled on, and the paper stocks.

#include <span>
#include <string>
#include <string_view>

namespace pageturn {

/// A page of a book, in metres. At rest it covers x ∈ [0, width], y ∈ [0, height],
/// z = 0, with the spine on the Y axis (docs/architecture.md, "Coordinates").
struct Sheet {
  double width = 0.15;
  double height = 0.22;
};

/// A grid of nx × ny vertices, i along x (from the spine) fastest:
/// index = j·nx + i.
struct Grid {
  int nx = 16;
  int ny = 24;
  int vertex_count() const { return nx * ny; }
  bool operator==(const Grid&) const = default;
};

/// "NXxNY", as the command line writes a grid.
std::string to_string(const Grid& grid);

/// Smallest and largest number of vertices along one side of a grid. The
/// upper bound keeps one pose under 2 MB of doubles (256² · 24 bytes).
inline constexpr int kMinGridSide = 2;
inline constexpr int kMaxGridSide = 256;

/// Smallest page side accepted, in metres: a miniature book's page is about
/// 3 cm, and below a centimetre the paper's own thickness and crease radius
/// (pose_check.hpp) are no longer small beside the page.
inline constexpr double kMinPageSide = 0.01;
/// Largest page side accepted, in metres (a large atlas page is about 0.7 m).
inline constexpr double kMaxPageSide = 2.0;

/// Throws InvalidInput unless the sheet's sides are finite and in
/// [kMinPageSide, kMaxPageSide].
void validate(const Sheet& sheet);
/// Throws InvalidInput unless kMinGridSide ≤ nx, ny ≤ kMaxGridSide; the
/// message calls it @p what.
void validate(const Grid& grid, std::string_view what = "grid");

/// A paper stock: the physical constants every physical model derives its own
/// constants from, so that all of them describe the same sheet (SI units).
struct PaperStock {
  std::string name;         ///< a preset's name, or a custom stock's canonical text
  double grammage;          ///< kg/m²
  double thickness;         ///< m
  double youngs_modulus;    ///< E, Pa
  double poisson_ratio;     ///< ν
  double shear_correction;  ///< K, Reissner–Mindlin shear correction factor
  std::string_view note;    ///< what paper it is, its published range and source

  /// Bending stiffness D = E t³ / 12(1 − ν²), N·m.
  double bending_stiffness() const;
  /// Membrane (stretching) stiffness E·t, N/m.
  double membrane_stiffness() const;
  /// Apparent density grammage / thickness, kg/m³.
  double density() const { return grammage / thickness; }
};

/// The presets (docs/architecture.md, "Paper stocks"): office80, survey and the
/// papers books are printed on.
std::span<const PaperStock> paper_stocks();

/// The stock called @p name: a preset's name, or a custom stock written
/// "grammage=G,thickness=T,E=E[,nu=N]" with G in g/m², T in µm, E in GPa
/// (keys in any order). A custom stock's values are rounded to 4 significant
/// digits and its name is their canonical text (the order above, nu always
/// given), so that equal papers share one name and one cache table. Throws
/// InvalidInput naming the valid presets, or the field that is wrong and its
/// range.
PaperStock paper_stock(std::string_view name);

/// Bounds of a custom stock's fields, in the units the text writes them in.
inline constexpr double kMinGrammage = 10, kMaxGrammage = 1000;    // g/m²
inline constexpr double kMinThickness = 10, kMaxThickness = 2000;  // µm
inline constexpr double kMinModulus = 0.05, kMaxModulus = 50;      // GPa
inline constexpr double kMinPoisson = 0, kMaxPoisson = 0.49;       // —
inline constexpr double kMinDensity = 150, kMaxDensity = 2000;     // kg/m³

}  // namespace pageturn
