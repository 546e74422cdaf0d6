#include "cache/store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <utility>

#include "cache/precompute.hpp"
#include "models/core/error.hpp"
#include "models/registry.hpp"

namespace pageturn::server {

namespace fs = std::filesystem;

std::shared_ptr<const CacheTable> CacheTable::open(const fs::path& path,
                                                   const cache::CacheKey* expected) {
  // Read into memory, not mapped: a file truncated or rewritten in place while
  // the server runs (cp, rsync --inplace) would kill a mapping's reader with
  // SIGBUS; a copy is only as stale as the file it was. O_NONBLOCK: a FIFO or
  // a device named *.ptcache must not hang the start (and is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail_input("cannot open '" + path.string() + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    fail_input("cannot stat '" + path.string() + "': " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    fail_input("'" + path.string() + "' is not a regular file");
  }
  std::shared_ptr<CacheTable> t(new CacheTable());
  t->path_ = path;
  t->bytes_.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < t->bytes_.size()) {
    const ssize_t n = ::read(fd, t->bytes_.data() + got, t->bytes_.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      fail_input("cannot read '" + path.string() +
                 "': " + (n == 0 ? std::string("it shrank while read") : std::strerror(err)));
    }
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  const std::span<const std::uint8_t> bytes(t->bytes_.data(), t->bytes_.size());
  t->file_ = expected ? std::make_unique<cache::CacheFile>(bytes, *expected)
                      : std::make_unique<cache::CacheFile>(bytes);
  return t;
}

CacheTable::~CacheTable() = default;

