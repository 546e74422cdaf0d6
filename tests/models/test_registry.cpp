#include "models/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "models/core/error.hpp"

namespace pageturn {
namespace {

TEST(Registry, BuildsEveryModelByItsName) {
  for (auto name : model_names()) {
    auto m = make_model(name, ModelOptions{});
    ASSERT_TRUE(m);
    EXPECT_EQ(m->name(), name);
  }
}

TEST(Factory, NamesAreTheEightOfDesign) {
  const auto names = model_names();
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names[0], "peel2d");
  EXPECT_EQ(names[7], "fem-shell");
  for (auto n : {"peel2d", "peel3d", "cylinder", "cone"}) EXPECT_TRUE(is_live_model(n));
  EXPECT_FALSE(is_live_model("fem-shell"));
}

TEST(Factory, UnknownNameFailsWithTheValidNames) {
  try {
    make_model("origami", ModelOptions{});
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("origami"), std::string::npos);
    EXPECT_NE(what.find("peel2d"), std::string::npos);
    EXPECT_NE(what.find("cone"), std::string::npos);
  }
  EXPECT_THROW(make_model("", ModelOptions{}), InvalidInput);
}

TEST(Factory, InvalidOptionsFailClearly) {
  ModelOptions o;
  o.grid = {1, 5};
  EXPECT_THROW(make_model("cone", o), InvalidInput);
  o = {};
  o.sheet.width = -1;
  EXPECT_THROW(make_model("peel3d", o), InvalidInput);
  o = {};
  o.paper = "papyrus";
  EXPECT_THROW(make_model("cylinder", o), InvalidInput);
}

TEST(Registry, EveryPhysicalModelRefusesTheSameBadSolverOptions) {
  // One validation (validate_physical_options) for the springs and the shell:
  // a bad value is refused by every physical model, ignored by the closed forms.
  const std::vector<std::function<void(ModelOptions&)>> bad{
      [](ModelOptions& o) { o.solver = "quick"; },
      [](ModelOptions& o) { o.time_step = -1; },
      [](ModelOptions& o) { o.time_step = std::nan(""); },
      [](ModelOptions& o) { o.tolerance = 1; },
      [](ModelOptions& o) { o.max_iterations = -1; },
      [](ModelOptions& o) { o.stiffness_scale = 0; },
      [](ModelOptions& o) { o.stiffness_scale = 1e4; },
      [](ModelOptions& o) { o.stiffness_scale = std::nan(""); },
  };
  for (const ModelInfo& m : model_registry()) {
    for (std::size_t k = 0; k < bad.size(); ++k) {
      ModelOptions o;
      o.grid = {6, 6};
      bad[k](o);
      if (m.physical())
        EXPECT_THROW(make_model(m.name, o), InvalidInput) << m.name << " bad option " << k;
      else
        EXPECT_NO_THROW(make_model(m.name, o)) << m.name << " bad option " << k;
    }
  }
}

}  // namespace
}  // namespace pageturn
