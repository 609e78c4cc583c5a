#include "planemap/runtime/condensed_kkt.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

namespace planemap::runtime {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

/// Rows of a triplet list grouped (CSR over the distinct columns of each row, in increasing
/// order): `begin` per row, the distinct `cols`, and for each triplet the slot it sums into.
void compress(int rows, const std::vector<int>& row, const std::vector<int>& col, std::vector<int>* begin,
              std::vector<int>* cols, std::vector<int>* slot) {
  std::vector<int> count(u(rows) + 1, 0), by_row(row.size());
  for (int r : row) ++count[u(r) + 1];
  for (int r = 0; r < rows; ++r) count[u(r) + 1] += count[u(r)];
  {
    std::vector<int> next(count.begin(), count.end() - 1);
    for (std::size_t t = 0; t < row.size(); ++t) by_row[u(next[u(row[t])]++)] = static_cast<int>(t);
  }
  begin->assign(u(rows) + 1, 0);
  cols->clear();
  slot->assign(row.size(), -1);
  for (int r = 0; r < rows; ++r) {
    auto first = by_row.begin() + count[u(r)], last = by_row.begin() + count[u(r) + 1];
    std::sort(first, last, [&](int a, int b) { return col[u(a)] != col[u(b)] ? col[u(a)] < col[u(b)] : a < b; });
    (*begin)[u(r)] = static_cast<int>(cols->size());
    for (auto it = first; it != last; ++it) {
      if (cols->size() == u((*begin)[u(r)]) || cols->back() != col[u(*it)]) cols->push_back(col[u(*it)]);
      (*slot)[u(*it)] = static_cast<int>(cols->size()) - 1;
    }
  }
  (*begin)[u(rows)] = static_cast<int>(cols->size());
}

}  // namespace

void CondensedKkt::buildGroups(const std::vector<int>& begin, const std::vector<int>& cols, int rows, Groups* g) {
  std::map<std::vector<int>, int> id;
  std::vector<int> group_of(u(rows));
  std::vector<std::vector<int>> members;
  g->cols.clear();
  g->col_begin.assign(1, 0);
  for (int r = 0; r < rows; ++r) {
    std::vector<int> key(cols.begin() + begin[u(r)], cols.begin() + begin[u(r) + 1]);
    auto [it, fresh] = id.emplace(key, static_cast<int>(members.size()));
    if (fresh) {
      members.emplace_back();
      g->cols.insert(g->cols.end(), key.begin(), key.end());
      g->col_begin.push_back(static_cast<int>(g->cols.size()));
    }
    members[u(it->second)].push_back(r);
  }
  g->row_begin.assign(1, 0);
  g->rows.clear();
  for (const std::vector<int>& m : members) {
    g->rows.insert(g->rows.end(), m.begin(), m.end());
    g->row_begin.push_back(static_cast<int>(g->rows.size()));
  }
}

void CondensedKkt::addOuterProducts(const Groups& g, const std::vector<int>& begin, const std::vector<double>& values,
                                    const std::vector<double>& weight) {
  // Per group of rows with the same columns: the rows gathered into X (R × p), then
  // B = Xᵀ diag(w) X as one small matrix product (Eigen's kernel), its upper triangle into the
  // envelope once.
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (std::size_t k = 0; k + 1 < g.col_begin.size(); ++k) {
    const int p = g.col_begin[k + 1] - g.col_begin[k];
    int R = 0;
    double* X = gather_.data();
    double* WX = gather_w_.data();
    for (int i = g.row_begin[k]; i < g.row_begin[k + 1]; ++i) {
      const int r = g.rows[u(i)];
      const double w = weight[u(r)];
      if (w == 0.0) continue;
      const double* x = &values[u(begin[u(r)])];
      for (int a = 0; a < p; ++a) X[R * p + a] = x[a], WX[R * p + a] = w * x[a];
      ++R;
    }
    if (R == 0) continue;
    Eigen::Map<const RowMat> Xm(X, R, p), WXm(WX, R, p);
    Eigen::Map<Eigen::MatrixXd> B(block_.data(), p, p);
    B.noalias() = Xm.transpose() * WXm;
    const int* at = &g.pair_at[u(g.pair_begin[k])];
    for (int a = 0, q = 0; a < p; ++a)
      for (int c = a; c < p; ++c, ++q) a_[u(at[q])] += B(c, a);
  }
}