CacheTable::Cell CacheTable::cell(Vec2 planar) const {
  const cache::CacheKey& k = key();
  const Vec2 c = cache::lattice_coords(k.sheet, k.lattice, planar);
  // Cell (a0, b0) with weights: bilinear in the lattice coordinates.
  const int a0 = std::clamp(static_cast<int>(std::floor(c.x)), 0, k.lattice.along - 2);
  const int b0 = std::clamp(static_cast<int>(std::floor(c.y)), 0, k.lattice.across - 2);
  const double s = std::clamp(c.x - a0, 0.0, 1.0), t = std::clamp(c.y - b0, 0.0, 1.0);
  return {{file_->pose(a0, b0), file_->pose(a0 + 1, b0), file_->pose(a0, b0 + 1),
           file_->pose(a0 + 1, b0 + 1)},
          {(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, s * t}};
}

void CacheTable::interpolate(Vec2 planar, std::vector<Vec3>& out, Vec3* target,
                             bool nearest) const {
  const Cell cell = this->cell(planar);
  const auto& [p00, p10, p01, p11] = cell.pose;
  const auto& [w00, w10, w01, w11] = cell.weight;
  const int n = key().grid.vertex_count();
  out.resize(static_cast<std::size_t>(n));
  if (nearest) {
    // The lattice pose of the largest weight, exact.
    const auto& p = cell.pose[static_cast<std::size_t>(
        std::max_element(cell.weight.begin(), cell.weight.end()) - cell.weight.begin())];
    if (target) *target = p.target;
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = p.vertex(i);
    return;
  }
  if (target) *target = w00 * p00.target + w10 * p10.target + w01 * p01.target + w11 * p11.target;
  for (int i = 0; i < n; ++i) {
    const Vec3 v =
        w00 * p00.vertex(i) + w10 * p10.vertex(i) + w01 * p01.vertex(i) + w11 * p11.vertex(i);
    out[static_cast<std::size_t>(i)] = v;
  }
}

void CacheTable::interpolate_lengths(Vec2 planar, const GridLengths& constraints,
                                     std::vector<Vec3>& scratch, std::vector<double>& out) const {
  const Cell cell = this->cell(planar);
  const int n = key().grid.vertex_count();
  scratch.resize(static_cast<std::size_t>(n));
  out.assign(constraints.size(), 0.0);
  for (std::size_t c = 0; c < 4; ++c) {
    if (cell.weight[c] == 0) continue;
    for (int i = 0; i < n; ++i) scratch[static_cast<std::size_t>(i)] = cell.pose[c].vertex(i);
    constraints.accumulate(scratch, cell.weight[c], out);
  }
}

namespace {

/// Sweeps a blend's lengths are given back in at most, checked every few: a
/// sweep of a 9 × 13 table's 400 constraints takes about 12 µs here, and
/// bench/served_strain measures what more sweeps would mend and cost.
constexpr int kMendSweeps = 40, kMendCheckEvery = 4;

ModelOptions with_grid(ModelOptions o, Grid grid) {
  if (grid.nx >= 2 && grid.ny >= 2) o.grid = grid;
  return o;
}

}  // namespace

PoseBounds served_bounds(const cache::CacheKey& key) {
  PoseBounds b = pose_bounds(paper_stock(key.paper), key.support == Support::stack,
                             model_info(key.model).free_compression);
  b.resolved_spacing =
      std::max(key.sheet.width / (key.grid.nx - 1), key.sheet.height / (key.grid.ny - 1));
  return b;
}

namespace {

ModelOptions served_options(const cache::CacheKey& key, const ModelOptions& served) {
  ModelOptions o = with_grid(cache::model_options(key), served.grid);
  o.sheet = served.sheet;
  o.paper = served.paper;
  return o;
}

}  // namespace

CachedModel::CachedModel(const std::shared_ptr<const CacheTable>& table, Grid grid)
    : CachedModel(table, with_grid(cache::model_options(table->key()), grid), 1.0) {}

CachedModel::CachedModel(std::shared_ptr<const CacheTable> table, const ModelOptions& served,
                         double scale)
    : PageModel(served_options(table->key(), served)),
      table_(std::move(table)),
      scale_(scale),
      bounds_(served_bounds(table_->key())),
      stretch_limit_(strain_bound(bounds_, this->grid(), table_->key().sheet)),
      resampler_(table_->key().grid, this->grid(), options().support == Support::stack),
      linear_(table_->key().grid, this->grid(), options().support == Support::stack,
              GridResampler::Interpolation::linear),
      constraints_(table_->key().grid) {
  if (!(scale_ > 0) || !std::isfinite(scale_)) fail_input("cached model: scale must be > 0");
  // Held where every lattice pose holds the sheet: the spine's column, and the
  // corner the pointer holds (bottom frame: its blend is the blended target).
  const Grid g = table_->key().grid;
  for (int j = 0; j < g.ny; ++j) fixed_.push_back(j * g.nx);
  fixed_.push_back(g.nx - 1);
}

void CachedModel::pose_bottom(const Target& served, Pose& out) {
  if (scale_ == 1) return pose_table(served, out);
  // A similar page: its target shrunk into the table's page, the table's pose
  // grown back (lengths scale with W; the sheet's shape is the same).
  Target in_table = served;
  in_table.planar = (1 / scale_) * served.planar;
  in_table.position = (1 / scale_) * served.position;
  pose_table(in_table, out);
  for (Vec3& v : out.vertices) v = scale_ * v;
  out.target.position = scale_ * out.target.position;
}

void CachedModel::pose_table(const Target& target, Pose& out) {
  out.kind = PoseKind::grid;
  out.polygons.clear();
  out.iterations = 0;  // no solver ran: an interpolation
  const cache::CacheKey& key = table_->key();
  const Grid from = key.grid, to = grid();
  const bool same = from.nx == to.nx && from.ny == to.ny;
  std::vector<Vec3>& blend = same ? out.vertices : scratch_;
  // Bilinear between the cell's four lattice poses: where they are the same
  // sheet a little turned, the blend is a sheet too; where they differ in
  // shape (a curl that moves, a flop) the blend shortens the page and is
  // mended below.
  table_->interpolate(target.planar, blend, &out.target.position);
  if (!check_strain(blend, from, key.sheet, bounds_, from.nx - 1).ok()) {
    // Given back the lengths its lattice poses have (models/core/lengths.hpp)
    // until the check passes; the nearest lattice pose where it does not.
    bool mended = false;
    if (mend_ == Mend::lengths) {
      table_->interpolate_lengths(target.planar, constraints_, lattice_, lengths_);
      for (int sweeps = 0; !mended && sweeps < kMendSweeps; sweeps += kMendCheckEvery) {
        constraints_.restore(blend, lengths_, fixed_, options().support == Support::stack, 0,
                             kMendCheckEvery);
        mended = check_strain(blend, from, key.sheet, bounds_, from.nx - 1).ok();
      }
    }
    if (mended) {
      ++mended_frames_;
    } else {
      table_->interpolate(target.planar, blend, &out.target.position, true);
      ++nearest_frames_;
    }
  }
  if (same) return;
  // Another grid than the table's: the table's surface resampled at the
  // material coordinates (u, v) of the session's grid, by the C¹ cubic through
  // every table vertex (models/core/resample.hpp), z clamped at the stack; where
  // the cubic overshoots a curl tighter than the table's cells (it stretches
  // the sheet), the polyline through the table's vertices, which cannot. The
  // resampled frame's shortening is the table's chords seen at a finer
  // spacing: the blend's check above bounds it.
  resampler_.resample(scratch_, out.vertices);
  if (max_stretch(out.vertices, to, key.sheet, to.nx - 1) > stretch_limit_) {
    linear_.resample(scratch_, out.vertices);
    ++linear_frames_;
  }
}

namespace {

bool same_settings_but_grid(const cache::CacheKey& k, std::string_view model,
                            const ModelOptions& o) {
  return k.model == model && k.sheet.width == o.sheet.width && k.sheet.height == o.sheet.height &&
         k.paper == o.paper && k.spine == o.spine && k.support == o.support &&
         k.solver_option == o.solver && k.tolerance_option == o.tolerance &&
         k.time_step == o.time_step && k.stiffness_scale == o.stiffness_scale &&
         k.max_iterations == o.max_iterations;
}

bool same_settings(const cache::CacheKey& k, std::string_view model, const ModelOptions& o) {
  return same_settings_but_grid(k, model, o) && k.grid.nx == o.grid.nx && k.grid.ny == o.grid.ny;
}

bool close(double a, double b, double relative) {
  return std::abs(a - b) <= relative * std::max(std::abs(a), std::abs(b));
}

}  // namespace

double gravity_number(const Sheet& sheet, const PaperStock& stock) {
  constexpr double kGravity = 9.81;  // m/s², as the physical models take it
  const double w = sheet.width;
  return stock.grammage * kGravity * w * w * w / stock.bending_stiffness();
}

double membrane_ratio(const Sheet& sheet, const PaperStock& stock) {
  return stock.membrane_stiffness() * sheet.width * sheet.width / stock.bending_stiffness();
}

double similar_scale(const cache::CacheKey& k, std::string_view model, const ModelOptions& o) {
  if (k.model != model || k.spine != o.spine || k.support != o.support ||
      k.solver_option != o.solver || k.tolerance_option != o.tolerance ||
      k.time_step != o.time_step || k.stiffness_scale != o.stiffness_scale ||
      k.max_iterations != o.max_iterations)
    return 0;
  const PaperStock want = paper_stock(o.paper);
  PaperStock have = want;
  have.grammage = k.grammage;
  have.thickness = k.thickness;
  have.youngs_modulus = k.youngs_modulus;
  have.poisson_ratio = k.poisson_ratio;
  have.shear_correction = k.shear_correction;
  // The survey integrators' time step is in seconds, not scale-free: only
  // the static solver's poses are similar.
  if (k.time_step != 0 || have.poisson_ratio != want.poisson_ratio ||
      have.shear_correction != want.shear_correction)
    return 0;
  if (!close(k.sheet.height / k.sheet.width, o.sheet.height / o.sheet.width, kSimilarAspect) ||
      !close(gravity_number(k.sheet, have) / k.stiffness_scale,
             gravity_number(o.sheet, want) / o.stiffness_scale, kSimilarNumbers) ||
      !close(membrane_ratio(k.sheet, have), membrane_ratio(o.sheet, want), kSimilarNumbers))
    return 0;
  return o.sheet.width / k.sheet.width;
}

namespace {}  // namespace

CacheStore::CacheStore(fs::path dir, const Log& log, std::string_view version)
    : dir_(std::move(dir)),
      version_(version.empty() ? std::string(pageturn_version()) : std::string(version)),
      log_(log) {
  if (dir_.empty()) return;
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) {
    if (log) log("turn cache: '" + dir_.string() + "' is not a directory; nothing is cached");
    return;
  }
  std::vector<fs::path> paths;
  try {
    for (const auto& entry : fs::directory_iterator(dir_, ec))
      if (entry.path().extension() == cache::kFileExtension) paths.push_back(entry.path());
  } catch (const fs::filesystem_error& e) {
    // An entry the listing cannot step past: serve what was listed before it.
    if (log) log("turn cache: listing '" + dir_.string() + "' stopped: " + e.what());
  }
  if (ec && log) log("turn cache: cannot list '" + dir_.string() + "': " + ec.message());
  std::sort(paths.begin(), paths.end());
  for (const auto& path : paths) {
    try {
      tables_.push_back(open_checked(path));
    } catch (const InvalidInput& e) {
      refused_.push_back({path, e.what()});
      if (log) log("turn cache: refusing '" + path.string() + "': " + e.what());
    }
  }
}

