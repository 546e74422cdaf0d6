#include "models/core/resample.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace pageturn {

namespace {

/// Taps of the Catmull–Rom spline through nodes 0 … n−1 (unit spacing) at each
/// of the m output coordinates s_k = k (n−1)/(m−1). For s in segment [i, i+1],
/// t = s − i, the weights of nodes i−1, i, i+1, i+2 are
///   (−t + 2t² − t³)/2, (2 − 5t² + 3t³)/2, (t + 4t² − 3t³)/2, (−t² + t³)/2
/// (the cubic Hermite segment with tangents (P_{i+1} − P_{i−1})/2 and
/// (P_{i+2} − P_i)/2). A node outside the line is the ghost 3P₀ − 3P₁ + P₂ (or
/// 3P_{n−1} − 3P_{n−2} + P_{n−3}; the quadratic through the three nodes at the
/// end, extrapolated one spacing), folded into the weights of the nodes it is
/// made of; on a line of two nodes 2P₀ − P₁, i.e. linear interpolation.
/// With @p linear: the weights of nodes i, i+1 are 1 − t and t instead (the
/// polyline through the nodes, which never overshoots them).
std::vector<GridResampler::Taps> line_taps(int n, int m, bool linear) {
  assert(n >= 2 && m >= 2);
  std::vector<GridResampler::Taps> taps(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    // The exact rational position, so that output coordinates that fall on a
    // node get that node with weight 1 (t = 0) and no rounding.
    const long num = static_cast<long>(k) * (n - 1);
    int i = static_cast<int>(num / (m - 1));
    double t = static_cast<double>(num % (m - 1)) / (m - 1);
    if (i == n - 1) {  // the last node: the end of the last segment
      i = n - 2;
      t = 1.0;
    }
    const double t2 = t * t, t3 = t2 * t;
    const double w[4] = {linear ? 0.0 : 0.5 * (-t + 2 * t2 - t3),
                         linear ? 1 - t : 0.5 * (2 - 5 * t2 + 3 * t3),
                         linear ? t : 0.5 * (t + 4 * t2 - 3 * t3), linear ? 0.0 : 0.5 * (-t2 + t3)};
    GridResampler::Taps& tp = taps[static_cast<std::size_t>(k)];
    for (int a = 0; a < 4; ++a) {
      tp.node[a] = 0;
      tp.weight[a] = 0;
    }
    // Accumulate into at most four distinct nodes (i−1 … i+2 clipped to the
    // line: a ghost folds onto nodes that are among them).
    int used = 0;
    auto add = [&](int node, double weight) {
      for (int a = 0; a < used; ++a) {
        if (tp.node[a] == node) {
          tp.weight[a] += weight;
          return;
        }
      }
      assert(used < 4);
      tp.node[used] = node;
      tp.weight[used] = weight;
      ++used;
    };
    for (int a = 0; a < 4; ++a) {
      const int node = i - 1 + a;
      if (w[a] == 0) continue;
      if (node < 0 && n == 2) {
        add(0, 2 * w[a]);
        add(1, -w[a]);
      } else if (node < 0) {
        add(0, 3 * w[a]);
        add(1, -3 * w[a]);
        add(2, w[a]);
      } else if (node > n - 1 && n == 2) {
        add(1, 2 * w[a]);
        add(0, -w[a]);
      } else if (node > n - 1) {
        add(n - 1, 3 * w[a]);
        add(n - 2, -3 * w[a]);
        add(n - 3, w[a]);
      } else {
        add(node, w[a]);
      }
    }
  }
  return taps;
}

}  // namespace

GridResampler::GridResampler(Grid from, Grid to, bool stack, Interpolation interpolation)
    : from_(from),
      to_(to),
      stack_(stack),
      x_(line_taps(from.nx, to.nx, interpolation == Interpolation::linear)),
      y_(line_taps(from.ny, to.ny, interpolation == Interpolation::linear)) {}

void GridResampler::resample(const std::vector<Vec3>& in, std::vector<Vec3>& out) {
  assert(static_cast<int>(in.size()) == from_.vertex_count());
  const auto fnx = static_cast<std::size_t>(from_.nx), tnx = static_cast<std::size_t>(to_.nx);
  rows_.resize(static_cast<std::size_t>(from_.ny) * tnx);
  for (std::size_t j = 0; j < static_cast<std::size_t>(from_.ny); ++j) {
    const Vec3* row = in.data() + j * fnx;
    Vec3* dst = rows_.data() + j * tnx;
    for (std::size_t i = 0; i < tnx; ++i) {
      const Taps& t = x_[i];
      Vec3 p{0, 0, 0};
      for (int a = 0; a < 4; ++a) p = p + t.weight[a] * row[t.node[a]];
      dst[i] = p;
    }
  }
  out.resize(static_cast<std::size_t>(to_.vertex_count()));
  for (std::size_t j = 0; j < static_cast<std::size_t>(to_.ny); ++j) {
    const Taps& t = y_[j];
    Vec3* dst = out.data() + j * tnx;
    const Vec3* r[4];
    for (int b = 0; b < 4; ++b) r[b] = rows_.data() + static_cast<std::size_t>(t.node[b]) * tnx;
    for (std::size_t i = 0; i < tnx; ++i) {
      dst[i] = t.weight[0] * r[0][i] + t.weight[1] * r[1][i] + t.weight[2] * r[2][i] +
               t.weight[3] * r[3][i];
      if (stack_) dst[i].z = std::max(dst[i].z, 0.0);
    }
  }
}

ResampledModel::ResampledModel(const ModelOptions& options, std::unique_ptr<PageModel> inner)
    : PageModel(options),
      inner_(std::move(inner)),
      resampler_(inner_->grid(), options.grid, options.support == Support::stack) {}

std::string ResampledModel::solver() const {
  return inner_->solver() + "@" + to_string(inner_->grid());
}

void ResampledModel::resample_into(Pose& out) {
  resampler_.resample(inner_pose_.vertices, out.vertices);
  out.kind = PoseKind::grid;
  out.grid = grid();
  out.iterations = inner_pose_.iterations;
  out.rows_identical = false;
}

void ResampledModel::pose_bottom(const Target& target, Pose& out) {
  // The inner model's pose in the bottom-corner frame, as PageModel::pose would
  // prepare it; pose() fills progress and mirrors the resampled one.
  inner_pose_.grid = inner_->grid();
  inner_pose_.target = target;
  inner_pose_.iterations = 1;
  inner_pose_.rows_identical = false;
  inner_pose_.crease.present = false;
  inner_->pose_in_bottom_frame(target, inner_pose_);
  verify(inner_pose_, inner_->grid(), true);  // the physics sheet; pose() checks the resampled one
  resample_into(out);
  out.crease = inner_pose_.crease;
}

void ResampledModel::pose_free(Pose& out) {
  inner_->pose_free(inner_pose_);
  verify(inner_pose_, inner_->grid(), false);
  resample_into(out);
  verify(out, grid(), false);
  out.target = inner_pose_.target;
  out.crease = inner_pose_.crease;
  out.progress = inner_pose_.progress;
}

void ResampledModel::reject_pose() { inner_->reject_pose(); }

void ResampledModel::set_progress(std::function<void(const Progress&)> report, double seconds) {
  inner_->set_progress(std::move(report), seconds);
}

double ResampledModel::resolved_spacing() const {
  const Grid& g = inner_->grid();
  return std::max(sheet().width / (g.nx - 1), sheet().height / (g.ny - 1));
}

Target ResampledModel::make_target(const Pointer& pointer) const {
  return reachable_target_for(sheet(), pointer);
}

}  // namespace pageturn
