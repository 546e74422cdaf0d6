#include "cache/format.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>

namespace pageturn::cache {

namespace {

constexpr double kPi = std::numbers::pi;

// ---- little-endian bytes ---------------------------------------------------

void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_f32(std::vector<std::uint8_t>& out, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  put_u32(out, u);
}
void put_f64(std::vector<std::uint8_t>& out, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  put_u64(out, u);
}
void pad_to_8(std::vector<std::uint8_t>& out) {
  while (out.size() % 8 != 0) out.push_back(0);
}

std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
float get_f32(const std::uint8_t* p) {
  const std::uint32_t u = get_u32(p);
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}
double get_f64(const std::uint8_t* p) {
  const std::uint64_t u = get_u64(p);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}

[[noreturn]] void refuse(Damage d, const std::string& message) { throw CacheFileError(d, message); }

std::size_t align8(std::size_t n) { return (n + 7) / 8 * 8; }

std::string_view spine_name(Spine s) { return s == Spine::hinged ? "hinged" : "clamped"; }
std::string_view support_name(Support s) { return s == Support::stack ? "stack" : "none"; }

bool printable(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c > 0x20 && c < 0x7f; });
}

void check_string(std::string_view what, std::string_view s) {
  if (s.empty() || s.size() > kMaxKeyString || !printable(s))
    fail_input("cache key: " + std::string(what) + " must be 1.." + std::to_string(kMaxKeyString) +
               " printable characters without spaces");
}

/// y_lo and y_hi of the lattice's band at angle φ (see lens_point()).
void lens_bounds(const Sheet& sheet, const Lattice& l, double phi, double& lo, double& hi) {
  const double w = sheet.width, h = sheet.height;
  const double s = std::sin(phi);
  hi = l.above * w * std::max(s, 0.0);
  lo = l.below * (h - std::sqrt(h * h + w * w * s * s));
}

}  // namespace

// ---- lattice ----------------------------------------------------------------

void validate(const Lattice& l) {
  if (l.along < kMinLatticeAlong || l.along > kMaxLatticeAlong || l.across < kMinLatticeAcross ||
      l.across > kMaxLatticeAcross || !(l.below > 0 && l.below <= 1) ||
      !(l.above > 0 && l.above <= 1))
    fail_input("lattice must be AxB with " + std::to_string(kMinLatticeAlong) +
               " <= A <= " + std::to_string(kMaxLatticeAlong) + " and " +
               std::to_string(kMinLatticeAcross) + " <= B <= " + std::to_string(kMaxLatticeAcross) +
               " and its band's fractions in (0, 1], got " + std::to_string(l.along) + "x" +
               std::to_string(l.across) + " band " + format_number(l.below) + "," +
               format_number(l.above));
}

int edge_line(const Lattice& l) {
  return std::clamp(static_cast<int>(std::lround(0.25 * (l.across - 1))), 1, l.across - 2);
}

Vec2 lens_point(const Sheet& sheet, const Lattice& l, double phi, double v) {
  double lo, hi;
  lens_bounds(sheet, l, phi, lo, hi);
  const double v0 = static_cast<double>(edge_line(l)) / (l.across - 1);
  const double y = v <= v0 ? lo * (1.0 - v / v0) : hi * (v - v0) / (1.0 - v0);
  return {sheet.width * std::cos(phi), y};
}

Vec2 lattice_point(const Sheet& sheet, const Lattice& l, int a, int b) {
  // The end points are set exactly so that φ = 0 is the corner at rest.
  const double phi = a == l.along - 1 ? kPi : kPi * a / (l.along - 1);
  const double v = static_cast<double>(b) / (l.across - 1);
  Vec2 p = lens_point(sheet, l, phi, v);
  if (b == edge_line(l)) p.y = 0.0;
  if (a == 0) p = {sheet.width, 0.0};
  if (a == l.along - 1) p = {-sheet.width, 0.0};
  return p;
}

Vec2 lattice_coords(const Sheet& sheet, const Lattice& l, Vec2 p) {
  const double phi = std::acos(std::clamp(p.x / sheet.width, -1.0, 1.0));
  double lo, hi;
  lens_bounds(sheet, l, phi, lo, hi);
  const double v0 = static_cast<double>(edge_line(l)) / (l.across - 1);
  double v = v0;
  if (p.y < 0 && lo < -1e-15) v = v0 * (1.0 - std::min(p.y / lo, 1.0));
  if (p.y > 0 && hi > 1e-15) v = v0 + (1.0 - v0) * std::min(p.y / hi, 1.0);
  return {phi / kPi * (l.along - 1), v * (l.across - 1)};
}

