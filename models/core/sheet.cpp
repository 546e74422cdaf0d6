#include "models/core/sheet.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "models/core/error.hpp"

namespace pageturn {

namespace {

void check_side(double v, const char* what) {
  if (!std::isfinite(v) || v < kMinPageSide || v > kMaxPageSide) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "page %s must be a number of metres in [%g, %g], got %g", what,
                  kMinPageSide, kMaxPageSide, v);
    fail_input(msg);
  }
}

// The presets. Each is one point inside the range the grade's published
// measurements span; the range is in the stock's note, which `pageturn stocks`
// prints. E is the geometric mean of the machine- and cross-direction moduli
// (the models are isotropic) and ν the mean in-plane Poisson ratio.
//
// Sources: grammage by grade from the printing-paper types of ISO 12647-2
// (coated, uncoated) and ISO 12647-3 (newsprint, 40–52 g/m², reference 45);
// apparent density and elastic moduli by grade from K. Niskanen (ed.), Paper
// Physics, 2nd ed., Paperi ja Puu, 2008 (densities 600–700 kg/m³ for newsprint,
// 700–850 for uncoated woodfree, 1000–1300 for coated grades; E of machine-made
// printing papers 2–8 GPa, about twice as stiff along the machine direction as
// across it); in-plane Poisson ratios 0.15–0.45 from G. A. Baum, D. C. Brennan
// and C. C. Habeger, "Orthotropic elastic constants of paper", Tappi 64(8),
// 1981, pp. 97–101. survey: the survey's E = 1370 N/cm (§5.8) read as the
// membrane stiffness E·t = 1.37e5 N/m, so E = 1.37e5 / 1e-4 = 1.37 GPa.
const std::array<PaperStock, 7> kStocks{{
    {"office80", 0.080, 1.0e-4, 3.5e9, 0.33, 5.0 / 6.0,
     "office copy paper, 80 g/m2: caliper 95-110 um, E 2.5-5 GPa; the default"},
    {"survey", 0.080, 1.0e-4, 1.37e9, 0.33, 5.0 / 6.0,
     "the survey's sheet: E*t = 1370 N/cm (survey 5.8) on office paper's grammage and caliper"},
    {"newsprint45", 0.045, 7.0e-5, 3.0e9, 0.33, 5.0 / 6.0,
     "newsprint, 40-52 g/m2: density 600-700 kg/m3, E 2-4 GPa"},
    {"bible40", 0.040, 4.5e-5, 3.0e9, 0.33, 5.0 / 6.0,
     "bible or India paper, 25-50 g/m2: thin and dense (800-950 kg/m3, much filler), E 2-4 GPa"},
    {"book80", 0.080, 1.2e-4, 2.5e9, 0.33, 5.0 / 6.0,
     "uncoated book paper, 60-100 g/m2: bulky (bulk 1.3-2.0 cm3/g), E 2-4 GPa"},
    {"art115", 0.115, 9.5e-5, 5.0e9, 0.33, 5.0 / 6.0,
     "coated art paper, 90-170 g/m2: dense (1000-1300 kg/m3), E 4-7 GPa"},
    {"card250", 0.250, 3.0e-4, 4.0e9, 0.33, 5.0 / 6.0,
     "card of a board book or a plate, 200-350 g/m2: density 700-900 kg/m3, E 3-6 GPa"},
}};

std::string preset_names() {
  std::string valid;
  for (const auto& s : kStocks) valid += (valid.empty() ? "" : ", ") + s.name;
  return valid;
}

/// @p v rounded to 4 significant digits, and its shortest text.
double round4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

struct CustomField {
  std::string_view key, unit;
  double lo, hi;
  double value = std::numeric_limits<double>::quiet_NaN();
};

