#pragma once
/// @file The adaptive continuation both physical families use: a parameter λ
/// taken from 0 to 1 in steps that grow after a step that converged and halve
/// after one that did not, so that every solve starts next to its answer.

#include <algorithm>
#include <functional>

namespace pageturn::solvers {

/// What one continuation step reports.
enum class StepOutcome : unsigned char {
  converged,  ///< the state is at λ = to
  failed,     ///< the caller has put the state back at λ = from
  stop,       ///< out of budget: the continuation ends here
};
/// How a continuation ended.
enum class ContinuationEnd : unsigned char {
  reached,  ///< λ = 1
  stalled,  ///< the step fell below min_step: a limit point nearby
  stopped,  ///< a step said stop
};

struct Continuation {
  double first_step = 1;   ///< the first step of λ
  double max_step = 1;     ///< steps never grow past this
  double grow = 2;         ///< a converged step multiplies the next by this
  double min_step = 1e-3;  ///< a step halved below this ends the continuation

  /// Runs λ from 0 to 1. @p step(from, to) solves at λ = to from the state at
  /// λ = from, and on failure restores the state at from.
  ContinuationEnd run(const std::function<StepOutcome(double from, double to)>& step) const {
    double lam = 0, h = first_step;
    while (lam < 1.0) {
      const double next = std::min(1.0, lam + h);
      switch (step(lam, next)) {
        case StepOutcome::converged:
          lam = next;
          h = std::min(max_step, h * grow);
          break;
        case StepOutcome::stop: return ContinuationEnd::stopped;
        case StepOutcome::failed:
          h *= 0.5;
          if (h < min_step) return ContinuationEnd::stalled;
          break;
      }
    }
    return ContinuationEnd::reached;
  }
};

}  // namespace pageturn::solvers
