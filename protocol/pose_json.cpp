#include "protocol/pose_json.hpp"

#include <nlohmann/json.hpp>
#include "models/registry.hpp"

namespace pageturn {

namespace {

using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

const char* side_name(Side s) {
  switch (s) {
    case Side::front: return "front";
    case Side::back: return "back";
    case Side::beneath: return "beneath";
  }
  return "front";
}

}  // namespace

std::string pose_to_json(const Pose& pose, const SolveReport& report) {
  const ModelOptions& o = *report.options;
  const PaperStock& stock = paper_stock(o.paper);
  json j;
  j["model"] = report.model;
  j["page"] = {{"width", o.sheet.width}, {"height", o.sheet.height}};
  j["grid"] = json::array({pose.grid.nx, pose.grid.ny});
  // The grid the model was solved on, when it is not the output's (resample.hpp).
  if (const Grid g = solved_grid(report.model, o); g != o.grid)
    j["physics_grid"] = json::array({g.nx, g.ny});
  j["paper"] = {{"name", stock.name},
                {"E", stock.youngs_modulus},
                {"nu", stock.poisson_ratio},
                {"thickness", stock.thickness},
                {"grammage", stock.grammage}};
  j["target"] = vec(pose.target.book(o.sheet));
  j["corner"] = pose.target.corner == Corner::top ? "top" : "bottom";
  j["mapped"] = pose.target.mapped;
  if (pose.kind == PoseKind::grid) {
    json v = json::array();
    for (const auto& p : pose.vertices) v.push_back(vec(p));
    j["vertices"] = std::move(v);
  } else {
    json polys = json::array();
    for (const auto& poly : pose.polygons) {
      json pts = json::array(), uv = json::array();
      for (const auto& p : poly.points) pts.push_back(vec(p));
      for (const auto& t : poly.uv) uv.push_back(json::array({t.x, t.y}));
      polys.push_back({{"side", side_name(poly.side)}, {"points", pts}, {"uv", uv}});
    }
    j["polygons"] = std::move(polys);
  }
  if (pose.crease.present) {
    j["crease"] = {{"from", json::array({pose.crease.from.x, pose.crease.from.y})},
                   {"to", json::array({pose.crease.to.x, pose.crease.to.y})}};
  } else {
    j["crease"] = nullptr;
  }
  j["progress"] = pose.progress;
  j["iterations"] = pose.iterations;
  j["seconds"] = report.seconds;
  return j.dump();
}

void write_obj(std::ostream& out, const Pose& pose, const SolveReport& report) {
  out.precision(17);
  out << "# pageturn " << report.model << " pose\n";
  if (pose.kind == PoseKind::grid) {
    const Grid& g = pose.grid;
    for (const auto& p : pose.vertices) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec2 t = texcoord(g, i, j);
        out << "vt " << t.x << ' ' << t.y << '\n';
      }
    // OBJ indices are 1-based; v and vt share the grid index.
    for (Side side : {Side::front, Side::back}) {
      out << "g " << (side == Side::front ? "front" : "back") << '\n';
      for (const auto& t : grid_triangles(g, side)) {
        out << 'f';
        for (int k : t) out << ' ' << k + 1 << '/' << k + 1;
        out << '\n';
      }
    }
    return;
  }
  int base = 1;
  for (const auto& poly : pose.polygons) {
    for (const auto& p : poly.points) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (const auto& t : poly.uv) out << "vt " << t.x << ' ' << t.y << '\n';
    out << "g "
        << (poly.side == Side::front  ? "front"
            : poly.side == Side::back ? "back"
                                      : "beneath")
        << "\nf";
    for (std::size_t k = 0; k < poly.points.size(); ++k)
      out << ' ' << base + static_cast<int>(k) << '/' << base + static_cast<int>(k);
    out << '\n';
    base += static_cast<int>(poly.points.size());
  }
}

}  // namespace pageturn