PaperStock custom_stock(std::string_view text) {
  std::array<CustomField, 4> f{{{"grammage", "g/m2", kMinGrammage, kMaxGrammage},
                                {"thickness", "um", kMinThickness, kMaxThickness},
                                {"E", "GPa", kMinModulus, kMaxModulus},
                                {"nu", "", kMinPoisson, kMaxPoisson}}};
  const std::string form =
      "a custom paper is grammage=G,thickness=T,E=E[,nu=N] (G in g/m2, "
      "T in um, E in GPa)";
  if (text.size() > 120) fail_input("custom paper: too long; " + form);
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string_view item = text.substr(at, comma - at);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      fail_input("custom paper: '" + std::string(item) + "' is not key=value; " + form);
    const std::string_view key = item.substr(0, eq), value = item.substr(eq + 1);
    CustomField* field = nullptr;
    for (auto& c : f)
      if (c.key == key) field = &c;
    if (!field) fail_input("custom paper: unknown field '" + std::string(key) + "'; " + form);
    if (!std::isnan(field->value)) fail_input("custom paper: " + std::string(key) + " given twice");
    double v = 0;
    const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
    if (value.empty() || r.ec != std::errc() || r.ptr != value.data() + value.size() ||
        !std::isfinite(v) || v < field->lo || v > field->hi) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "custom paper: %s must be a number in [%g, %g]%s%s, got '%s'",
                    std::string(key).c_str(), field->lo, field->hi, field->unit.empty() ? "" : " ",
                    std::string(field->unit).c_str(), std::string(value.substr(0, 24)).c_str());
      fail_input(msg);
    }
    field->value = round4(v);
    at = comma + 1;
  }
  if (std::isnan(f[3].value)) f[3].value = 0.33;
  for (const auto& c : f)
    if (std::isnan(c.value))
      fail_input("custom paper: " + std::string(c.key) + " is missing; " + form);
  PaperStock s{"grammage=" + shortest(f[0].value) + ",thickness=" + shortest(f[1].value) +
                   ",E=" + shortest(f[2].value) + ",nu=" + shortest(f[3].value),
               f[0].value / 1e3,
               f[1].value / 1e6,
               f[2].value * 1e9,
               f[3].value,
               5.0 / 6.0,
               "custom"};
  if (s.density() < kMinDensity || s.density() > kMaxDensity) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "custom paper: grammage / thickness = %.0f kg/m3, outside the [%g, %g] kg/m3 of "
                  "paper and board; is thickness in um and grammage in g/m2?",
                  s.density(), kMinDensity, kMaxDensity);
    fail_input(msg);
  }
  return s;
}

}  // namespace

void validate(const Sheet& sheet) {
  check_side(sheet.width, "width");
  check_side(sheet.height, "height");
}

std::string to_string(const Grid& grid) {
  return std::to_string(grid.nx) + "x" + std::to_string(grid.ny);
}

void validate(const Grid& grid, std::string_view what) {
  auto ok = [](int n) { return n >= kMinGridSide && n <= kMaxGridSide; };
  if (!ok(grid.nx) || !ok(grid.ny)) {
    fail_input(std::string(what) + " must be between " +
               to_string(Grid{kMinGridSide, kMinGridSide}) + " and " +
               to_string(Grid{kMaxGridSide, kMaxGridSide}) + " vertices, got " + to_string(grid));
  }
}

double PaperStock::bending_stiffness() const {
  return youngs_modulus * thickness * thickness * thickness /
         (12.0 * (1.0 - poisson_ratio * poisson_ratio));
}

double PaperStock::membrane_stiffness() const { return youngs_modulus * thickness; }

std::span<const PaperStock> paper_stocks() { return kStocks; }

PaperStock paper_stock(std::string_view name) {
  for (const auto& s : kStocks) {
    if (s.name == name) return s;
  }
  if (name.find('=') != std::string_view::npos) return custom_stock(name);
  fail_input("unknown paper stock '" + std::string(name.substr(0, 40)) +
             "'; valid stocks: " + preset_names() + ", or " +
             "grammage=G,thickness=T,E=E[,nu=N] (G in g/m2, T in um, E in GPa)");
}

}  // namespace pageturn
