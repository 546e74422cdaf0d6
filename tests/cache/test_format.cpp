// The turn-cache file format: lattice, round trip, and every kind of damage refused
// with its reason.

#include "cache/format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>

#include "models/core/pointer.hpp"

namespace pageturn::cache {
namespace {

CacheKey small_key(Grid grid = {3, 4}, Lattice lattice = {5, 3}) {  // B >= 3
  ModelOptions o;
  o.grid = grid;
  return make_key("spring-basic", o, lattice, "fast", 1e-6, "0.1.0");
}

/// Poses with a recognisable, smooth pattern and an extra spread in z per pose.
std::vector<CachedPose> poses_for(const CacheKey& k, int b) {
  std::vector<CachedPose> out(k.lattice.along);
  for (int a = 0; a < k.lattice.along; ++a) {
    out[a].target = {0.1 * a, 0.01 * b, 0.02};
    for (int j = 0; j < k.grid.ny; ++j)
      for (int i = 0; i < k.grid.nx; ++i)
        out[a].vertices.push_back({0.15 * i / (k.grid.nx - 1) * std::cos(0.1 * a),
                                   0.22 * j / (k.grid.ny - 1) + 0.001 * b,
                                   0.05 * std::sin(0.3 * a + i) * (b + 1)});
  }
  return out;
}

std::vector<std::uint8_t> file_for(const CacheKey& k) {
  std::vector<std::uint8_t> f = encode_header(k);
  for (int b = 0; b < k.lattice.across; ++b) {
    const auto block = encode_block(k, static_cast<std::uint32_t>(b), poses_for(k, b));
    f.insert(f.end(), block.begin(), block.end());
  }
  return f;
}

Damage damage_of(const std::vector<std::uint8_t>& bytes) {
  try {
    CacheFile file(bytes);
  } catch (const CacheFileError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return e.damage();
  }
  ADD_FAILURE() << "the damaged file was accepted";
  return Damage::empty;
}

void put_u16(std::vector<std::uint8_t>& f, std::size_t at, std::uint16_t v) {
  f[at] = static_cast<std::uint8_t>(v);
  f[at + 1] = static_cast<std::uint8_t>(v >> 8);
}

/// Rewrites the header checksum after editing header fields (a "forged" header).
void reseal_header(std::vector<std::uint8_t>& f) {
  std::uint32_t hb = 0;
  std::memcpy(&hb, f.data() + 12, 4);
  const std::uint64_t h = fnv1a64(std::span<const std::uint8_t>(f.data(), hb - 8));
  for (int i = 0; i < 8; ++i) f[hb - 8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
}

TEST(CacheLattice, PointsLieInTheLensAndOnItsArcs) {
  const Sheet sheet;
  const Lattice l{17, 6};
  const double w = sheet.width, diag = std::hypot(sheet.width, sheet.height);
  for (int a = 0; a < l.along; ++a)
    for (int b = 0; b < l.across; ++b) {
      const Vec2 p = lattice_point(sheet, l, a, b);
      bool mapped = true;
      const Vec2 c = constrain_corner(sheet, p, &mapped);
      EXPECT_NEAR(c.x, p.x, 1e-12);
      EXPECT_NEAR(c.y, p.y, 1e-12);
      if (b == l.across - 1) {
        EXPECT_NEAR(norm(p), w, 1e-12) << a;  // upper arc
      }
      if (b == 0) {
        EXPECT_NEAR(norm(p - Vec2{0, sheet.height}), diag, 1e-12) << a;  // lower arc
      }
    }
  // Line b0 is the bottom edge y = 0, lines below it below the edge.
  const int b0 = edge_line(l);
  EXPECT_EQ(b0, 1);  // round(5/4)
  for (int a = 0; a < l.along; ++a) {
    EXPECT_EQ(lattice_point(sheet, l, a, b0).y, 0.0);
    if (a > 0 && a + 1 < l.along) {
      EXPECT_LT(lattice_point(sheet, l, a, b0 - 1).y, 0.0);
      EXPECT_GT(lattice_point(sheet, l, a, b0 + 1).y, 0.0);
    }
  }
  EXPECT_EQ(edge_line({8, 3}), 1);
  EXPECT_EQ(edge_line({8, 9}), 2);
  EXPECT_EQ(edge_line({8, 256}), 64);
  EXPECT_EQ(lattice_point(sheet, l, 0, 3).x, w);
  EXPECT_EQ(lattice_point(sheet, l, 0, 3).y, 0.0);
  EXPECT_EQ(lattice_point(sheet, l, l.along - 1, 2).x, -w);
}

TEST(CacheLattice, CoordsInvertPoints) {
  const Sheet sheet{0.2, 0.3};
  const Lattice l{33, 9};
  for (int a = 1; a + 1 < l.along; ++a)
    for (int b = 0; b < l.across; ++b) {
      const Vec2 c = lattice_coords(sheet, l, lattice_point(sheet, l, a, b));
      EXPECT_NEAR(c.x, a, 1e-9);
      EXPECT_NEAR(c.y, b, 1e-9);
    }
  // Random points of the lens: lens_point(φ, v) maps back to (φ, v).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double phi = 0.01 + 3.1 * u(rng), v = u(rng);
    const Vec2 c = lattice_coords(sheet, l, lens_point(sheet, l, phi, v));
    EXPECT_NEAR(c.x, phi / std::numbers::pi * (l.along - 1), 1e-8);
    EXPECT_NEAR(c.y, v * (l.across - 1), 1e-7);
  }
  // Outside the lens: clamped to the lattice's range.
  const Vec2 far = lattice_coords(sheet, l, {0.0, -5.0});
  EXPECT_GE(far.y, 0.0);
  EXPECT_LE(far.x, l.along - 1.0);
}

TEST(CacheLattice, BandScalesTheArcsAndClampsPointersOntoItsEdges) {
  const Sheet sheet;
  const Lattice whole{17, 6}, band{17, 6, kPhysicalBandBelow, kPhysicalBandAbove};
  const int b0 = edge_line(band);
  for (int a = 1; a + 1 < band.along; ++a)
    for (int b = 0; b < band.across; ++b) {
      const Vec2 p = lattice_point(sheet, band, a, b), q = lattice_point(sheet, whole, a, b);
      EXPECT_EQ(p.x, q.x);
      EXPECT_NEAR(p.y, (b < b0 ? band.below : band.above) * q.y, 1e-15) << a << "," << b;
    }
  // The band's edges are inside the lens, and a pointer beyond an edge has the
  // edge's coordinates (the same φ), so it is served the edge's pose.
  for (int a = 1; a + 1 < band.along; ++a) {
    const Vec2 top = lattice_point(sheet, band, a, band.across - 1);
    const Vec2 bottom = lattice_point(sheet, band, a, 0);
    EXPECT_LT(norm(top), sheet.width - 1e-6);
    EXPECT_LT(norm(bottom - Vec2{0, sheet.height}), std::hypot(sheet.width, sheet.height) - 1e-9);
    const Vec2 above = lattice_coords(sheet, band, top + Vec2{0, 0.01});
    const Vec2 below = lattice_coords(sheet, band, bottom - Vec2{0, 0.001});
    EXPECT_NEAR(above.x, a, 1e-9);
    EXPECT_DOUBLE_EQ(above.y, band.across - 1);
    EXPECT_NEAR(below.x, a, 1e-9);
    EXPECT_DOUBLE_EQ(below.y, 0.0);
    EXPECT_NEAR(lattice_coords(sheet, band, Vec2{top.x, 0.5 * top.y}).y,
                b0 + 0.5 * (band.across - 1 - b0), 1e-9);  // inside: inverted exactly
  }
  // A band outside (0, 1] is refused.
  for (Lattice bad : {Lattice{8, 3, 0.0, 0.5}, Lattice{8, 3, 0.1, 1.5}, Lattice{8, 3, -0.1, 0.5},
                      Lattice{8, 3, std::nan(""), 0.5}, Lattice{8, 3, 0.1, std::nan("")}})
    EXPECT_THROW(validate(bad), InvalidInput);
  EXPECT_NO_THROW(validate(band));
}

TEST(CacheFile, TheBandIsPartOfTheKeyAndTheName) {
  const CacheKey k = small_key({3, 4}, {5, 3, 0.1, 0.5});
  const auto bytes = file_for(k);
  const CacheFile file(bytes);
  EXPECT_EQ(file.key().lattice.below, 0.1);
  EXPECT_EQ(file.key().lattice.above, 0.5);
  EXPECT_EQ(file_name(k),
            "spring-basic_0.15x0.22_3x4_office80_hinged-stack_5x3_band0.1-0.5.ptcache");
  CacheKey whole = k;
  whole.lattice.above = 1.0;
  try {
    CacheFile other(bytes, whole);
    FAIL() << "accepted a table of another band";
  } catch (const CacheFileError& e) {
    EXPECT_EQ(e.damage(), Damage::wrong_key);
    EXPECT_NE(std::string(e.what()).find("lattice band is 0.1,0.5, expected 0.1,1"),
              std::string::npos)
        << e.what();
  }
  // A forged band (checksum resealed) outside (0, 1] is a bad header.
  auto forged = bytes;
  const double zero = 0.0;
  std::memcpy(forged.data() + 152, &zero, 8);
  reseal_header(forged);
  EXPECT_EQ(damage_of(forged), Damage::bad_header);
}

TEST(CacheChecksum, Fnv1a64KnownValues) {
  auto h = [](std::string_view s) {
    return fnv1a64({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  };
  EXPECT_EQ(h(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(h("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(h("foobar"), 0x85944171f73967e8ull);
}

TEST(CacheFile, RoundTripWithinTheQuantizationStep) {
  const CacheKey k = small_key({7, 9}, {6, 4});
  const auto bytes = file_for(k);
  EXPECT_EQ(bytes.size(), layout(k).file_bytes);
  const CacheFile file(bytes, k);
  EXPECT_EQ(file.key(), k);
  double worst = 0;
  for (int b = 0; b < k.lattice.across; ++b) {
    const auto want = poses_for(k, b);
    for (int a = 0; a < k.lattice.along; ++a) {
      const auto got = file.vertices(a, b);
      const auto view = file.pose(a, b);
      ASSERT_EQ(got.size(), want[a].vertices.size());
      EXPECT_NEAR(view.target.x, want[a].target.x, 1e-7);
      EXPECT_NEAR(view.target.y, want[a].target.y, 1e-7);
      const auto& w = want[a].vertices;
      for (std::size_t i = 0; i < got.size(); ++i) {
        const double e[3] = {got[i].x - w[i].x, got[i].y - w[i].y, got[i].z - w[i].z};
        for (int c = 0; c < 3; ++c) {
          // Half a step plus the f32 rounding of the dequantization.
          EXPECT_LE(std::abs(e[c]), 0.5 * view.scale[c] + 1e-7) << a << " " << b << " " << i;
          worst = std::max(worst, std::abs(e[c]));
        }
      }
    }
  }
  EXPECT_GT(worst, 0.0);                     // really quantized
  EXPECT_LT(worst, 0.4 / 65535 / 2 + 1e-7);  // widest box: z over 0.4 m
}

TEST(CacheFile, UnconvergedPosesAreMarkedInTheFile) {
  const CacheKey k = small_key({5, 5}, {6, 4});
  std::vector<std::uint8_t> f = encode_header(k);
  for (int b = 0; b < k.lattice.across; ++b) {
    auto poses = poses_for(k, b);
    if (b == 2) poses[3].converged = poses[4].converged = false;
    const auto block = encode_block(k, static_cast<std::uint32_t>(b), poses);
    EXPECT_EQ(unconverged_in_block(k, block), b == 2 ? 2 : 0);
    f.insert(f.end(), block.begin(), block.end());
  }
  const CacheFile file(f, k);
  EXPECT_EQ(file.unconverged_count(), 2);
  for (int b = 0; b < k.lattice.across; ++b)
    for (int a = 0; a < k.lattice.along; ++a)
      EXPECT_EQ(file.pose(a, b).converged, !(b == 2 && (a == 3 || a == 4))) << a << " " << b;
  // Another status bit is not a valid file (the block resealed: not a checksum error).
  const FileLayout l = layout(k);
  const std::size_t block0 = l.header_bytes;
  f[block0 + 8 + 36] = 2;
  const std::uint64_t h =
      fnv1a64(std::span<const std::uint8_t>(f.data() + block0, l.block_bytes - 8));
  for (int i = 0; i < 8; ++i)
    f[block0 + l.block_bytes - 8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
  EXPECT_EQ(damage_of(f), Damage::bad_block);
}

TEST(CacheFile, KeyOfEveryFieldSurvivesTheRoundTrip) {
  ModelOptions o;
  o.sheet = {0.21, 0.297};
  o.grid = {10, 12};
  o.paper = "survey";
  o.spine = Spine::clamped;
  o.support = Support::none;
  o.solver = "survey";
  o.tolerance = 1e-4;
  o.time_step = 1e-3;
  o.stiffness_scale = 2;
  o.max_iterations = 500;
  const CacheKey k = make_key("fem-shell", o, {4, 3}, "newmark", 2e-5, "9.8.7");
  const auto bytes = file_for(k);
  const CacheFile file(bytes);
  EXPECT_EQ(file.key(), k);
  const ModelOptions back = model_options(file.key());
  EXPECT_EQ(back.paper, "survey");
  EXPECT_EQ(back.spine, Spine::clamped);
  EXPECT_EQ(back.max_iterations, 500);
  EXPECT_EQ(file_name(k),
            "fem-shell_0.21x0.297_10x12_survey_clamped-none_survey_tol1e-04_dt0.001_it500_Ex2_4x3"
            ".ptcache");
  EXPECT_EQ(file_name(small_key()), "spring-basic_0.15x0.22_3x4_office80_hinged-stack_5x3.ptcache");
}

TEST(CacheFileDamage, ZeroLength) { EXPECT_EQ(damage_of({}), Damage::empty); }

TEST(CacheFileDamage, TruncatedAtEverySection) {
  const CacheKey k = small_key();
  const auto full = file_for(k);
  const FileLayout f = layout(k);
  const std::size_t cuts[] = {1,
                              4,                                   // inside the magic
                              kFileMagic.size(),                   // after the magic
                              20,                                  // inside the fixed fields
                              kFixedHeaderBytes,                   // before the strings
                              kFixedHeaderBytes + 3,               // inside the strings
                              f.header_bytes - 1,                  // in the header checksum
                              f.header_bytes,                      // header only
                              f.header_bytes + 5,                  // inside block 0's prefix
                              f.header_bytes + f.block_bytes / 2,  // mid block
                              f.header_bytes + f.block_bytes,      // one block of three
                              full.size() - 1};                    // last byte missing
  for (std::size_t cut : cuts) {
    std::vector<std::uint8_t> t(full.begin(), full.begin() + static_cast<long>(cut));
    EXPECT_EQ(damage_of(t), Damage::truncated) << "cut at " << cut;
  }
  auto longer = full;
  longer.push_back(0);
  EXPECT_EQ(damage_of(longer), Damage::too_long);
}

TEST(CacheFileDamage, EveryFlippedBitIsRefused) {
  const CacheKey k = small_key({2, 2}, {2, 3});
  const auto full = file_for(k);
  const FileLayout f = layout(k);
  ASSERT_NO_THROW(CacheFile{full});
  for (std::size_t at = 0; at < full.size(); ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      auto d = full;
      d[at] ^= static_cast<std::uint8_t>(1u << bit);
      const Damage got = damage_of(d);
      if (at < kFileMagic.size()) {
        EXPECT_EQ(got, Damage::bad_magic) << at;
      } else if (at == 8 || at == 9) {
        EXPECT_EQ(got, Damage::bad_version) << at;
      } else if (at >= 12 && at < 16) {
        // The header length itself: out of range, truncated or checksum.
        EXPECT_TRUE(got == Damage::bad_header || got == Damage::truncated ||
                    got == Damage::header_checksum)
            << at << " " << to_string(got);
      } else if (at < f.header_bytes) {
        EXPECT_EQ(got, Damage::header_checksum) << at;
      } else {
        const std::size_t in_block = (at - f.header_bytes) % f.block_bytes;
        if (in_block < kBlockMagic.size())
          EXPECT_EQ(got, Damage::bad_block) << at;
        else
          EXPECT_EQ(got, Damage::block_checksum) << at;
      }
    }
  }
}

TEST(CacheFileDamage, WrongVersion) {
  auto f = file_for(small_key());
  put_u16(f, 8, kFormatVersion + 1);
  reseal_header(f);
  EXPECT_EQ(damage_of(f), Damage::bad_version);
  try {
    CacheFile file(f);
  } catch (const CacheFileError& e) {
    EXPECT_NE(std::string(e.what()).find("reads version " + std::to_string(kFormatVersion)),
              std::string::npos)
        << e.what();
  }
}

TEST(CacheFileDamage, ForgedHeaderInconsistentWithItsKey) {
  auto f = file_for(small_key());
  put_u16(f, 40, 50);  // nx: sizes no longer match
  reseal_header(f);
  EXPECT_EQ(damage_of(f), Damage::bad_header);
  auto g = file_for(small_key());
  g[44] = 7;  // unknown spine
  reseal_header(g);
  EXPECT_EQ(damage_of(g), Damage::bad_header);
}

TEST(CacheFileDamage, BlocksOutOfOrder) {
  const CacheKey k = small_key();
  auto f = file_for(k);
  const FileLayout l = layout(k);
  std::swap_ranges(f.begin() + static_cast<long>(l.header_bytes),
                   f.begin() + static_cast<long>(l.header_bytes + l.block_bytes),
                   f.begin() + static_cast<long>(l.header_bytes + l.block_bytes));
  EXPECT_EQ(damage_of(f), Damage::bad_block);
}

TEST(CacheFileDamage, WrongKeyNamesTheField) {
  const CacheKey k = small_key();
  const auto bytes = file_for(k);
  auto other = k;
  other.grid = {16, 24};
  try {
    CacheFile file(bytes, other);
    FAIL() << "accepted a file for another key";
  } catch (const CacheFileError& e) {
    EXPECT_EQ(e.damage(), Damage::wrong_key);
    EXPECT_NE(std::string(e.what()).find("grid is 3x4, expected 16x24"), std::string::npos)
        << e.what();
  }
  for (auto edit :
       {+[](CacheKey& x) { x.model = "fem-shell"; }, +[](CacheKey& x) { x.youngs_modulus *= 2; },
        +[](CacheKey& x) { x.version = "0.2.0"; }, +[](CacheKey& x) { x.tolerance = 1e-3; },
        +[](CacheKey& x) { x.lattice.along = 64; }}) {
    CacheKey e = k;
    edit(e);
    EXPECT_FALSE(key_difference(k, e).empty());
    EXPECT_THROW(CacheFile(bytes, e), CacheFileError);
  }
}

TEST(CacheFile, NotACacheFile) {
  std::vector<std::uint8_t> text(300, 'x');
  EXPECT_EQ(damage_of(text), Damage::bad_magic);
}

TEST(CacheFile, EncodeRefusesBadPoses) {
  const CacheKey k = small_key();
  auto poses = poses_for(k, 0);
  poses[2].vertices[1].z = std::nan("");
  EXPECT_THROW(encode_block(k, 0, poses), InvalidInput);
  poses = poses_for(k, 0);
  poses[1].target.x = HUGE_VAL;
  EXPECT_THROW(encode_block(k, 0, poses), InvalidInput);
  poses = poses_for(k, 0);
  poses.pop_back();
  EXPECT_THROW(encode_block(k, 0, poses), InvalidInput);
  EXPECT_THROW(make_key("cone", {}, {1, 8}, "x", 0, "v"), InvalidInput);
  EXPECT_THROW(make_key("cone", {}, {8, 8}, "with space", 0, "v"), InvalidInput);
}

}  // namespace
}  // namespace pageturn::cache