// ---- key ----------------------------------------------------------------------

CacheKey make_key(std::string_view model, const ModelOptions& options, const Lattice& lattice,
                  std::string_view solver, double tolerance, std::string_view version) {
  validate(options.sheet);
  validate(options.grid);
  validate(lattice);
  const PaperStock& stock = paper_stock(options.paper);
  check_string("model", model);
  check_string("solver", solver);
  check_string("version", version);
  if (!std::isfinite(tolerance) || tolerance < 0) fail_input("cache key: tolerance must be >= 0");
  CacheKey k;
  k.model = std::string(model);
  k.sheet = options.sheet;
  k.grid = options.grid;
  k.paper = std::string(stock.name);
  k.grammage = stock.grammage;
  k.thickness = stock.thickness;
  k.youngs_modulus = stock.youngs_modulus;
  k.poisson_ratio = stock.poisson_ratio;
  k.shear_correction = stock.shear_correction;
  k.spine = options.spine;
  k.support = options.support;
  k.lattice = lattice;
  check_string("solver option", options.solver);
  for (double c : {options.tolerance, options.time_step, options.stiffness_scale})
    if (!std::isfinite(c) || c < 0) fail_input("cache key: solver options must be finite and >= 0");
  if (options.max_iterations < 0) fail_input("cache key: max_iterations must be >= 0");
  k.solver_option = options.solver;
  k.tolerance_option = options.tolerance;
  k.time_step = options.time_step;
  k.stiffness_scale = options.stiffness_scale;
  k.max_iterations = options.max_iterations;
  k.solver = std::string(solver);
  k.tolerance = tolerance;
  k.version = std::string(version);
  return k;
}

ModelOptions model_options(const CacheKey& key) {
  ModelOptions o;
  o.sheet = key.sheet;
  o.grid = key.grid;
  o.paper = key.paper;
  o.spine = key.spine;
  o.support = key.support;
  o.solver = key.solver_option;
  o.tolerance = key.tolerance_option;
  o.time_step = key.time_step;
  o.stiffness_scale = key.stiffness_scale;
  o.max_iterations = key.max_iterations;
  return o;
}

std::string format_number(double value) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

std::string key_difference(const CacheKey& f, const CacheKey& e) {
  auto diff = [](std::string_view field, const std::string& found, const std::string& expected) {
    return std::string(field) + " is " + found + ", expected " + expected;
  };
  auto num = [](double x) { return format_number(x); };
  auto grid = [](Grid g) { return std::to_string(g.nx) + "x" + std::to_string(g.ny); };
  auto lat = [](Lattice l) { return std::to_string(l.along) + "x" + std::to_string(l.across); };
  if (f.model != e.model) return diff("model", f.model, e.model);
  if (f.sheet.width != e.sheet.width || f.sheet.height != e.sheet.height)
    return diff("page", num(f.sheet.width) + "x" + num(f.sheet.height),
                num(e.sheet.width) + "x" + num(e.sheet.height));
  if (f.grid.nx != e.grid.nx || f.grid.ny != e.grid.ny)
    return diff("grid", grid(f.grid), grid(e.grid));
  if (f.paper != e.paper) return diff("paper", f.paper, e.paper);
  if (f.grammage != e.grammage) return diff("paper grammage", num(f.grammage), num(e.grammage));
  if (f.thickness != e.thickness)
    return diff("paper thickness", num(f.thickness), num(e.thickness));
  if (f.youngs_modulus != e.youngs_modulus)
    return diff("paper E", num(f.youngs_modulus), num(e.youngs_modulus));
  if (f.poisson_ratio != e.poisson_ratio)
    return diff("paper nu", num(f.poisson_ratio), num(e.poisson_ratio));
  if (f.shear_correction != e.shear_correction)
    return diff("paper K", num(f.shear_correction), num(e.shear_correction));
  if (f.spine != e.spine)
    return diff("spine", std::string(spine_name(f.spine)), std::string(spine_name(e.spine)));
  if (f.support != e.support)
    return diff("support", std::string(support_name(f.support)),
                std::string(support_name(e.support)));
  if (f.lattice.along != e.lattice.along || f.lattice.across != e.lattice.across)
    return diff("lattice", lat(f.lattice), lat(e.lattice));
  if (f.lattice.below != e.lattice.below || f.lattice.above != e.lattice.above)
    return diff("lattice band", num(f.lattice.below) + "," + num(f.lattice.above),
                num(e.lattice.below) + "," + num(e.lattice.above));
  if (f.solver_option != e.solver_option)
    return diff("solver option", f.solver_option, e.solver_option);
  if (f.tolerance_option != e.tolerance_option)
    return diff("tolerance option", num(f.tolerance_option), num(e.tolerance_option));
  if (f.time_step != e.time_step) return diff("time step", num(f.time_step), num(e.time_step));
  if (f.stiffness_scale != e.stiffness_scale)
    return diff("stiffness scale", num(f.stiffness_scale), num(e.stiffness_scale));
  if (f.max_iterations != e.max_iterations)
    return diff("max iterations", std::to_string(f.max_iterations),
                std::to_string(e.max_iterations));
  if (f.solver != e.solver) return diff("solver", f.solver, e.solver);
  if (f.tolerance != e.tolerance) return diff("tolerance", num(f.tolerance), num(e.tolerance));
  if (f.version != e.version) return diff("pageturn version", f.version, e.version);
  return "";
}

