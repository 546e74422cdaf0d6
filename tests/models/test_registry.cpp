#include "models/registry.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pageturn
