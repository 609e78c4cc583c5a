#include "planemap/common/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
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

double gridShortestPath(const PlaneGrid& g, int from, int to, double clearance_m, std::vector<int>* cells,
                        const std::function<bool()>& stop) {
  const double inf = std::numeric_limits<double>::infinity();
  if (cells) cells->clear();
  if (from < 0 || to < 0 || static_cast<std::size_t>(from) >= g.size() || static_cast<std::size_t>(to) >= g.size()) return inf;
  // Per-thread workspace, reset only where this search touched it.
  struct Workspace {
    std::vector<double> dist;
    std::vector<int> parent;
    std::vector<char> settled;
    std::vector<int> touched;
  };
  thread_local Workspace ws;
  if (ws.dist.size() < g.size()) {
    ws.dist.assign(g.size(), inf);
    ws.parent.assign(g.size(), -1);
    ws.settled.assign(g.size(), 0);
  }
  const int gr = to / g.cols, gc = to % g.cols;
  auto heuristic = [&](int cell) {
    const int ar = std::abs(cell / g.cols - gr), ac = std::abs(cell % g.cols - gc);
    return g.resolution_m * (std::max(ar, ac) + (M_SQRT2 - 1.0) * std::min(ar, ac));
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto touch = [&](int cell) {
    if (ws.dist[static_cast<std::size_t>(cell)] == inf && !ws.settled[static_cast<std::size_t>(cell)]) ws.touched.push_back(cell);
  };
  touch(from);
  ws.dist[static_cast<std::size_t>(from)] = 0.0;
  open.emplace(heuristic(from), from);
  const int dr[8] = {-1, 1, 0, 0, -1, -1, 1, 1}, dc[8] = {0, 0, -1, 1, -1, 1, -1, 1};
  const double step[8] = {1, 1, 1, 1, M_SQRT2, M_SQRT2, M_SQRT2, M_SQRT2};
  double result = inf;
  int expansions = 0;
  while (!open.empty()) {
    if (stop && ++expansions % kGridSearchStopInterval == 0 && stop()) break;
    const int cell = open.top().second;
    open.pop();
    if (ws.settled[static_cast<std::size_t>(cell)]) continue;
    ws.settled[static_cast<std::size_t>(cell)] = 1;
    const double d = ws.dist[static_cast<std::size_t>(cell)];
    if (cell == to) {
      result = d;
      break;
    }
    const int r = cell / g.cols, c = cell % g.cols;
    for (int k = 0; k < 8; ++k) {
      const int rr = r + dr[k], cc = c + dc[k];
      if (rr < 0 || cc < 0 || rr >= g.rows || cc >= g.cols) continue;
      const int n = rr * g.cols + cc;
      if ((g.esdf_m[static_cast<std::size_t>(n)] < clearance_m && n != to) || ws.settled[static_cast<std::size_t>(n)]) continue;
      const double nd = d + step[k] * g.resolution_m;
      if (nd < ws.dist[static_cast<std::size_t>(n)]) {
        touch(n);
        ws.dist[static_cast<std::size_t>(n)] = nd;
        ws.parent[static_cast<std::size_t>(n)] = cell;
        open.emplace(nd + heuristic(n), n);
      }
    }
  }
  if (cells && result < inf) {
    for (int c = to; c >= 0; c = c == from ? -1 : ws.parent[static_cast<std::size_t>(c)]) cells->push_back(c);
    std::reverse(cells->begin(), cells->end());
  }
  for (int c : ws.touched) {
    ws.dist[static_cast<std::size_t>(c)] = inf;
    ws.parent[static_cast<std::size_t>(c)] = -1;
    ws.settled[static_cast<std::size_t>(c)] = 0;
  }
  ws.touched.clear();
  return result;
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