int CondensedKkt::entryIndex(int row, int col) const {
  if (row < col) std::swap(row, col);
  return static_cast<int>(offset_[u(row)] + col - first_[u(row)]);
}

void CondensedKkt::analyse(const KktPattern& p) {
  auto check = [](const std::vector<int>& idx, int bound, const char* what) {
    for (int i : idx)
      if (i < 0 || i >= bound) throw std::invalid_argument(std::string("CondensedKkt: ") + what + " index out of range");
  };
  if (p.n < 0 || p.m_c < 0 || p.m_d < 0) throw std::invalid_argument("CondensedKkt: negative size");
  if (p.w_row.size() != p.w_col.size() || p.jc_row.size() != p.jc_col.size() || p.jd_row.size() != p.jd_col.size())
    throw std::invalid_argument("CondensedKkt: triplet rows and columns differ in length");
  if (!p.order_key.empty() && p.order_key.size() != u(p.n)) throw std::invalid_argument("CondensedKkt: order_key size");
  check(p.w_row, p.n, "W row"), check(p.w_col, p.n, "W column");
  check(p.jc_row, p.m_c, "J_c row"), check(p.jc_col, p.n, "J_c column");
  check(p.jd_row, p.m_d, "J_d row"), check(p.jd_col, p.n, "J_d column");
  pattern_ = p;
  const int n = p.n, mc = p.m_c, N = n + mc;
  compress(p.m_d, p.jd_row, p.jd_col, &jd_begin_, &jd_entries_, &jd_slot_);
  compress(p.m_c, p.jc_row, p.jc_col, &jc_begin_, &jc_entries_, &jc_slot_);

  // The order: x by key, each equality row right after the last of its variables, rows
  // without variables last.
  std::vector<int> by_key(u(n));
  std::iota(by_key.begin(), by_key.end(), 0);
  if (!p.order_key.empty())
    std::stable_sort(by_key.begin(), by_key.end(), [&](int a, int b) { return p.order_key[u(a)] < p.order_key[u(b)]; });
  std::vector<int> rank(u(n));
  for (int i = 0; i < n; ++i) rank[u(by_key[u(i)])] = i;
  std::vector<std::vector<int>> rows_after(u(n) + 1);
  for (int r = 0; r < mc; ++r) {
    int last = -1;
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e) last = std::max(last, rank[u(jc_entries_[u(e)])]);
    rows_after[last < 0 ? u(n) : u(last)].push_back(r);
  }
  pos_x_.assign(u(n), 0);
  pos_c_.assign(u(mc), 0);
  int next = 0;
  for (int i = 0; i <= n; ++i) {
    if (i < n) pos_x_[u(by_key[u(i)])] = next++;
    for (int r : rows_after[u(i)]) pos_c_[u(r)] = next++;
  }

  jd_pos_.resize(jd_entries_.size());
  for (std::size_t e = 0; e < jd_entries_.size(); ++e) jd_pos_[e] = pos_x_[u(jd_entries_[e])];
  jc_pos_.resize(jc_entries_.size());
  for (std::size_t e = 0; e < jc_entries_.size(); ++e) jc_pos_[e] = pos_x_[u(jc_entries_[e])];

  // The envelope: each row from its first nonzero (lower triangle) to its diagonal.
  first_.resize(u(N));
  std::iota(first_.begin(), first_.end(), 0);
  auto touch = [&](int a, int b) {
    if (a < b) std::swap(a, b);
    first_[u(a)] = std::min(first_[u(a)], b);
  };
  for (std::size_t t = 0; t < p.w_row.size(); ++t) touch(pos_x_[u(p.w_row[t])], pos_x_[u(p.w_col[t])]);
  buildGroups(jd_begin_, jd_entries_, p.m_d, &jd_groups_);
  buildGroups(jc_begin_, jc_entries_, mc, &jc_groups_);
  for (const Groups* g : {&jd_groups_, &jc_groups_})
    for (std::size_t k = 0; k + 1 < g->col_begin.size(); ++k)
      for (int a = g->col_begin[k]; a < g->col_begin[k + 1]; ++a)
        for (int b = a; b < g->col_begin[k + 1]; ++b) touch(pos_x_[u(g->cols[u(a)])], pos_x_[u(g->cols[u(b)])]);
  for (int r = 0; r < mc; ++r)
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e) touch(pos_c_[u(r)], pos_x_[u(jc_entries_[u(e)])]);
  offset_.assign(u(N) + 1, 0);
  for (int r = 0; r < N; ++r) offset_[u(r) + 1] = offset_[u(r)] + (r - first_[u(r)] + 1);
  const std::size_t size = static_cast<std::size_t>(offset_[u(N)]);
  a_.assign(size, 0.0);
  l_.assign(size, 0.0);

  // Scatter maps.
  w_at_.resize(p.w_row.size());
  for (std::size_t t = 0; t < p.w_row.size(); ++t) w_at_[t] = entryIndex(pos_x_[u(p.w_row[t])], pos_x_[u(p.w_col[t])]);
  diag_x_.resize(u(n));
  for (int i = 0; i < n; ++i) diag_x_[u(i)] = entryIndex(pos_x_[u(i)], pos_x_[u(i)]);
  diag_c_.resize(u(mc));
  for (int r = 0; r < mc; ++r) diag_c_[u(r)] = entryIndex(pos_c_[u(r)], pos_c_[u(r)]);
  std::size_t most = 0, most_rows = 0;
  for (Groups* g : {&jd_groups_, &jc_groups_}) {
    g->pair_at.clear();
    g->pair_begin.assign(1, 0);
    for (std::size_t k = 0; k + 1 < g->col_begin.size(); ++k) {
      for (int a = g->col_begin[k]; a < g->col_begin[k + 1]; ++a)
        for (int b = a; b < g->col_begin[k + 1]; ++b)
          g->pair_at.push_back(entryIndex(pos_x_[u(g->cols[u(a)])], pos_x_[u(g->cols[u(b)])]));
      g->pair_begin.push_back(static_cast<int>(g->pair_at.size()));
      const std::size_t cols = static_cast<std::size_t>(g->col_begin[k + 1] - g->col_begin[k]);
      most = std::max(most, cols);
      most_rows = std::max(most_rows, cols * static_cast<std::size_t>(g->row_begin[k + 1] - g->row_begin[k]));
    }
  }
  block_.assign(most * most, 0.0);
  gather_.assign(most_rows, 0.0);
  gather_w_.assign(most_rows, 0.0);
  jc_at_.resize(jc_entries_.size());
  for (int r = 0; r < mc; ++r)
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e)
      jc_at_[u(e)] = entryIndex(pos_c_[u(r)], pos_x_[u(jc_entries_[u(e)])]);

  d_.assign(u(N), 0.0);
  row_max_.assign(u(N), 0.0);
  row_sum_.assign(u(N), 0.0);
  work_.assign(u(N), 0.0);
  rhs_.assign(u(N), 0.0);
  z_.assign(u(N), 0.0);
  res_.assign(u(N), 0.0);
  delta_.assign(u(N), 0.0);
  sigma_.assign(u(p.m_d), 0.0);
  tau_.assign(u(p.m_d), 0.0);
  e_d_.assign(u(p.m_d), 0.0);
  ec_.assign(u(mc), 0.0);
  kappa_.assign(u(mc), 0.0);
  jc_v_.assign(jc_entries_.size(), 0.0);
  jd_v_.assign(jd_entries_.size(), 0.0);
  jdx_.assign(u(p.m_d), 0.0);
  neg_d_ = 0;
}

