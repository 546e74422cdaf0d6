#include "models/geometric/cone.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <type_traits>

namespace pageturn::geometric {

namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

// The vertex loop and the fit are compiled twice, for baseline x86-64 and for
// x86-64-v3 (AVX2, FMA), and the loader picks what the CPU runs (GCC's function
// multiversioning; their callees are forced inline so that they are compiled
// into each clone): about 1.5x faster a pose where AVX2 exists. Every process on one machine runs
// the same clone, so `pageturn solve` and the server agree to the last bit.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define PAGETURN_CONE_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PAGETURN_CONE_CLONES
#endif

// Polynomial kernels for the vertex loop: branch-free, no library calls, so that
// a grid row costs a few dozen flops per vertex. Coefficients are near-minimax
// (Chebyshev fits in 40-digit arithmetic, mpmath.chebyfit) of the functions
// named; each kernel is within 1e-17 of its function before rounding and a few
// ulps of it after.

/// atan z = z + z³ P(z²) for |z| ≤ tan(π/8).
constexpr double kAtan[] = {-3.333333333333333e-1, 1.9999999999995521e-1,  -1.4285714284666543e-1,
                            1.1111111015256362e-1, -9.0909045781239019e-2, 7.6921831908260866e-2,
                            -6.664511447381948e-2, 5.8581489128022099e-2,  -5.0854497379402599e-2,
                            3.9231658295587191e-2, -1.9176887119062259e-2};
/// sin x = x + x³ P(x²) for |x| ≤ π/2.
constexpr double kSin[] = {-1.6666666666666667e-1,  8.3333333333333159e-3,  -1.9841269841254974e-4,
                           2.7557319219163233e-6,   -2.5052107616996183e-8, 1.6058977312464088e-10,
                           -7.6439702967985721e-13, 2.7314447669863993e-15};
/// cos x = 1 − x²/2 + x⁴ P(x²) for |x| ≤ π/2.
constexpr double kCos[] = {4.1666666666666667e-2,  -1.388888888888888e-3,  2.4801587301579852e-5,
                           -2.7557319221569562e-7, 2.0876756602875464e-9,  -1.1470712272749466e-11,
                           4.7778779252458455e-14, -1.5218638369243575e-16};

template <std::size_t N>
[[gnu::always_inline]] inline double horner(const double (&c)[N], double s) {
  double p = c[N - 1];
  for (std::size_t k = N - 1; k-- > 0;) p = p * s + c[k];
  return p;
}

/// atan t for t ∈ [0, 1]: the half angle, tan(φ/2) = tan φ/(1 + √(1 + tan² φ)),
/// brings the argument into the kernel's range without a branch.
[[gnu::always_inline]] inline double atan_unit(double t) {
  const double z = t / (1.0 + std::sqrt(1.0 + t * t));
  const double s = z * z;
  return 2.0 * (z + z * s * horner(kAtan, s));
}

/// sin x and cos x for x ∈ [0, π/2].
[[gnu::always_inline]] inline void sincos_quarter(double x, double& sn, double& cs) {
  const double s = x * x;
  sn = x + x * s * horner(kSin, s);
  cs = 1.0 - 0.5 * s + (s * s) * horner(kCos, s);
}

/// The cone of (b, u) for a page of width w, ready to map points.
struct Wrap {
  bool flat = false;      // u = 0: no wrap
  bool cylinder = false;  // b = 0: apex at infinity
  double a = 0;           // apex depth below the page's foot
  double s = 1, c = 0;    // sin θ, cos θ
  double r_cyl = 0;       // cylinder radius, when cylinder

  Wrap(double w, double b, double u) {
    if (u < 1e-12) {
      flat = true;
      return;
    }
    if (b < 1e-9) {
      cylinder = true;
      r_cyl = w / (2.0 * u);
      return;
    }
    a = w / std::tan(b);
    s = std::min(1.0, b / (2.0 * u));
    c = std::sqrt(std::max(0.0, 1.0 - s * s));
  }