std::shared_ptr<const CacheTable> CacheStore::open_checked(const fs::path& path) const {
  auto table = CacheTable::open(path);
  // The key this build would make for the same settings: refuses stale files
  // (another version, stock constants, solver or tolerance).
  const cache::CacheKey& k = table->key();
  const auto instance = pageturn::make_model(k.model, cache::model_options(k));
  const cache::CacheKey expected =
      cache::make_key(k.model, cache::model_options(k), k.lattice, instance->solver(),
                      instance->tolerance(), version_);
  const std::string diff = cache::key_difference(k, expected);
  if (!diff.empty()) throw cache::CacheFileError(cache::Damage::wrong_key, "stale cache: " + diff);
  if (log_)
    log_("turn cache: serving " + k.model + " from '" + path.string() + "' (" +
         std::to_string(table->bytes()) + " bytes)" +
         (table->file().unconverged_count() > 0
              ? "; warning: " + std::to_string(table->file().unconverged_count()) + " of " +
                    std::to_string(k.lattice.point_count()) +
                    " lattice poses did not converge and hold a neighbour's pose"
              : std::string()));
  return table;
}

void CacheStore::add(const fs::path& path) const {
  {
    const std::shared_lock lock(mutex_);
    for (const auto& t : tables_)
      if (t->path() == path) return;
  }
  std::shared_ptr<const CacheTable> table;
  try {
    table = open_checked(path);
  } catch (const InvalidInput& e) {
    if (log_) log_("turn cache: refusing '" + path.string() + "': " + e.what());
    throw;
  }
  const std::unique_lock lock(mutex_);
  for (const auto& t : tables_)
    if (t->path() == path) return;
  tables_.push_back(std::move(table));
}

