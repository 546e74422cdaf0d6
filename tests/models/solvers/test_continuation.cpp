// solvers::Continuation (models/solvers/continuation.hpp): steps grow after a
// converged one up to the cap, halve after a failed one, and the ends.
#include "models/solvers/continuation.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace pageturn::solvers {
namespace {

TEST(Continuation, GrowsAfterSuccessUpToTheCapAndEndsExactlyAtOne) {
  std::vector<std::pair<double, double>> steps;
  const Continuation c{0.1, 0.4, 2, 1e-3};
  const auto end = c.run([&](double from, double to) {
    steps.emplace_back(from, to);
    return StepOutcome::converged;
  });
  EXPECT_EQ(end, ContinuationEnd::reached);
  ASSERT_EQ(steps.size(), 4u);  // 0.1, 0.2, 0.4 (capped), then the rest
  EXPECT_DOUBLE_EQ(steps[0].second, 0.1);
  EXPECT_DOUBLE_EQ(steps[1].second, 0.3);
  EXPECT_DOUBLE_EQ(steps[2].second, 0.7);
  EXPECT_EQ(steps[3].second, 1.0);
  for (std::size_t k = 1; k < steps.size(); ++k) EXPECT_EQ(steps[k].first, steps[k - 1].second);
}

TEST(Continuation, HalvesAfterAFailureRetriesFromTheSameLambdaAndStallsBelowTheMinimum) {
  std::vector<std::pair<double, double>> steps;
  const Continuation c{0.5, 1, 2, 0.1};
  // Anything past λ = 0.3 fails: 0.5 fails, 0.25 converges, then 0.75, 0.5 and
  // 0.375 fail and the next step (0.0625) is below the minimum.
  const auto end = c.run([&](double from, double to) {
    steps.emplace_back(from, to);
    return to <= 0.3 ? StepOutcome::converged : StepOutcome::failed;
  });
  EXPECT_EQ(end, ContinuationEnd::stalled);
  ASSERT_EQ(steps.size(), 5u);
  EXPECT_DOUBLE_EQ(steps[0].second, 0.5);
  EXPECT_DOUBLE_EQ(steps[1].second, 0.25);
  EXPECT_DOUBLE_EQ(steps[2].first, 0.25);
  for (const auto& s : steps) EXPECT_LE(s.first, 0.25);
}

TEST(Continuation, AStepThatSaysStopEndsIt) {
  int calls = 0;
  const Continuation c{0.25, 1, 2, 1e-3};
  const auto end = c.run(
      [&](double, double) { return ++calls == 2 ? StepOutcome::stop : StepOutcome::converged; });
  EXPECT_EQ(end, ContinuationEnd::stopped);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace pageturn::solvers