bool CacheKey::operator==(const CacheKey& other) const {
  return key_difference(*this, other).empty();
}

std::string file_name(const CacheKey& k) {
  // Solver options other than the defaults are part of the name too.
  std::string options;
  if (k.solver_option != "fast") options += "_" + k.solver_option;
  if (k.tolerance_option != 0) options += "_tol" + format_number(k.tolerance_option);
  if (k.time_step != 0) options += "_dt" + format_number(k.time_step);
  if (k.max_iterations != 0) options += "_it" + std::to_string(k.max_iterations);
  if (k.stiffness_scale != 1) options += "_Ex" + format_number(k.stiffness_scale);
  return k.model + "_" + format_number(k.sheet.width) + "x" + format_number(k.sheet.height) + "_" +
         std::to_string(k.grid.nx) + "x" + std::to_string(k.grid.ny) + "_" + k.paper + "_" +
         std::string(spine_name(k.spine)) + "-" + std::string(support_name(k.support)) + options +
         "_" + std::to_string(k.lattice.along) + "x" + std::to_string(k.lattice.across) +
         (k.lattice.whole_lens()
              ? std::string()
              : "_band" + format_number(k.lattice.below) + "-" + format_number(k.lattice.above)) +
         std::string(kFileExtension);
}

std::string_view to_string(Damage d) {
  switch (d) {
    case Damage::empty: return "empty";
    case Damage::truncated: return "truncated";
    case Damage::too_long: return "too_long";
    case Damage::bad_magic: return "bad_magic";
    case Damage::bad_version: return "bad_version";
    case Damage::header_checksum: return "header_checksum";
    case Damage::bad_header: return "bad_header";
    case Damage::block_checksum: return "block_checksum";
    case Damage::bad_block: return "bad_block";
    case Damage::wrong_key: return "wrong_key";
  }
  return "unknown";
}

/// Pose status word, bit 0: the model did not converge here (a stand-in pose).
constexpr std::uint32_t kPoseUnconverged = 1;

// ---- layout and checksum ---------------------------------------------------------

FileLayout layout(const CacheKey& k) {
  FileLayout f;
  const std::size_t strings = 5 * 2 + k.model.size() + k.paper.size() + k.solver.size() +
                              k.solver_option.size() + k.version.size();
  f.header_bytes = align8(kFixedHeaderBytes + strings) + 8;
  f.pose_bytes = 40 + 6 * static_cast<std::size_t>(k.grid.vertex_count());
  f.block_bytes = align8(8 + static_cast<std::size_t>(k.lattice.along) * f.pose_bytes) + 8;
  f.file_bytes = f.header_bytes + static_cast<std::size_t>(k.lattice.across) * f.block_bytes;
  return f;
}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  return h;
}

// ---- writing ---------------------------------------------------------------------