std::vector<std::shared_ptr<const CacheTable>> CacheStore::tables() const {
  const std::shared_lock lock(mutex_);
  return tables_;
}

std::shared_ptr<const CacheTable> CacheStore::find(std::string_view model,
                                                   const ModelOptions& options) const {
  const std::shared_lock lock(mutex_);
  std::shared_ptr<const CacheTable> best;
  for (const auto& t : tables_)
    if (same_settings(t->key(), model, options) &&
        (!best || t->key().lattice.point_count() > best->key().lattice.point_count()))
      best = t;
  return best;
}

std::shared_ptr<const CacheTable> CacheStore::find_any_grid(std::string_view model,
                                                            const ModelOptions& options) const {
  if (auto exact = find(model, options)) return exact;
  const std::shared_lock lock(mutex_);
  std::shared_ptr<const CacheTable> best;
  auto size = [](const cache::CacheKey& k) {
    return static_cast<long>(k.grid.vertex_count()) * k.lattice.point_count();
  };
  for (const auto& t : tables_)
    if (same_settings_but_grid(t->key(), model, options) &&
        (!best || size(t->key()) > size(best->key())))
      best = t;
  return best;
}

std::pair<std::shared_ptr<const CacheTable>, double> CacheStore::find_similar(
    std::string_view model, const ModelOptions& options) const {
  const std::shared_lock lock(mutex_);
  std::shared_ptr<const CacheTable> best;
  double best_scale = 0;
  auto rank = [&](const cache::CacheKey& k) {
    // The session's own grid first, then the most vertices × lattice points.
    return std::pair{k.grid == options.grid,
                     static_cast<long>(k.grid.vertex_count()) * k.lattice.point_count()};
  };
  for (const auto& t : tables_) {
    const double scale = similar_scale(t->key(), model, options);
    if (scale > 0 && (!best || rank(t->key()) > rank(best->key()))) {
      best = t;
      best_scale = scale;
    }
  }
  return {best, best_scale};
}

std::unique_ptr<PageModel> CacheStore::make_model(std::string_view model,
                                                  const ModelOptions& options) const {
  if (auto table = find_any_grid(model, options))
    return std::make_unique<CachedModel>(std::move(table), options.grid);
  auto [similar, scale] = find_similar(model, options);
  if (!similar) return nullptr;
  return std::make_unique<CachedModel>(std::move(similar), options, scale);
}

std::string CacheStore::precompute_command(std::string_view model,
                                           const ModelOptions& options) const {
  return pageturn::precompute_command(model, options, with_default_band(model, kDefaultLattice),
                                      dir_);
}

std::vector<std::string> CacheStore::models() const {
  const std::shared_lock lock(mutex_);
  std::vector<std::string> out;
  for (const auto& t : tables_)
    if (std::find(out.begin(), out.end(), t->key().model) == out.end())
      out.push_back(t->key().model);
  return out;
}

std::shared_ptr<const CacheStore> CacheStore::shared(const fs::path& dir, const Log& log) {
  static std::mutex mutex;
  static std::map<fs::path, std::shared_ptr<const CacheStore>> stores;
  std::lock_guard lock(mutex);
  auto& store = stores[dir];
  if (!store) store = std::make_shared<const CacheStore>(dir, log);
  return store;
}

}  // namespace pageturn::server
