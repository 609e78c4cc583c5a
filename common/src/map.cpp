#include "planemap/common/map.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace planemap {

const char* toString(PlaneKind kind) {
  switch (kind) {
    case PlaneKind::kFloor: return "floor";
    case PlaneKind::kRamp: return "ramp";
    case PlaneKind::kStair: return "stair";
  }
  return "unknown";
}

bool parsePlaneKind(const std::string& text, PlaneKind* kind) {
  if (text == "floor") *kind = PlaneKind::kFloor;
  else if (text == "ramp") *kind = PlaneKind::kRamp;
  else if (text == "stair") *kind = PlaneKind::kStair;
  else return false;
  return true;
}

const char* toString(JoinStatus status) {
  switch (status) {
    case JoinStatus::kJoined: return "joined";
    case JoinStatus::kTooSteep: return "too steep";
    case JoinStatus::kBlocked: return "line blocked";
    case JoinStatus::kTooNarrow: return "robot does not fit";
    case JoinStatus::kPlanesPart: return "planes part";
  }
  return "?";
}

const char* toString(CellState state) {
  switch (state) {
    case CellState::kUnknown: return "unknown";
    case CellState::kSafe: return "safe";
    case CellState::kInterline: return "interline";
    case CellState::kOverlap: return "overlap";
    case CellState::kBoundary: return "boundary";
    case CellState::kOccupied: return "occupied";
  }
  return "invalid";
}

bool PlaneGrid::cellOf(const Vec2& p, int* row, int* col) const {
  const double fc = std::floor((p.x() - origin_m.x()) / resolution_m);
  const double fr = std::floor((p.y() - origin_m.y()) / resolution_m);
  if (!(fc >= 0 && fr >= 0 && fc < cols && fr < rows)) return false;
  *col = static_cast<int>(fc);
  *row = static_cast<int>(fr);
  return true;
}

}  // namespace planemap
