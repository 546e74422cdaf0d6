// `pageturn solve` (README, "Command line"): the flags, their validation, and
// the JSON and OBJ it writes, run as the real binary.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/args.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"

namespace pageturn {
namespace {

namespace fs = std::filesystem;

struct SolveRun {
  int status = -1;
  std::string out;
};

/// Runs `pageturn <command> <args>` with stderr folded into the output.
SolveRun run(const std::string& command, const std::string& args) {
  const char* dir = std::getenv("PAGETURN_BINARY_DIR");
  const std::string bin = (fs::path(dir ? dir : PAGETURN_TEST_BINARY_DIR) / "pageturn").string();
  SolveRun r;
  FILE* p = popen((bin + " " + command + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(Cli, ModelsListsTheRegistryNamesByHowTheyAreServed) {
  for (const char* served : {"live", "cache"}) {
    const SolveRun r = run("models", std::string("--served ") + served);
    ASSERT_EQ(r.status, 0) << r.out;
    std::string want;
    for (const ModelInfo& m : model_registry())
      if (m.live() == (std::string(served) == "live")) want += std::string(m.name) + "\n";
    EXPECT_EQ(r.out, want);
  }
  EXPECT_EQ(run("models", "").out.size(), model_list("\n").size() + 1);
  EXPECT_EQ(run("models", "--served nowhere").status, 2);
}

TEST(Cli, StocksListsEveryPresetWithItsConstantsAndWhatPaperItIs) {
  const SolveRun names = run("stocks", "--names");
  ASSERT_EQ(names.status, 0) << names.out;
  std::string want;
  for (const PaperStock& s : paper_stocks()) want += s.name + "\n";
  EXPECT_EQ(names.out, want);
  const SolveRun table = run("stocks", "");
  ASSERT_EQ(table.status, 0) << table.out;
  for (const PaperStock& s : paper_stocks()) {
    EXPECT_NE(table.out.find(s.name), std::string::npos) << s.name;
    EXPECT_NE(table.out.find(std::string(s.note)), std::string::npos) << s.name;
  }
  EXPECT_EQ(run("stocks", "--all").status, 2);
}

/// Runs `pageturn solve <args>`.
SolveRun solve(const std::string& args) { return run("solve", args); }

TEST(Cli, HelpListsEveryModelOfTheRegistryWithHowItIsServed) {
  const SolveRun r = run("--help", "");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const ModelInfo& m : model_registry()) {
    const std::string row = "\n  " + std::string(m.name) + " ";
    const auto at = r.out.find(row);
    ASSERT_NE(at, std::string::npos) << m.name << " is not in the help:\n" << r.out;
    const std::string line = r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
    EXPECT_NE(line.find(m.live() ? " live " : " cache "), std::string::npos) << line;
    EXPECT_EQ(line.find("--physics-grid") != std::string::npos, m.physics_side > 0) << line;
  }
  EXPECT_NE(r.out.find("[--physics-grid NXxNY]"), std::string::npos);
}

TEST(Solve, JsonHasEveryFieldOfDesignAndTheModelsPose) {
  for (const std::string model : {"peel3d", "cylinder", "cone"}) {
    const SolveRun r = solve("--model " + model + " --grid 7x9 --pointer 0.05,0.03");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["model"], model);
    EXPECT_DOUBLE_EQ(j["page"]["width"].get<double>(), 0.15);
    EXPECT_DOUBLE_EQ(j["page"]["height"].get<double>(), 0.22);
    EXPECT_EQ(j["grid"], nlohmann::json::array({7, 9}));
    EXPECT_DOUBLE_EQ(j["paper"]["E"].get<double>(), 3.5e9);
    EXPECT_DOUBLE_EQ(j["paper"]["nu"].get<double>(), 0.33);
    EXPECT_DOUBLE_EQ(j["paper"]["thickness"].get<double>(), 1e-4);
    EXPECT_DOUBLE_EQ(j["paper"]["grammage"].get<double>(), 0.08);
    EXPECT_EQ(j["target"].size(), 3u);
    EXPECT_EQ(j["iterations"], 1);
    EXPECT_TRUE(j["seconds"].is_number());
    // The vertices are the model's own pose, to the last digit (round-trip JSON).
    ModelOptions o;
    o.grid = {7, 9};
    Pose pose;
    make_model(model, o)->pose({0.05, 0.03}, pose);
    ASSERT_EQ(j["vertices"].size(), pose.vertices.size());
    for (std::size_t k = 0; k < pose.vertices.size(); ++k) {
      EXPECT_EQ(j["vertices"][k][0].get<double>(), pose.vertices[k].x);
      EXPECT_EQ(j["vertices"][k][1].get<double>(), pose.vertices[k].y);
      EXPECT_EQ(j["vertices"][k][2].get<double>(), pose.vertices[k].z);
    }
  }
}

TEST(Solve, ACustomPaperOfAPresetsNumbersIsThatPresetsSheet) {
  // The same constants written out by field, in another order and with a
  // digit past the fourth, solve to the preset's pose to the last digit, and
  // the JSON names the custom stock by its canonical text.
  const std::string pose = " --model spring-basic --grid 5x7 --pointer 0.1,0.05";
  const SolveRun preset = solve("--paper office80" + pose);
  const SolveRun custom = solve("--paper E=3.5,thickness=100.00001,grammage=80" + pose);
  ASSERT_EQ(preset.status, 0) << preset.out;
  ASSERT_EQ(custom.status, 0) << custom.out;
  const auto a = nlohmann::json::parse(preset.out), b = nlohmann::json::parse(custom.out);
  EXPECT_EQ(b["paper"]["name"], "grammage=80,thickness=100,E=3.5,nu=0.33");
  EXPECT_DOUBLE_EQ(b["paper"]["thickness"].get<double>(), 1e-4);
  EXPECT_EQ(a["vertices"], b["vertices"]);
  // Another paper is another sheet: card sags less than newsprint.
  const SolveRun card = solve("--paper card250" + pose);
  const SolveRun news = solve("--paper newsprint45" + pose);
  ASSERT_EQ(card.status, 0) << card.out;
  ASSERT_EQ(news.status, 0) << news.out;
  EXPECT_NE(nlohmann::json::parse(card.out)["vertices"],
            nlohmann::json::parse(news.out)["vertices"]);
}

TEST(Solve, Peel2dWritesPolygonsWithTextureCoordinates) {
  const SolveRun r = solve("--model peel2d --pointer 0.02,0.05 --corner top");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("vertices"));
  ASSERT_EQ(j["polygons"].size(), 3u);
  EXPECT_EQ(j["polygons"][0]["side"], "front");
  EXPECT_EQ(j["polygons"][1]["side"], "back");
  EXPECT_EQ(j["polygons"][2]["side"], "beneath");
  for (const auto& p : j["polygons"]) EXPECT_EQ(p["points"].size(), p["uv"].size());
  EXPECT_EQ(j["corner"], "top");
  EXPECT_TRUE(j["crease"].is_object());
}

TEST(Solve, ObjHasTextureCoordinatesAndBothSides) {
  const fs::path out =
      fs::temp_directory_path() / ("pageturn-solve-" + std::to_string(::getpid()) + ".obj");
  const SolveRun r =
      solve("--model cylinder --grid 4x3 --pointer -0.04,0 --format obj --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(out);
  int v = 0, vt = 0, faces = 0;
  std::string line;
  while (std::getline(ss, line)) {
    v += line.rfind("v ", 0) == 0;
    vt += line.rfind("vt ", 0) == 0;
    faces += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(v, 12);
  EXPECT_EQ(vt, 12);
  EXPECT_EQ(faces, 2 * 2 * 3 * 2);  // two triangles a cell, 6 cells, two sides
}

TEST(Solve, PhysicsGridSolvesThereAndWritesTheOutputGrid) {
  // spring-dihedral solved on 9x13 and written on 17x25: the JSON says both
  // grids, and every other vertex is the 9x13 pose's own.
  const SolveRun r =
      solve("--model spring-dihedral --grid 17x25 --physics-grid 9x13 --pointer 0.1,0.02");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["grid"], nlohmann::json::array({17, 25}));
  EXPECT_EQ(j["physics_grid"], nlohmann::json::array({9, 13}));
  ASSERT_EQ(j["vertices"].size(), 17u * 25u);
  const SolveRun coarse = solve("--model spring-dihedral --grid 9x13 --pointer 0.1,0.02");
  ASSERT_EQ(coarse.status, 0) << coarse.out;
  const auto c = nlohmann::json::parse(coarse.out);
  EXPECT_FALSE(c.contains("physics_grid"));
  EXPECT_EQ(j["iterations"], c["iterations"]);
  for (int jj = 0; jj < 13; ++jj) {
    for (int i = 0; i < 9; ++i) {
      const auto& a = j["vertices"][(2 * jj) * 17 + 2 * i];
      const auto& b = c["vertices"][jj * 9 + i];
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(a[d].get<double>(), b[d].get<double>(), 1e-8);
    }
  }
}

TEST(Solve, ALargeGridIsSolvedOnTheDefaultPhysicsGridAndSaysSo) {
  // Without --physics-grid, 60x40 for a mass-spring model is solved on 26x26
  // (kSpringPhysicsSide) and the JSON says so; the grid asked for is written.
  const SolveRun r = solve("--model spring-bend --grid 60x40 --pointer 0.12,0.02");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["grid"], nlohmann::json::array({60, 40}));
  EXPECT_EQ(j["physics_grid"], nlohmann::json::array({26, 26}));
  EXPECT_EQ(j["vertices"].size(), 60u * 40u);
  // A geometric model has no physics grid.
  const SolveRun cone = solve("--model cone --grid 60x40 --pointer 0.12,0.02");
  ASSERT_EQ(cone.status, 0) << cone.out;
  EXPECT_FALSE(nlohmann::json::parse(cone.out).contains("physics_grid"));
}

TEST(Solve, BadFlagsExitWithStatus2AndNameTheFlag) {
  const std::pair<const char*, const char*> bad[] = {
      {"--pointer 0.1,0", "--model"},
      {"--model cone", "--pointer"},
      {"--model cone --pointer 0.1,0 --free", "exactly one"},
      {"--model cone --pointer nan,0", "--pointer"},
      {"--model cone --pointer 0.1", "--pointer"},
      {"--model cone --pointer 0.1,0 --grid 1x9", "grid"},
      {"--model cone --pointer 0.1,0 --grid 16x24x2", "--grid"},
      {"--model cone --pointer 0.1,0 --page 0x0.2", "width"},
      {"--model cone --pointer 0.1,0 --page 0.1xinf", "--page"},
      {"--model cone --pointer 0.1,0 --paper vellum", "vellum"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,thickness=1e-4,E=3.5",
       "thickness must be a number in [10, 2000] um"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,E=3.5", "thickness is missing"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,thickness=100,E=3.5e9", "E must"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,thickness=100,E=3,nu=0.5",
       "nu must"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,thickness=100,E=3,rho=1", "'rho'"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,thickness=20,E=3", "kg/m3"},
      {"--model spring-basic --pointer 0.1,0 --paper grammage=80,grammage=80,thickness=100,E=3",
       "twice"},
      {"--model origami --pointer 0.1,0", "origami"},
      {"--model cone --pointer 0.1,0 --format png", "--format"},
      {"--model cone --pointer 0.1,0 --corner left", "--corner"},
      {"--model cone --pointer 0.1,0 --spine glued", "--spine"},
      {"--model cone --pointer 0.1,0 --support air", "--support"},
      {"--model cone --pointer 0.1,0 --solver magic", "--solver"},
      {"--model cone --pointer 0.1,0 --dt -1", "--dt"},
      {"--model cone --pointer 0.1,0 --tol 0", "--tol"},
      {"--model spring-basic --pointer 0.1,0 --tol 1", "--tol"},
      {"--model spring-basic --pointer 0.1,0 --page 1e-12x1e-12", "width"},
      {"--model spring-basic --pointer 0.1,0 --page 5e-324x0.2", "0.01"},
      {"--model fem-shell --pointer 0.1,0 --page 0.15x0.009", "height"},
      {"--model cone --pointer 0.1,0 --colour red", "--colour"},
      {"--model cone --model peel2d --pointer 0.1,0", "twice"},
      {"--model cone --free --corner top", "--corner"},
      {"--model cone --pointer 0.1,0 --out /nonexistent/dir/x.json", "--out"},
      {"--model spring-dihedral --pointer 0.1,0 --physics-grid 1x9", "--physics-grid"},
      {"--model spring-dihedral --pointer 0.1,0 --physics-grid 9", "--physics-grid"},
      {"--model cone --pointer 0.1,0 --physics-grid 8x12", "mass-spring models only"},
      {"--model fem-shell --pointer 0.1,0 --physics-grid 8x12", "mass-spring models only"},
  };
  for (const auto& [args, mentions] : bad) {
    const SolveRun r = solve(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(mentions), std::string::npos) << args << "\n" << r.out;
  }
}

TEST(Solve, ProgressReportsASurveyIntegratorsStepsAndTheEndStillSaysWhy) {
  // A run cut by its budget: the first report comes after 1,024 steps, and the
  // budget's failure message still ends it (exit 3).
  const SolveRun r = solve(
      "--model spring-basic --grid 5x7 --solver survey --max-iterations 3000 --pointer 0.1,0.05 "
      "--progress --out /dev/null");
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("pageturn solve: step 1024 of 3000 (34%), residual "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("vertex weights, speed "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not at rest to tolerance"), std::string::npos) << r.out;
  // Without the flag, nothing but the failure.
  const SolveRun quiet = solve(
      "--model spring-basic --grid 5x7 --solver survey --max-iterations 3000 --pointer 0.1,0.05");
  EXPECT_EQ(quiet.out.find("pageturn solve: step"), std::string::npos) << quiet.out;
  EXPECT_EQ(solve("--model peel3d --pointer 0.1,0.05 --progress").status, 0);
}

TEST(Solve, HelpPrintsTheUsageAndExitsZero) {
  for (const char* args : {"--help", "--model cone -h"}) {
    const SolveRun r = solve(args);
    EXPECT_EQ(r.status, 0) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("usage: pageturn"), std::string::npos) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("--physics-grid"), std::string::npos) << r.out;
  }
}

TEST(Cli, ArgsAcceptBothFormsAndRefuseTheRest) {
  const cli::Args a({"--grid=10x12", "--page", "0.2x0.3", "--free"}, {"free"}, {"grid", "page"});
  EXPECT_EQ(*a.get("grid"), "10x12");
  EXPECT_EQ(*a.get("page"), "0.2x0.3");
  EXPECT_TRUE(a.has("free"));
  EXPECT_THROW(cli::Args({"--grid"}, {}, {"grid"}), InvalidInput);
  EXPECT_THROW(cli::Args({"grid"}, {}, {"grid"}), InvalidInput);
  EXPECT_THROW(cli::Args({"--free=1"}, {"free"}, {}), InvalidInput);
  EXPECT_EQ(cli::parse_grid("100x100").nx, 100);
  EXPECT_THROW(cli::parse_grid("300x10"), InvalidInput);
  EXPECT_THROW(cli::parse_grid("10x"), InvalidInput);
  EXPECT_THROW(cli::parse_int("--n", "12abc", 0, 100), InvalidInput);
  EXPECT_THROW(cli::parse_double("--x", "1e999"), InvalidInput);
  EXPECT_DOUBLE_EQ(cli::parse_pointer("-0.05,0.1").x, -0.05);
}

}  // namespace
}  // namespace pageturn
