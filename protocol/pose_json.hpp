#pragma once
/// @file The JSON and OBJ forms of a pose written by `pageturn solve`
/// (README, "Command line"). nlohmann::json stays out of this header.

#include <ostream>
#include <string>
#include <string_view>

#include "models/core/model.hpp"
#include "models/core/pose.hpp"

namespace pageturn {

/// What `pageturn solve` reports beside the pose itself.
struct SolveReport {
  std::string_view model;
  const ModelOptions* options = nullptr;
  double seconds = 0;  ///< wall time of the pose computation
};

/// The JSON object README, "Command line" describes: model, page {width,height},
/// grid [nx,ny], paper {name,E,nu,thickness,grammage} (SI), target [x,y,z],
/// vertices [[x,y,z]…] (grid models) or polygons [{side, points, uv}…] (peel2d),
/// crease, progress, iterations, seconds. Numbers are written with enough digits to
/// round-trip.
std::string pose_to_json(const Pose& pose, const SolveReport& report);

/// Wavefront OBJ with `v`, `vt` and faces for both sides of the sheet (the back
/// side's faces reversed), or one face per polygon for peel2d.
void write_obj(std::ostream& out, const Pose& pose, const SolveReport& report);

}  // namespace pageturn
