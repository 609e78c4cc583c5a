#pragma once
// Scenes for routes of any length, written as scene descriptions (maps/scenes format) for the
// route tests and the planning benchmark: a straight corridor with a pillar, and a garage of
// storeys joined by ramps in side lanes (switchbacks), the floors stacked.
#include <string>

namespace planemap::testing {

/// A corridor `length_m` long and 3 m wide between 1 m walls, a 1 m square pillar in its middle;
/// query "along" from 1 m after its start to 1 m before its end, facing along it.
std::string corridorScene(double length_m);

/// `storeys` storeys 3 m apart above a ground floor, each floor `floor_length_m` × 8 m; ramps
/// (12 m, 14°) in lanes beside the floors, alternately on either side; query "up" from the
/// ground floor to the top floor.
std::string garageScene(int storeys, double floor_length_m);

}  // namespace planemap::testing