std::vector<std::uint8_t> encode_header(const CacheKey& k) {
  const FileLayout f = layout(k);
  std::vector<std::uint8_t> out;
  out.reserve(f.header_bytes);
  for (std::uint8_t m : kFileMagic) out.push_back(m);
  put_u16(out, kFormatVersion);
  put_u16(out, 0);
  put_u32(out, static_cast<std::uint32_t>(f.header_bytes));
  put_u64(out, f.file_bytes);
  put_u64(out, f.block_bytes);
  put_u32(out, static_cast<std::uint32_t>(k.lattice.across));
  put_u32(out, static_cast<std::uint32_t>(k.lattice.along));
  put_u16(out, static_cast<std::uint16_t>(k.grid.nx));
  put_u16(out, static_cast<std::uint16_t>(k.grid.ny));
  out.push_back(static_cast<std::uint8_t>(k.spine));
  out.push_back(static_cast<std::uint8_t>(k.support));
  out.push_back(0);  // lattice kind: lens coordinates (φ, v)
  out.push_back(1);  // pose encoding: q16 per pose bounding box
  put_f64(out, k.sheet.width);
  put_f64(out, k.sheet.height);
  put_f64(out, k.grammage);
  put_f64(out, k.thickness);
  put_f64(out, k.youngs_modulus);
  put_f64(out, k.poisson_ratio);
  put_f64(out, k.shear_correction);
  put_f64(out, k.tolerance);
  put_f64(out, k.tolerance_option);
  put_f64(out, k.time_step);
  put_f64(out, k.stiffness_scale);
  put_u32(out, static_cast<std::uint32_t>(k.max_iterations));
  put_u32(out, 0);
  put_f64(out, k.lattice.below);
  put_f64(out, k.lattice.above);
  for (const std::string* s : {&k.model, &k.paper, &k.solver, &k.solver_option, &k.version}) {
    put_u16(out, static_cast<std::uint16_t>(s->size()));
    out.insert(out.end(), s->begin(), s->end());
  }
  pad_to_8(out);
  put_u64(out, fnv1a64(out));
  return out;
}

std::vector<std::uint8_t> encode_block(const CacheKey& k, std::uint32_t index,
                                       std::span<const CachedPose> poses) {
  const FileLayout f = layout(k);
  const auto n = static_cast<std::size_t>(k.grid.vertex_count());
  if (poses.size() != static_cast<std::size_t>(k.lattice.along))
    fail_input("cache block: expected " + std::to_string(k.lattice.along) + " poses, got " +
               std::to_string(poses.size()));
  std::vector<std::uint8_t> out;
  out.reserve(f.block_bytes);
  for (std::uint8_t m : kBlockMagic) out.push_back(m);
  put_u32(out, index);
  for (const CachedPose& cached : poses) {
    const std::vector<Vec3>& pose = cached.vertices;
    if (pose.size() != n)
      fail_input("cache block: a pose has " + std::to_string(pose.size()) + " vertices, expected " +
                 std::to_string(n));
    if (!finite(cached.target)) fail_input("cache block: a pose has a non-finite target");
    std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (const Vec3& v : pose) {
      if (!finite(v)) fail_input("cache block: a pose has a non-finite vertex");
      const double c[3] = {v.x, v.y, v.z};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c[a]);
        hi[a] = std::max(hi[a], c[a]);
      }
    }
    std::array<float, 3> off{}, scale{};
    for (int a = 0; a < 3; ++a) {
      // Offset rounded down and scale up, so that [offset, offset + 65535·scale]
      // covers the box in f32 and the error is at most half a step.
      float o = static_cast<float>(lo[a]);
      if (o > lo[a]) o = std::nextafter(o, -HUGE_VALF);
      float s = static_cast<float>((hi[a] - o) / 65535.0);
      while (static_cast<double>(o) + 65535.0 * s < hi[a]) s = std::nextafter(s, HUGE_VALF);
      off[a] = o;
      scale[a] = hi[a] > lo[a] ? s : 0.0f;
    }
    for (float o : off) put_f32(out, o);
    for (float s : scale) put_f32(out, s);
    put_f32(out, static_cast<float>(cached.target.x));
    put_f32(out, static_cast<float>(cached.target.y));
    put_f32(out, static_cast<float>(cached.target.z));
    put_u32(out, cached.converged ? 0u : kPoseUnconverged);
    for (const Vec3& v : pose) {
      const double c[3] = {v.x, v.y, v.z};
      for (int a = 0; a < 3; ++a) {
        double q = scale[a] > 0 ? std::round((c[a] - off[a]) / scale[a]) : 0.0;
        put_u16(out, static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0)));
      }
    }
  }
  pad_to_8(out);
  put_u64(out, fnv1a64(out));
  return out;
}

// ---- reading ---------------------------------------------------------------------

