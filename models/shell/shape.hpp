#pragma once
/// @file The 8-node serendipity element of the survey (Section 5.1–5.2, eq. 22 and
/// the Appendix's derivative table) and the Gauss rules used to integrate over it.

#include <array>
#include <span>

namespace pageturn::shell {

/// Number of reference points (nodes) of one element.
inline constexpr int kNodes = 8;

/// Local coordinates (ξ_i, η_i) of the nodes, survey Table "local coordinates of
/// the eight reference points": corners 1–4 counter-clockwise from (−1, −1), then
/// the mid-sides 5 (bottom), 6 (right), 7 (top), 8 (left). Index 0 here is node 1.
inline constexpr std::array<std::array<double, 2>, kNodes> kNodeXiEta{
    {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0, -1}, {1, 0}, {0, 1}, {-1, 0}}};

/// Values and local derivatives of the eight shape functions at one point.
struct ShapeValues {
  std::array<double, kNodes> w{};     ///< w_i(ξ, η)
  std::array<double, kNodes> dxi{};   ///< ∂w_i/∂ξ
  std::array<double, kNodes> deta{};  ///< ∂w_i/∂η
};

/// Eq. (22):
///   w_i = ¼(1 + ξξ_i)(1 + ηη_i)(−1 + ξξ_i + ηη_i)   i = 1..4 (corners)
///   w_i = ½(1 − ξ²)(1 + ηη_i)                       i = 5, 7
///   w_i = ½(1 + ξξ_i)(1 − η²)                       i = 6, 8
/// with the derivatives of the Appendix's table (written here in the compact
/// ξ_i, η_i form, which reproduces every row of that table).
/// @note They sum to one and their derivatives sum to zero everywhere; tested.
ShapeValues shape(double xi, double eta);

/// A 2-D Gauss rule on [−1, 1]²: points and weights.
struct QuadraturePoint {
  double xi, eta, weight;
};

/// The n × n Gauss–Legendre product rule, n ∈ {1, 2, 3}. The survey integrates
/// with 3 points (Appendix 8.3); the stiffness here uses 2 × 2 (reduced, see
/// element.hpp), the mass and loads 3 × 3.
std::span<const QuadraturePoint> gauss_rule(int n);

}  // namespace pageturn::shell