bool CondensedKkt::setW(const std::vector<int>& w_row, const std::vector<int>& w_col) {
  if (w_row.size() != w_col.size()) return false;
  std::vector<int> at(w_row.size());
  for (std::size_t t = 0; t < w_row.size(); ++t) {
    if (w_row[t] < 0 || w_row[t] >= pattern_.n || w_col[t] < 0 || w_col[t] >= pattern_.n) return false;
    int a = pos_x_[u(w_row[t])], b = pos_x_[u(w_col[t])];
    if (a < b) std::swap(a, b);
    if (b < first_[u(a)]) return false;  // outside the envelope
    at[t] = entryIndex(a, b);
  }
  w_at_ = std::move(at);
  pattern_.w_row = w_row;
  pattern_.w_col = w_col;
  return true;
}

CondensedKkt::Factor CondensedKkt::factor(const KktValues& v) {
  const KktPattern& p = pattern_;
  const int n = p.n, mc = p.m_c, N = n + mc;
  std::fill(a_.begin(), a_.end(), 0.0);
  if (v.w && v.w_factor != 0.0)
    for (std::size_t t = 0; t < w_at_.size(); ++t) a_[u(w_at_[t])] += v.w_factor * v.w[t];
  for (int i = 0; i < n; ++i) a_[u(diag_x_[u(i)])] += (v.d_x ? v.d_x[i] : 0.0) + v.delta_x;
  // The inequality rows with their slacks, eliminated.
  std::fill(jd_v_.begin(), jd_v_.end(), 0.0);
  if (v.jd)
    for (std::size_t t = 0; t < jd_slot_.size(); ++t) jd_v_[u(jd_slot_[t])] += v.jd[t];
  for (int r = 0; r < p.m_d; ++r) {
    const double sig = (v.d_s ? v.d_s[r] : 0.0) + v.delta_s;
    const double e = (v.d_d ? v.d_d[r] : 0.0) - v.delta_d;
    const double den = 1.0 - sig * e;
    if (!(sig >= 0.0) || !(den > 0.0) || !std::isfinite(sig) || !std::isfinite(e)) return Factor::kBadValues;
    tau_[u(r)] = 1.0 / den;
    sigma_[u(r)] = sig / den;
    e_d_[u(r)] = e;
  }
  addOuterProducts(jd_groups_, jd_begin_, jd_v_, sigma_);
  // The congruence's weight from the typical (median) scales of H's diagonal and of J_c's rows,
  // capped so that 1 + α E_c stays ≥ 1/2 (the restoration phase's E_c is not small): a large α
  // makes the equality rows' pivots cancel.
  std::fill(jc_v_.begin(), jc_v_.end(), 0.0);
  if (v.jc)
    for (std::size_t t = 0; t < jc_slot_.size(); ++t) jc_v_[u(jc_slot_[t])] += v.jc[t];
  auto median = [](double* first, double* last) {
    if (first == last) return 0.0;
    double* mid = first + (last - first) / 2;
    std::nth_element(first, mid, last);
    return *mid;
  };
  int nh = 0;
  for (int i = 0; i < n; ++i) {
    const double h = std::abs(a_[u(diag_x_[u(i)])]);
    if (h > 0.0) work_[u(nh++)] = h;
  }
  const double h_typ = median(work_.data(), work_.data() + nh);
  int nj = 0;
  double e_max = 0.0;
  for (int r = 0; r < mc; ++r) {
    double s = 0.0;
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e) s += jc_v_[u(e)] * jc_v_[u(e)];
    if (s > 0.0) work_[u(nj++)] = s;
    e_max = std::max(e_max, std::abs((v.d_c ? v.d_c[r] : 0.0) - v.delta_c));
  }
  const double j_typ = median(work_.data(), work_.data() + nj);
  alpha_ = j_typ > 0.0 ? config_.congruence_weight * (h_typ > 0.0 ? h_typ : 1.0) / j_typ : 0.0;
  if (e_max > 0.0) alpha_ = std::min(alpha_, 0.5 / e_max);
  for (int r = 0; r < mc; ++r) {
    const double e = (v.d_c ? v.d_c[r] : 0.0) - v.delta_c;
    ec_[u(r)] = e;
    kappa_[u(r)] = 2.0 * alpha_ + alpha_ * alpha_ * e;
    const double k1 = 1.0 + alpha_ * e;
    for (int a = jc_begin_[u(r)]; a < jc_begin_[u(r) + 1]; ++a) a_[u(jc_at_[u(a)])] += k1 * jc_v_[u(a)];
    a_[u(diag_c_[u(r)])] += e;
  }
  addOuterProducts(jc_groups_, jc_begin_, jc_v_, kappa_);
  // Row scales (for the pivot test and the residual's norm).
  std::fill(row_max_.begin(), row_max_.end(), 0.0);
  std::fill(row_sum_.begin(), row_sum_.end(), 0.0);
  for (int r = 0; r < N; ++r) {
    const double* row = &a_[static_cast<std::size_t>(offset_[u(r)])];
    for (int j = first_[u(r)]; j <= r; ++j) {
      const double m = std::abs(row[j - first_[u(r)]]);
      if (!std::isfinite(m)) return Factor::kBadValues;
      row_max_[u(r)] = std::max(row_max_[u(r)], m);
      row_sum_[u(r)] += m;
      if (j != r) row_max_[u(j)] = std::max(row_max_[u(j)], m), row_sum_[u(j)] += m;
    }
  }
  a_norm_ = N > 0 ? *std::max_element(row_sum_.begin(), row_sum_.end()) : 0.0;

  // L D Lᵀ, row by row: l(r, j) = (a(r, j) − Σ_k l(r, k) d_k l(j, k)) / d_j over the envelope.
  l_ = a_;
  neg_d_ = 0;
  for (int r = 0; r < N; ++r) {
    const int f = first_[u(r)];
    double* row = &l_[static_cast<std::size_t>(offset_[u(r)])];
    double* ud = work_.data();  // ud[k] = l(r, k) d_k for k < j
    for (int j = f; j < r; ++j) {
      const int fj = first_[u(j)], k0 = std::max(f, fj);
      const double* rowj = &l_[static_cast<std::size_t>(offset_[u(j)])];
      double s = row[j - f];
      for (int k = k0; k < j; ++k) s -= ud[k] * rowj[k - fj];
      ud[j] = s;
      row[j - f] = s / d_[u(j)];
    }
    double dr = row[r - f];
    for (int k = f; k < r; ++k) dr -= ud[k] * row[k - f];
    row[r - f] = 1.0;
    if (!std::isfinite(dr) || std::abs(dr) <= config_.pivot_tolerance * row_max_[u(r)] || dr == 0.0) {
      return Factor::kZeroPivot;
    }
    d_[u(r)] = dr;
    if (dr < 0.0) ++neg_d_;
  }
  return Factor::kOk;
}