CacheKey parse_header(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) refuse(Damage::empty, "the file is empty");
  const std::size_t m = std::min(bytes.size(), kFileMagic.size());
  if (!std::equal(kFileMagic.begin(), kFileMagic.begin() + m, bytes.begin()))
    refuse(Damage::bad_magic, "not a pageturn cache file (no PTCACHE magic)");
  if (bytes.size() < kFixedHeaderBytes + 8)
    refuse(Damage::truncated,
           "truncated in the header (" + std::to_string(bytes.size()) + " bytes)");
  const std::uint8_t* p = bytes.data();
  const std::uint16_t version = get_u16(p + 8);
  if (version != kFormatVersion)
    refuse(Damage::bad_version, "cache format version " + std::to_string(version) +
                                    ", this pageturn reads version " +
                                    std::to_string(kFormatVersion));
  const std::uint32_t header_bytes = get_u32(p + 12);
  if (header_bytes < kFixedHeaderBytes + 8 || header_bytes % 8 != 0 ||
      header_bytes > kFixedHeaderBytes + 5 * (2 + kMaxKeyString) + 16)
    refuse(Damage::bad_header, "header length " + std::to_string(header_bytes) + " out of range");
  if (bytes.size() < header_bytes)
    refuse(Damage::truncated, "truncated in the header (" + std::to_string(bytes.size()) + " of " +
                                  std::to_string(header_bytes) + " bytes)");
  if (fnv1a64(bytes.first(header_bytes - 8)) != get_u64(p + header_bytes - 8))
    refuse(Damage::header_checksum, "the header's checksum does not match (corrupt header)");

  // From here on the header is what the writer wrote; range checks guard against a
  // writer bug or a forged file with a valid checksum.
  CacheKey k;
  const std::uint32_t blocks = get_u32(p + 32), along = get_u32(p + 36);
  k.lattice = {static_cast<int>(std::min<std::uint32_t>(along, 1u << 20)),
               static_cast<int>(std::min<std::uint32_t>(blocks, 1u << 20))};
  k.grid = {get_u16(p + 40), get_u16(p + 42)};
  if (p[44] > 1 || p[45] > 1 || p[46] != 0 || p[47] != 1 || get_u16(p + 10) != 0)
    refuse(Damage::bad_header, "unknown spine, support, lattice kind or pose encoding");
  k.spine = static_cast<Spine>(p[44]);
  k.support = static_cast<Support>(p[45]);
  k.sheet = {get_f64(p + 48), get_f64(p + 56)};
  k.grammage = get_f64(p + 64);
  k.thickness = get_f64(p + 72);
  k.youngs_modulus = get_f64(p + 80);
  k.poisson_ratio = get_f64(p + 88);
  k.shear_correction = get_f64(p + 96);
  k.tolerance = get_f64(p + 104);
  k.tolerance_option = get_f64(p + 112);
  k.time_step = get_f64(p + 120);
  k.stiffness_scale = get_f64(p + 128);
  const std::uint32_t iterations = get_u32(p + 136);
  if (iterations > 1u << 30 || get_u32(p + 140) != 0)
    refuse(Damage::bad_header, "header: max iterations out of range");
  k.max_iterations = static_cast<int>(iterations);
  k.lattice.below = get_f64(p + 144);
  k.lattice.above = get_f64(p + 152);
  std::size_t at = kFixedHeaderBytes;
  for (std::string* s : {&k.model, &k.paper, &k.solver, &k.solver_option, &k.version}) {
    if (at + 2 > header_bytes - 8)
      refuse(Damage::bad_header, "the key's strings overrun the header");
    const std::size_t len = get_u16(p + at);
    at += 2;
    if (len == 0 || len > kMaxKeyString || at + len > header_bytes - 8)
      refuse(Damage::bad_header, "a key string has a bad length");
    s->assign(reinterpret_cast<const char*>(p + at), len);
    if (!printable(*s)) refuse(Damage::bad_header, "a key string is not printable");
    at += len;
  }
  try {
    validate(k.sheet);
    validate(k.grid);
    validate(k.lattice);
  } catch (const InvalidInput& e) {
    refuse(Damage::bad_header, std::string("header: ") + e.what());
  }
  for (double c : {k.grammage, k.thickness, k.youngs_modulus, k.poisson_ratio, k.shear_correction,
                   k.tolerance, k.tolerance_option, k.time_step, k.stiffness_scale})
    if (!std::isfinite(c) || c < 0) refuse(Damage::bad_header, "header: a constant is not finite");
  const FileLayout f = layout(k);
  if (f.header_bytes != header_bytes || f.block_bytes != get_u64(p + 24) ||
      f.file_bytes != get_u64(p + 16))
    refuse(Damage::bad_header, "header sizes are inconsistent with its key");
  return k;
}