  /// Material point (x, y) on the cone, before any turn about the spine. Stable
  /// for a huge apex depth: −a + R is written as (x² + y² + 2ya)/(R + a) and
  /// 1 − cos β as 2 sin²(β/2).
  Vec3 operator()(double x, double y) const {
    if (flat) return {x, y, 0.0};
    if (cylinder) {
      const double h = 0.5 * x / r_cyl, sh = std::sin(h);
      return {2.0 * r_cyl * sh * std::cos(h), y, 2.0 * r_cyl * sh * sh};
    }
    const double dy = y + a;
    const double rr = std::sqrt(x * x + dy * dy);
    if (rr == 0.0) return {0.0, y, 0.0};
    const double half_beta = 0.5 * std::atan(x / dy) / s;  // x ≥ 0, dy > 0 here
    const double sh = std::sin(half_beta), ch = std::cos(half_beta);
    const double r = rr * s;
    const double vers = 2.0 * sh * sh;  // 1 − cos β
    return {2.0 * r * sh * ch, (x * x + y * y + 2.0 * y * a) / (rr + a) - r * s * vers,
            r * c * vers};
  }

  /// Row y of the grid, vertices i = 1 … nx−1 at x = i·dx, turned by (cr, sr) about
  /// the spine: the map of operator() with the per-row terms hoisted and with no
  /// library call. With R = |(x, y + a)| and t = tan(φ/2) = x/(R + y + a):
  ///   β/2 = φ/(2 sin θ) = atan(t)/sin θ,   −a + R = x t + y
  /// (R − (y + a) = x²/(R + y + a) = x t), both without cancellation.
  [[gnu::always_inline]] void row(double y, double dx, int nx, double cr, double sr,
                                  Vec3* out) const {
    if (flat) {
      for (int i = 1; i < nx; ++i) {
        const double x = dx * i;
        out[i - 1] = {x * cr, y, x * sr};
      }
      return;
    }
    if (cylinder) {
      // x' = 2r sin h cos h, z' = 2r sin² h, h = x/2r ∈ [0, π/2].
      const double k = 0.5 / r_cyl, d = 2.0 * r_cyl;
      for (int i = 1; i < nx; ++i) {
        double sh, ch;
        sincos_quarter(k * (dx * i), sh, ch);
        const double px = d * sh * ch, pz = d * sh * sh;
        out[i - 1] = {px * cr - pz * sr, y, px * sr + pz * cr};
      }
      return;
    }
    const double dy = y + a, dy2 = dy * dy, inv_s = 1.0 / s, ss = s * s, sc = s * c;
    // Two copies of the loop: in the first half of the turn there is no turn
    // about the spine (cr = 1, sr = 0) and the products by cr and sr are dropped.
    auto loop = [&](auto turned) {
      for (int i = 1; i < nx; ++i) {
        const double x = dx * i;
        const double rr = std::sqrt(x * x + dy2);
        const double t = x / (rr + dy);
        double sh, ch;
        sincos_quarter(atan_unit(t) * inv_s, sh, ch);
        const double vers = 2.0 * sh * sh;  // 1 − cos β
        const double px = 2.0 * (rr * s) * sh * ch, pz = rr * sc * vers;
        const double py = x * t + y - rr * ss * vers;
        if constexpr (decltype(turned)::value) {
          out[i - 1] = {px * cr - pz * sr, py, px * sr + pz * cr};
        } else {
          out[i - 1] = {px, py, pz};
        }
      }
    };
    if (cr == 1.0 && sr == 0.0) {
      loop(std::false_type{});
    } else {
      loop(std::true_type{});
    }
  }
};

Vec3 corner_of(double w, double b, double u) { return Wrap(w, b, u)(w, 0.0); }

/// The largest wrap allowed for apex angle b. Two limits: half a turn (u ≤ π/2),
/// and a smallest radius of curvature of W/2π -- the cone's sharpest curvature is
/// cos θ/(a sin θ) at the page's foot, so the apex may not come close to the page
/// while the wrap is tight (a conical point at the spine is no paper's shape, and
/// it could not be sampled isometrically by any grid). The cylinder (b = 0) has
/// W/(2u) ≥ W/π and is never limited by the second.
double u_top(double b) {
  const double tb = std::tan(std::min(b, kHalfPi - 1e-12)) / (2.0 * std::numbers::pi);
  const double s_min = tb / std::sqrt(1.0 + tb * tb);  // sin θ with tan θ = tan b / 2π
  return s_min > 0 ? std::min(kHalfPi, 0.5 * b / s_min) : kHalfPi;
}

/// (b, t) ∈ [0, π/2] × [0, 1] ↦ (b, u): t = 0 is flat, t = 1 the largest wrap.
double u_of(double b, double t) { return 0.5 * b + t * (u_top(b) - 0.5 * b); }

/// The corner (W, 0) on the cone of (b, u) in closed form, with its partial
/// derivatives. With y = 0 the apex depth a = W / tan b gives R = W / sin b and
/// φ_C = atan(W/a) = b, so β_C/2 = b/(2 sin θ) = u exactly, and Wrap's map becomes
///   x = W q S(2u),   y = W tan(b/2) − W b q V(2u),
/// q = b / sin b, S(z) = sin z / z, V(z) = (1 − cos z) / z², all smooth down to
/// the cylinder (b = 0) and the flat page (u = 0). The fit and the boundary
/// search evaluate only this (a few library calls, no finite differences).
struct CornerJet {
  Vec2 p;    ///< corner
  Vec2 d_b;  ///< ∂/∂b at fixed u
  Vec2 d_u;  ///< ∂/∂u at fixed b
};

/// @p sb, @p cb: sin b and cos b.
[[gnu::always_inline]] inline CornerJet corner_jet(double w, double b, double sb, double cb,
                                                   double u) {
  // q(b) = b / sin b and q'(b), by series where the quotient cancels.
  double q, dq;
  if (b < 1e-3) {
    const double b2 = b * b;
    q = 1.0 + b2 / 6.0 + 7.0 * b2 * b2 / 360.0;
    dq = b / 3.0 + 7.0 * b * b2 / 90.0;
  } else {
    q = b / sb;
    dq = (sb - b * cb) / (sb * sb);
  }
  // S, V at z = 2u and their derivatives in z.
  const double z = 2.0 * u;
  double S, dS, V, dV;
  if (z < 1e-3) {
    const double z2 = z * z;
    S = 1.0 - z2 / 6.0 + z2 * z2 / 120.0;
    dS = -z / 3.0 + z * z2 / 30.0;
    V = 0.5 - z2 / 24.0 + z2 * z2 / 720.0;
    dV = -z / 12.0 + z * z2 / 180.0;
  } else {
    double sz, cz, vers;  // z = 2u ∈ [0, π]: the quarter kernel at u, doubled
    {
      double su, cu;
      sincos_quarter(u, su, cu);
      sz = 2.0 * su * cu;
      cz = 1.0 - 2.0 * su * su;
      vers = 2.0 * su * su;  // 1 − cos z without cancellation
    }
    const double z2 = z * z;
    S = sz / z;
    dS = (z * cz - sz) / z2;
    V = vers / z2;
    dV = (z * sz - 2.0 * vers) / (z2 * z);
  }
  const double th = sb / (1.0 + cb);  // tan(b/2)
  CornerJet j;
  j.p = {w * q * S, w * th - w * b * q * V};
  j.d_b = {w * dq * S, 0.5 * w * (1.0 + th * th) - w * (q + b * dq) * V};
  j.d_u = {2.0 * w * q * dS, -2.0 * w * b * q * dV};
  return j;
}

/// u_top and its derivative in b (0 where the half-turn limit holds), from
/// sin b and cos b.
[[gnu::always_inline]] inline void u_top_jet(double b, double sb, double cb, double& top,
                                             double& d_top) {
  const double tan_b = sb / std::max(cb, 1e-12);      // as u_top(): b at most π/2 − 1e-12
  const double m = tan_b / (2.0 * std::numbers::pi);  // tan θ_min
  if (!(m > 0)) {
    top = kHalfPi;
    d_top = 0;
    return;
  }
  const double root = std::sqrt(1.0 + m * m);
  const double h = root / m;  // 1 / sin θ_min
  const double g = 0.5 * b * h;
  if (g >= kHalfPi) {
    top = kHalfPi;
    d_top = 0;
    return;
  }
  const double dm = (1.0 + tan_b * tan_b) / (2.0 * std::numbers::pi);
  const double dh = -1.0 / (m * m * root);
  top = g;
  d_top = 0.5 * h + 0.5 * b * dh * dm;
}

using BtJet = cone_detail::CornerJacobian;

[[gnu::always_inline]] inline BtJet corner_bt(double w, double b, double t) {
  double sb, cb, top, d_top;
  sincos_quarter(std::clamp(b, 0.0, kHalfPi), sb, cb);
  u_top_jet(b, sb, cb, top, d_top);
  const double u = 0.5 * b + t * (top - 0.5 * b);
  const CornerJet j = corner_jet(w, b, sb, cb, u);
  const double du_db = 0.5 + t * (d_top - 0.5), du_dt = top - 0.5 * b;
  return {j.p, j.d_b + du_db * j.d_u, du_dt * j.d_u};
}

Vec2 corner_xy(double w, double b, double t) { return corner_bt(w, b, t).p; }

/// The squared distance, in W², at which fit() has put the corner on the pointer.
constexpr double kReached = 1e-26;

/// Levenberg–Marquardt on |corner(b, t) − want|² within the parameter box, from
/// (b, t); returns the squared distance reached.
PAGETURN_CONE_CLONES
double fit(double w, Vec2 want, double& b, double& t) {
  auto clampbt = [](double& bb, double& tt) {
    bb = std::clamp(bb, 0.0, kHalfPi);
    tt = std::clamp(tt, 0.0, 1.0);
  };
  clampbt(b, t);
  Vec2 r = corner_xy(w, b, t) - want;
  double cost = dot(r, r), lambda = 1e-8;
  const double tol = kReached * w * w;
  int stalled = 0;  // iterations in a row that gained almost nothing
  for (int it = 0; it < 80 && cost > tol && stalled < 2; ++it) {
    const double before = cost;
    const BtJet jet = corner_bt(w, b, t);
    const Vec2 jb = jet.d_b, jt = jet.d_t;
    const double a11 = dot(jb, jb), a12 = dot(jb, jt), a22 = dot(jt, jt);
    const double g1 = dot(jb, r), g2 = dot(jt, r);
    bool improved = false;
    for (int k = 0; k < 16 && !improved; ++k) {
      const double d11 = a11 * (1 + lambda) + 1e-30, d22 = a22 * (1 + lambda) + 1e-30;
      const double det = d11 * d22 - a12 * a12;
      if (!(det > 0)) {
        lambda = lambda * 10 + 1e-12;
        continue;
      }
      double nb = b - (d22 * g1 - a12 * g2) / det;
      double nt = t - (d11 * g2 - a12 * g1) / det;
      clampbt(nb, nt);
      const Vec2 nr = corner_xy(w, nb, nt) - want;
      const double ncost = dot(nr, nr);
      if (ncost < cost) {
        b = nb;
        t = nt;
        r = nr;
        cost = ncost;
        lambda = std::max(lambda * 0.1, 1e-15);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
    // Towards a reachable corner the cost falls to 0 superlinearly; towards an
    // unreachable one it levels off at the squared miss, where the boundary
    // search decides: stop once it has levelled off.
    stalled = before - cost < 1e-4 * before ? stalled + 1 : 0;
  }
  return cost;
}

/// Nearest point to @p want on the reachable region's outer boundary, the image
/// of t = 1 (largest wrap) over b ∈ [0, π/2]: a scan, then golden-section.
PAGETURN_CONE_CLONES
double nearest_on_boundary(double w, Vec2 want, double& b_best) {
  constexpr int kScan = 48;
  auto dist2 = [&](double b) {
    const Vec2 d = corner_xy(w, b, 1.0) - want;
    return dot(d, d);
  };
  int best = 0;
  double best_d = INFINITY;
  for (int k = 0; k <= kScan; ++k) {
    const double d = dist2(kHalfPi * k / kScan);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  double lo = kHalfPi * std::max(0, best - 1) / kScan,
         hi = kHalfPi * std::min(kScan, best + 1) / kScan;
  // The minimum is where the derivative of the distance changes sign: bisect on
  // it (precise to ε, where bisecting on the flat distance itself stops at √ε).
  auto slope = [&](double b) {
    const BtJet jet = corner_bt(w, b, 1.0);
    return dot(jet.p - want, jet.d_b);
  };
  const double s_lo = slope(lo), s_hi = slope(hi);
  if (s_lo >= 0 && best > 0) {
    hi = lo;  // minimum at the bracket's low end
  } else if (s_hi <= 0 && best < kScan) {
    lo = hi;
  } else if (s_lo < 0 && s_hi > 0) {
    // Illinois (regula falsi that halves the stale end's weight): superlinear,
    // and it keeps the bracket.
    double flo = s_lo, fhi = s_hi;
    int side = 0;
    for (int it = 0; it < 40 && hi - lo > 1e-15; ++it) {
      const double m = (lo * fhi - hi * flo) / (fhi - flo);
      const double fm = slope(m);
      if (fm == 0) {
        lo = hi = m;
        break;
      }
      if (fm < 0) {
        lo = m;
        flo = fm;
        if (side == -1) fhi *= 0.5;
        side = -1;
      } else {
        hi = m;
        fhi = fm;
        if (side == 1) flo *= 0.5;
        side = 1;
      }
      if (std::abs(fm) < 1e-300) break;
    }
  } else {
    lo = hi = kHalfPi * best / kScan;  // an end of the curve
  }
  b_best = 0.5 * (lo + hi);
  return dist2(b_best);
}

}  // namespace

namespace cone_detail {
CornerJacobian corner_and_jacobian(double w, double b, double t) { return corner_bt(w, b, t); }
Vec2 corner_by_wrap(double w, double b, double t) {
  const Vec3 c = corner_of(w, b, u_of(b, t));
  return {c.x, c.y};
}
}  // namespace cone_detail

namespace {

/// Every vertex of the grid on the wrap, the spine column exactly on the Y axis.
PAGETURN_CONE_CLONES
void wrap_grid(const Wrap& wrap, double dx, double dy, int nx, int ny, double cr, double sr,
               Vec3* v) {
  for (int j = 0; j < ny; ++j) {
    const double y = dy * j;
    v->x = 0.0;  // the spine column stays on the Y axis, exactly
    v->y = y;
    v->z = 0.0;
    ++v;
    wrap.row(y, dx, nx, cr, sr, v);
    v += nx - 1;
  }
}

/// (b, t) of the cone whose corner is nearest @p want (see Cone::shape_for).
PAGETURN_CONE_CLONES
void solve_shape(double w, Vec2 want, double& b_out, double& t_out) {
  // Exact solve from the cylinder through the pointer's x (b = 0,
  // sin 2u / 2u = |x|/W). When that misses, from the nearest point of the
  // reachable region's boundary too; a pointer the cone cannot reach gets that
  // boundary point, its nearest reachable corner.
  double b = 0.0, t = 0.5 * wrap_angle(w, want.x) / kHalfPi;
  const double cost = fit(w, want, b, t);
  if (cost > kReached * w * w) {
    double bb = 0;
    const double boundary = nearest_on_boundary(w, want, bb);
    double b1 = bb, t1 = 1.0;
    const double c1 = fit(w, want, b1, t1);
    const bool second = c1 < cost;
    if (second) {
      b = b1;
      t = t1;
    }
    if ((second ? c1 : cost) > boundary) {
      b = bb;
      t = 1.0;
    }
  }
  b_out = b;
  t_out = t;
}

}  // namespace

Cone::Shape Cone::shape_for(Vec2 planar) const {
  const double w = sheet().width;
  const Vec2 want{std::abs(planar.x), std::max(planar.y, 0.0)};
  Shape sh;
  double b = 0, t = 0;
  solve_shape(w, want, b, t);
  sh.b = b;
  sh.u = u_of(b, t);
  if (planar.x < 0) {
    const Vec3 c = corner_of(w, sh.b, sh.u);
    sh.rotation = std::numbers::pi - 2.0 * std::atan2(c.z, c.x);
  }
  return sh;
}

void Cone::pose_bottom(const Target& target, Pose& out) {
  const Sheet& s = sheet();
  const Grid& gr = grid();
  out.kind = PoseKind::grid;
  out.polygons.clear();
  out.vertices.resize(static_cast<std::size_t>(gr.vertex_count()));

  const Shape shape = shape_for(target.planar);
  const Wrap wrap(s.width, shape.b, shape.u);
  const double cr = std::cos(shape.rotation), sr = std::sin(shape.rotation);
  const double dx = s.width / (gr.nx - 1), dy = s.height / (gr.ny - 1);
  wrap_grid(wrap, dx, dy, gr.nx, gr.ny, cr, sr, out.vertices.data());
  // Where the corner went: on the pointer where the cone can reach it.
  const Vec3 corner = out.vertices[static_cast<std::size_t>(gr.nx - 1)];
  out.target.position = corner;
  out.target.planar = {corner.x, corner.y};
}

}  // namespace pageturn::geometric