void CondensedKkt::multiply(const std::vector<double>& z, std::vector<double>* out) const {
  const int N = rows();
  std::fill(out->begin(), out->end(), 0.0);
  for (int r = 0; r < N; ++r) {
    const int f = first_[u(r)];
    const double* row = &a_[static_cast<std::size_t>(offset_[u(r)])];
    double s = row[r - f] * z[u(r)];
    const double zr = z[u(r)];
    for (int j = f; j < r; ++j) {
      s += row[j - f] * z[u(j)];
      (*out)[u(j)] += row[j - f] * zr;
    }
    (*out)[u(r)] += s;
  }
}

void CondensedKkt::backsolve(std::vector<double>* zp) const {
  std::vector<double>& z = *zp;
  const int N = rows();
  for (int r = 0; r < N; ++r) {  // L y = b
    const int f = first_[u(r)];
    const double* row = &l_[static_cast<std::size_t>(offset_[u(r)])];
    double s = z[u(r)];
    for (int j = f; j < r; ++j) s -= row[j - f] * z[u(j)];
    z[u(r)] = s;
  }
  for (int r = 0; r < N; ++r) z[u(r)] /= d_[u(r)];
  for (int r = N - 1; r >= 0; --r) {  // Lᵀ x = y
    const int f = first_[u(r)];
    const double* row = &l_[static_cast<std::size_t>(offset_[u(r)])];
    const double zr = z[u(r)];
    for (int j = f; j < r; ++j) z[u(j)] -= row[j - f] * zr;
  }
}

