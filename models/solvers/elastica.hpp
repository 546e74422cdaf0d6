#pragma once
/// @file Reference solutions of the planar elastica: an inextensible strip clamped
/// horizontally at s = 0, loaded by its own weight and/or a vertical tip force.
/// These are the beam-theory references the physical models are validated
/// against (docs/architecture.md, "Targets": the heavy elastica and Sze, Liu &
/// Lo 2004).
///
/// With φ(s) the angle of the tangent below the horizontal, arc length s ∈ [0, L],
/// bending stiffness B (N·m, i.e. D times the strip's width), weight q per unit
/// length (N/m) and a downward tip force P (N), the moment about the section at s
/// is M(s) = ∫_s^L q (x(σ) − x(s)) dσ + P (x(L) − x(s)) and B φ' = M. Differentiating
/// once (x' = cos φ) and scaling s by L gives the boundary-value problem
///   φ'' = −(κ (1 − s) + α) cos φ,   φ(0) = 0 (clamped),   φ'(1) = 0 (free end),
///   κ = q L³ / B (heavy elastica),  α = P L² / B (tip load),
/// and the shape x' = cos φ, z' = −sin φ (z up, the strip sags to z < 0).
/// Solved by shooting on a = φ'(0) with classical RK4 on a fixed grid, the root of
/// φ'(1; a) = 0 bracketed in [0, κ/2 + α] and found by bisection then secant.
/// @note Small deflection: the tip sags q L⁴ / 8B (heavy) and P L³ / 3B (tip load).

#include <vector>

namespace pageturn::solvers {

/// Loads in dimensionless form (see the file comment).
struct ElasticaLoad {
  double kappa = 0;  ///< q L³ / B, distributed weight
  double alpha = 0;  ///< P L² / B, vertical tip force (fixed direction)
};

/// The deflected shape sampled at n + 1 equally spaced arc lengths s_k = k/n
/// (dimensionless: multiply by L). z ≤ 0 is the sag below the clamp.
struct ElasticaShape {
  std::vector<double> s, x, z, phi;
  double root_slope = 0;  ///< φ'(0), the dimensionless clamp moment
  /// Linear interpolation of (x, z) at arc length s ∈ [0, s.back()].
  double x_at(double s) const;
  double z_at(double s) const;
  /// Linear interpolation of the tangent's angle φ at arc length s.
  double phi_at(double s) const;
  double tip_x() const { return x.back(); }
  double tip_z() const { return z.back(); }
};

/// Solves the clamped elastica for @p load on @p steps RK4 steps (≥ 16).
/// @throws InvalidInput for negative or non-finite loads or too few steps.
ElasticaShape solve_elastica(const ElasticaLoad& load, int steps = 2000);

/// The heavy elastica: φ'' = −κ (1 − s) cos φ, κ = q L³ / B.
ElasticaShape heavy_elastica(double kappa, int steps = 2000);

/// The tip-loaded cantilever: φ'' = −α cos φ, α = P L² / B (Sze et al. 2004,
/// section 3.1, has L = 10, B = EI = 100 and P up to 4, i.e. α up to 4).
ElasticaShape tip_loaded_elastica(double alpha, int steps = 2000);

/// Dimensional convenience: a strip of length @p length (m) with bending
/// stiffness @p bending (N·m, D·width) and weight @p weight_per_length (N/m)
/// clamped horizontally at the origin. Returns the shape in metres (s, x, z scaled
/// by L; φ unchanged).
ElasticaShape heavy_cantilever(double length, double bending, double weight_per_length,
                               int steps = 2000);

}  // namespace pageturn::solvers
