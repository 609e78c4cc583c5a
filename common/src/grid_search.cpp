#include "planemap/common/grid_search.hpp"

#include <cmath>
#include <limits>
#include <queue>

namespace planemap {

std::vector<double> gridDistances(const PlaneGrid& g, int from, double clearance_m, std::vector<int>* parent) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(g.size(), inf);
  if (parent) parent->assign(g.size(), -1);
  if (from < 0 || static_cast<std::size_t>(from) >= g.size()) return dist;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[static_cast<std::size_t>(from)] = 0.0;
  open.emplace(0.0, from);
  const int dr[8] = {-1, 1, 0, 0, -1, -1, 1, 1}, dc[8] = {0, 0, -1, 1, -1, 1, -1, 1};
  const double step[8] = {1, 1, 1, 1, M_SQRT2, M_SQRT2, M_SQRT2, M_SQRT2};
  while (!open.empty()) {
    const auto [d, cell] = open.top();
    open.pop();
    if (d > dist[static_cast<std::size_t>(cell)]) continue;
    const int r = cell / g.cols, c = cell % g.cols;
    for (int k = 0; k < 8; ++k) {
      const int rr = r + dr[k], cc = c + dc[k];
      if (rr < 0 || cc < 0 || rr >= g.rows || cc >= g.cols) continue;
      const int n = rr * g.cols + cc;
      if (g.esdf_m[static_cast<std::size_t>(n)] < clearance_m) continue;
      const double nd = d + step[k] * g.resolution_m;
      if (nd < dist[static_cast<std::size_t>(n)]) {
        dist[static_cast<std::size_t>(n)] = nd;
        if (parent) (*parent)[static_cast<std::size_t>(n)] = cell;
        open.emplace(nd, n);
      }
    }
  }
  return dist;
}

std::vector<int> gridPath(const std::vector<int>& parent, int from, int to) {
  std::vector<int> cells;
  for (int c = to; c >= 0; c = parent[static_cast<std::size_t>(c)]) {
    cells.push_back(c);
    if (c == from) break;
  }
  if (cells.empty() || cells.back() != from) return {};
  return std::vector<int>(cells.rbegin(), cells.rend());
}

}  // namespace planemap
