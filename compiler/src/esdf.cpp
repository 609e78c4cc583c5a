// Stage UpdateESDF: exact signed Euclidean distance transform (Felzenszwalb & Huttenlocher's
// separable lower-envelope algorithm), obstacles = Unknown, Occupied and Boundary cells.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

constexpr double kInf = 1e20;

/// 1D squared distance transform of f (n samples) into d: the lower envelope of the
/// parabolas (q - p)^2 + f[p]. v holds the envelope's parabolas, z their boundaries.
void edt1d(const double* f, int n, double* d, std::vector<int>& v, std::vector<double>& z) {
  auto meet = [&](int q, int p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p); };
  std::size_t k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) {  // z[0] = -inf ends the loop
      --k;
      s = meet(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const int p = v[k];
    d[q] = double(q - p) * (q - p) + f[p];
  }
}

/// Squared distance (in cells) from each cell to the nearest cell where `source` is true.
std::vector<double> squaredDistance(const std::vector<bool>& source, int rows, int cols) {
  std::vector<double> g(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = source[i] ? 0.0 : kInf;
  const int n = std::max(rows, cols);
  std::vector<double> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n));
  std::vector<int> v(static_cast<std::size_t>(n));
  std::vector<double> z(static_cast<std::size_t>(n) + 1);
  for (int c = 0; c < cols; ++c) {  // columns
    for (int r = 0; r < rows; ++r) f[static_cast<std::size_t>(r)] = g[static_cast<std::size_t>(r) * cols + c];
    edt1d(f.data(), rows, d.data(), v, z);
    for (int r = 0; r < rows; ++r) g[static_cast<std::size_t>(r) * cols + c] = d[static_cast<std::size_t>(r)];
  }
  for (int r = 0; r < rows; ++r) {  // rows
    double* row = g.data() + static_cast<std::size_t>(r) * cols;
    std::copy(row, row + cols, f.begin());
    edt1d(f.data(), cols, d.data(), v, z);
    std::copy(d.begin(), d.begin() + cols, row);
  }
  return g;
}

}  // namespace

void computeEsdf(PlaneGrid* grid) {
  const std::size_t n = grid->size();
  std::vector<bool> obstacle(n), free(n);
  bool any_obstacle = false, any_free = false;
  for (std::size_t i = 0; i < n; ++i) {
    obstacle[i] = isObstacle(static_cast<CellState>(grid->states[i]));
    free[i] = !obstacle[i];
    any_obstacle |= obstacle[i];
    any_free |= free[i];
  }
  // With no obstacle at all, the distance is bounded by the grid's diagonal.
  const double cap = std::hypot(grid->rows, grid->cols) * grid->resolution_m;
  const std::vector<double> to_obstacle = any_obstacle ? squaredDistance(obstacle, grid->rows, grid->cols) : std::vector<double>();
  const std::vector<double> to_free = any_free ? squaredDistance(free, grid->rows, grid->cols) : std::vector<double>();
  grid->esdf_m.assign(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    double d;
    if (obstacle[i]) d = any_free ? -std::sqrt(to_free[i]) * grid->resolution_m : -cap;
    else d = any_obstacle ? std::sqrt(to_obstacle[i]) * grid->resolution_m : cap;
    grid->esdf_m[i] = static_cast<float>(std::clamp(d, -cap, cap));
  }
}

}  // namespace planemap::compiler
