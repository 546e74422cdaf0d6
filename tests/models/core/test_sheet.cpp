#include "models/core/sheet.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "models/core/error.hpp"

namespace pageturn {
namespace {

TEST(PaperStock, Office80MatchesDesignConstants) {
  const PaperStock& s = paper_stock("office80");
  EXPECT_DOUBLE_EQ(s.grammage, 0.080);
  EXPECT_DOUBLE_EQ(s.thickness, 1.0e-4);
  EXPECT_DOUBLE_EQ(s.youngs_modulus, 3.5e9);
  EXPECT_DOUBLE_EQ(s.poisson_ratio, 0.33);
  EXPECT_DOUBLE_EQ(s.shear_correction, 5.0 / 6.0);
  // D = E t³ / 12(1 − ν²) ≈ 0.33 mN·m, like measured 80 g/m² copy paper.
  EXPECT_NEAR(s.bending_stiffness(), 3.5e9 * 1e-12 / (12 * (1 - 0.33 * 0.33)), 1e-12);
  EXPECT_NEAR(s.bending_stiffness(), 0.33e-3, 0.01e-3);
  EXPECT_DOUBLE_EQ(s.membrane_stiffness(), 3.5e5);
}

TEST(PaperStock, SurveyStockReadsEAsMembraneStiffness) {
  // 1370 N/cm = 1.37e5 N/m = E·t with t = 0.1 mm.
  EXPECT_NEAR(paper_stock("survey").membrane_stiffness(), 1.37e5, 1e-6);
}

TEST(PaperStock, UnknownNameListsTheValidOnes) {
  try {
    paper_stock("vellum");
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("office80"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vellum"), std::string::npos);
  }
}

TEST(PaperStock, EveryPresetIsPaperAndSaysWhatPaper) {
  // The papers books are printed on, each within what a custom stock may be
  // (so a preset is never a sheet the custom form would refuse) and ordered
  // as paper is: bible paper bends easiest, card hardest.
  ASSERT_GE(paper_stocks().size(), 7u);
  for (const PaperStock& s : paper_stocks()) {
    EXPECT_FALSE(s.note.empty()) << s.name;
    EXPECT_GE(s.grammage * 1e3, kMinGrammage) << s.name;
    EXPECT_LE(s.grammage * 1e3, kMaxGrammage) << s.name;
    EXPECT_GE(s.density(), 600) << s.name;
    EXPECT_LE(s.density(), 1300) << s.name;
    EXPECT_GE(s.poisson_ratio, 0.15) << s.name;
    EXPECT_LE(s.poisson_ratio, 0.45) << s.name;
    EXPECT_EQ(paper_stock(s.name).name, s.name);
  }
  for (const char* name :
       {"office80", "survey", "newsprint45", "bible40", "book80", "art115", "card250"})
    EXPECT_NO_THROW(paper_stock(name)) << name;
  EXPECT_LT(paper_stock("bible40").bending_stiffness(),
            paper_stock("newsprint45").bending_stiffness());
  EXPECT_LT(paper_stock("newsprint45").bending_stiffness(),
            paper_stock("office80").bending_stiffness());
  EXPECT_LT(paper_stock("office80").bending_stiffness(),
            paper_stock("card250").bending_stiffness());
}

TEST(PaperStock, ACustomPaperIsReadInItsUnitsAndNamedCanonically) {
  const PaperStock s = paper_stock("thickness=120,E=2.5,grammage=80,nu=0.3");
  EXPECT_EQ(s.name, "grammage=80,thickness=120,E=2.5,nu=0.3");
  EXPECT_DOUBLE_EQ(s.grammage, 0.080);
  EXPECT_DOUBLE_EQ(s.thickness, 1.2e-4);
  EXPECT_DOUBLE_EQ(s.youngs_modulus, 2.5e9);
  EXPECT_DOUBLE_EQ(s.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(s.shear_correction, 5.0 / 6.0);
  // The canonical name is a fixed point, and rounding to 4 digits makes
  // papers that differ past them one stock (one cache table).
  EXPECT_EQ(paper_stock(s.name).name, s.name);
  EXPECT_EQ(paper_stock("grammage=80.00004,thickness=120,E=2.5,nu=0.3").name, s.name);
  EXPECT_EQ(paper_stock("grammage=80,thickness=100,E=3.5").name,
            "grammage=80,thickness=100,E=3.5,nu=0.33");
  EXPECT_LE(paper_stock("grammage=123.456,thickness=123.456,E=12.3456,nu=0.333333").name.size(),
            64u);  // a cache key's string limit
}

TEST(PaperStock, ABadCustomPaperNamesItsField) {
  const std::pair<const char*, const char*> bad[] = {
      {"grammage=80,thickness=100", "E is missing"},
      {"grammage=80,thickness=100,E=3.5,", "not key=value"},
      {"grammage=80,,thickness=100,E=3.5", "not key=value"},
      {"grammage=80,thickness=100,E=", "E must be a number"},
      {"grammage=80,thickness=100,E=nan", "E must be a number"},
      {"grammage=80,thickness=100,E=inf", "E must be a number"},
      {"grammage=80,thickness=100,E=3.5GPa", "E must be a number"},
      {"grammage=0.08,thickness=100,E=3.5", "grammage must be a number in [10, 1000] g/m2"},
      {"grammage=80,thickness=0.0001,E=3.5", "thickness must be a number in [10, 2000] um"},
      {"grammage=80,thickness=100,E=3.5,nu=-0.1", "nu must be"},
      {"grammage=80,thickness=100,E=3.5,nu=0.5", "nu must be"},
      {"grammage=80,thickness=100,E=3.5,G=1", "unknown field 'G'"},
      {"grammage=80,thickness=100,E=3.5,E=3.5", "E given twice"},
      {"grammage=900,thickness=100,E=3.5", "kg/m3"},
      {"grammage=10,thickness=2000,E=3.5", "kg/m3"},
  };
  for (const auto& [text, mentions] : bad) {
    try {
      paper_stock(text);
      ADD_FAILURE() << text << ": expected InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(mentions), std::string::npos)
          << text << ": " << e.what();
    }
  }
  EXPECT_THROW(paper_stock(std::string(200, '=')), InvalidInput);
}

TEST(Sheet, RejectsNonPositiveNonFiniteTinyAndHugeSides) {
  const double bad[] = {0.0,
                        -0.1,
                        std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        kMaxPageSide * 1.01,
                        5e-324,
                        1e-12,
                        kMinPageSide * 0.99};
  for (double v : bad) {
    EXPECT_THROW(validate(Sheet{v, 0.2}), InvalidInput) << v;
    EXPECT_THROW(validate(Sheet{0.2, v}), InvalidInput) << v;
  }
  EXPECT_NO_THROW(validate(Sheet{0.15, 0.22}));
  EXPECT_NO_THROW(validate(Sheet{kMaxPageSide, kMinPageSide}));
}

TEST(Grid, RejectsSidesOutsideTheDocumentedRange) {
  EXPECT_THROW(validate(Grid{1, 10}), InvalidInput);
  EXPECT_THROW(validate(Grid{10, 1}), InvalidInput);
  EXPECT_THROW(validate(Grid{0, 0}), InvalidInput);
  EXPECT_THROW(validate(Grid{-5, 10}), InvalidInput);
  EXPECT_THROW(validate(Grid{kMaxGridSide + 1, 10}), InvalidInput);
  EXPECT_NO_THROW(validate(Grid{kMinGridSide, kMinGridSide}));
  EXPECT_NO_THROW(validate(Grid{kMaxGridSide, kMaxGridSide}));
}

}  // namespace
}  // namespace pageturn