std::uint32_t check_block(const CacheKey& k, std::span<const std::uint8_t> block) {
  const FileLayout f = layout(k);
  if (block.size() < f.block_bytes)
    refuse(Damage::truncated, "a block is truncated (" + std::to_string(block.size()) + " of " +
                                  std::to_string(f.block_bytes) + " bytes)");
  block = block.first(f.block_bytes);
  const std::uint8_t* p = block.data();
  if (!std::equal(kBlockMagic.begin(), kBlockMagic.end(), p))
    refuse(Damage::bad_block, "a block has no PTBK magic");
  if (fnv1a64(block.first(f.block_bytes - 8)) != get_u64(p + f.block_bytes - 8))
    refuse(Damage::block_checksum, "block checksum mismatch (corrupt pose data)");
  const std::uint32_t index = get_u32(p + 4);
  if (index >= static_cast<std::uint32_t>(k.lattice.across))
    refuse(Damage::bad_block, "block index " + std::to_string(index) + " out of range");
  for (int a = 0; a < k.lattice.along; ++a) {
    const std::uint8_t* q = p + 8 + a * f.pose_bytes;
    for (int c = 0; c < 9; ++c) {
      const float v = get_f32(q + 4 * c);
      if (!std::isfinite(v) || (c >= 3 && c < 6 && v < 0))
        refuse(Damage::bad_block, "block " + std::to_string(index) + ": a pose box is not finite");
    }
    if ((get_u32(q + 36) & ~kPoseUnconverged) != 0)
      refuse(Damage::bad_block,
             "block " + std::to_string(index) + ": a pose status has unknown bits");
  }
  return index;
}

int unconverged_in_block(const CacheKey& k, std::span<const std::uint8_t> block) {
  const FileLayout f = layout(k);
  if (block.size() < f.block_bytes) return 0;
  int n = 0;
  for (int a = 0; a < k.lattice.along; ++a)
    if (get_u32(block.data() + 8 + a * f.pose_bytes + 36) & kPoseUnconverged) ++n;
  return n;
}

CacheFile::CacheFile(std::span<const std::uint8_t> bytes) : bytes_(bytes) {
  key_ = parse_header(bytes);
  layout_ = layout(key_);
  if (bytes.size() < layout_.file_bytes)
    refuse(Damage::truncated, "truncated: " + std::to_string(bytes.size()) + " of " +
                                  std::to_string(layout_.file_bytes) + " bytes (blocks missing)");
  if (bytes.size() > layout_.file_bytes)
    refuse(Damage::too_long, "longer than its header says (" + std::to_string(bytes.size()) +
                                 " bytes, expected " + std::to_string(layout_.file_bytes) + ")");
  for (int b = 0; b < key_.lattice.across; ++b) {
    const auto block =
        bytes.subspan(layout_.header_bytes + b * layout_.block_bytes, layout_.block_bytes);
    try {
      if (check_block(key_, block) != static_cast<std::uint32_t>(b))
        refuse(Damage::bad_block, "block " + std::to_string(b) + " is out of order");
    } catch (const CacheFileError& e) {
      refuse(e.damage(), "block " + std::to_string(b) + ": " + e.what());
    }
  }
  for (int b = 0; b < key_.lattice.across; ++b)
    for (int a = 0; a < key_.lattice.along; ++a)
      if (!pose(a, b).converged) ++unconverged_;
}

CacheFile::CacheFile(std::span<const std::uint8_t> bytes, const CacheKey& expected)
    : CacheFile(bytes) {
  const std::string d = key_difference(key_, expected);
  if (!d.empty()) refuse(Damage::wrong_key, "a cache for another key: " + d);
}

CacheFile::PoseView CacheFile::pose(int a, int b) const {
  const std::uint8_t* p =
      bytes_.data() + layout_.header_bytes + b * layout_.block_bytes + 8 + a * layout_.pose_bytes;
  PoseView v;
  for (int c = 0; c < 3; ++c) {
    v.offset[c] = get_f32(p + 4 * c);
    v.scale[c] = get_f32(p + 12 + 4 * c);
  }
  v.target = {get_f32(p + 24), get_f32(p + 28), get_f32(p + 32)};
  v.converged = (get_u32(p + 36) & kPoseUnconverged) == 0;
  v.q = p + 40;
  return v;
}

std::vector<Vec3> CacheFile::vertices(int a, int b) const {
  const PoseView v = pose(a, b);
  std::vector<Vec3> out(key_.grid.vertex_count());
  for (int k = 0; k < key_.grid.vertex_count(); ++k) out[k] = v.vertex(k);
  return out;
}

}  // namespace pageturn::cache
