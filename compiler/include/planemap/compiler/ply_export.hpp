#pragma once
// PLY exports of a map and a trajectory (binary little-endian; CloudCompare, MeshLab and
// Open3D read them). Each file is written to a temporary name and renamed.
#include <string>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/trajectory_file.hpp"

namespace planemap::compiler {

/// A triangle mesh of every plane's Safe and Interline cells (two triangles per cell, corners
/// shared), coloured by plane kind; a `plane` index per face.
Status writePlanesPly(const Map& map, const std::string& path);
/// A point per grid cell at its centre, coloured by its ESDF (obstacles dark), with the
/// value as the `esdf` scalar [m].
Status writeEsdfPly(const Map& map, const std::string& path, double esdf_max_m);
/// The plane graph: its vertices and its edges (`edge` elements with their `cost` [m]).
Status writeGraphPly(const Map& map, const std::string& path);
/// The trajectory's samples coloured by speed, with `t` [s] and `speed` [m/s] scalars, joined
/// by edges.
Status writeTrajectoryPly(const TrajectoryFile& trajectory, const std::string& path, double v_max);

}  // namespace planemap::compiler