bool CondensedKkt::solve(const double* r_x, const double* r_s, const double* r_c, const double* r_d, double* x,
                         double* s, double* c, double* d) {
  const KktPattern& p = pattern_;
  const int n = p.n, mc = p.m_c, N = n + mc;
  // The condensed, transformed right-hand side Tᵀ r̃.
  for (int i = 0; i < n; ++i) rhs_[u(pos_x_[u(i)])] = r_x[i];
  for (int r = 0; r < p.m_d; ++r) {
    const double coef = sigma_[u(r)] * r_d[r] + tau_[u(r)] * r_s[r];
    for (int e = jd_begin_[u(r)]; e < jd_begin_[u(r) + 1]; ++e) rhs_[u(jd_pos_[u(e)])] += jd_v_[u(e)] * coef;
  }
  for (int r = 0; r < mc; ++r) {
    rhs_[u(pos_c_[u(r)])] = r_c[r];
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e)
      rhs_[u(jc_pos_[u(e)])] += alpha_ * jc_v_[u(e)] * r_c[r];
  }
  z_ = rhs_;
  backsolve(&z_);
  auto residual = [&]() {
    multiply(z_, &res_);
    double rn = 0.0, zn = 0.0, bn = 0.0;
    for (int r = 0; r < N; ++r) {
      res_[u(r)] = rhs_[u(r)] - res_[u(r)];
      rn = std::max(rn, std::abs(res_[u(r)]));
      zn = std::max(zn, std::abs(z_[u(r)]));
      bn = std::max(bn, std::abs(rhs_[u(r)]));
    }
    const double scale = a_norm_ * zn + bn;
    return scale > 0.0 ? rn / scale : 0.0;
  };
  last_residual_ = residual();
  bool accurate = std::isfinite(last_residual_) && last_residual_ <= config_.refine_tolerance;
  if (!accurate && std::isfinite(last_residual_)) {
    delta_ = res_;
    backsolve(&delta_);
    for (int r = 0; r < N; ++r) z_[u(r)] += delta_[u(r)];
    ++refinements_;
    last_residual_ = residual();
    accurate = std::isfinite(last_residual_) && last_residual_ <= config_.refine_tolerance;
  }
  // Back to the augmented system's unknowns: x = w_x, c = w_c + α J_c x, then d and s.
  for (int r = 0; r < p.m_d; ++r) {
    double jx = 0.0;
    for (int e = jd_begin_[u(r)]; e < jd_begin_[u(r) + 1]; ++e) jx += jd_v_[u(e)] * z_[u(jd_pos_[u(e)])];
    jdx_[u(r)] = jx;
  }
  for (int r = 0; r < p.m_d; ++r) {
    const double dd = sigma_[u(r)] * (jdx_[u(r)] - r_d[r]) - tau_[u(r)] * r_s[r];
    const double ss = jdx_[u(r)] + e_d_[u(r)] * dd - r_d[r];
    d[r] = dd;
    s[r] = ss;
  }
  for (int r = 0; r < mc; ++r) {
    double jx = 0.0;
    for (int e = jc_begin_[u(r)]; e < jc_begin_[u(r) + 1]; ++e) jx += jc_v_[u(e)] * z_[u(jc_pos_[u(e)])];
    c[r] = z_[u(pos_c_[u(r)])] + alpha_ * jx;
  }
  for (int i = 0; i < n; ++i) x[i] = z_[u(pos_x_[u(i)])];
  return accurate;
}

}  // namespace planemap::runtime
