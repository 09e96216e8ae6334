#include "solve/gauss_newton.h"

#include <ceres/loss_function.h>
#include <glog/logging.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "common/angles.h"
#include "solve/factors/dense_prior_factor.h"
#include "solve/factors/edge_factor.h"
#include "solve/factors/robust_correction.h"
#include "solve/huge_page_allocator.h"
#include "solve/sparse_cholesky.h"

namespace pgloc {
namespace {

using Clock = std::chrono::steady_clock;

long MinorPageFaults() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

}  // namespace

namespace {

// One residual block: a cost function of lib/solve/factors/ (the same
// objects a Ceres problem holds) on up to three nodes, or on a dense prior's
// nodes. Factors are streamed at every linearisation: the measurement lives
// in the cost function, not here.
struct Factor {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  // null: plain least squares
  int num_residuals = 3;
  int num_nodes = 0;
  std::array<int, 3> nodes = {-1, -1, -1};  // not for a dense prior
  int prior = -1;                           // a dense prior: into prior_nodes
  int first_slot = 0;                       // into slots_: its pair records
  int num_pairs = 0;
  // Into node_column/node_size: per node its column in H (-1: fixed) and
  // its size, set with the slots.
  int first_node = 0;
};

// Where one pair of a factor's nodes lands in the upper triangle of H: the
// factor-local node indices (row block k, column block l) and, per scalar
// column j of l, the value index of the block's first row. 16 bytes: the
// slots are streamed at every linearisation (l's block, needed only when
// the layout changes, is kept apart in slot_column_block).
struct PairSlot {
  uint8_t k = 0, l = 0;
  // The first factor (in factor order) to reach this block of H writes it
  // instead of adding to it, so H needs no zeroing sweep before each
  // linearisation.
  bool assign = false;
  std::array<int, 3> base = {0, 0, 0};
};
static_assert(sizeof(PairSlot) == 16, "PairSlot is streamed; keep it small");

}  // namespace

struct GaussNewtonSolver::Impl {
  Impl(SolverOptions::Ordering ordering, bool fuse_forward_substitution)
      : linear(MakeSparseCholesky(ordering, fuse_forward_substitution)) {}

  void Extend(const PoseGraph& graph);
  void AddPrior(const MarginalPrior& prior);
  void AddFactor(Factor f);
  void UpdatePattern();
  void ComputeSlots(Factor* f);
  int EvaluateFactor(const Factor& f, bool jacobians);
  double Linearize(bool jacobians);
  // Factorises H for the step dx = -H^-1 gradient (the symbolic analysis
  // when the pattern changed); false when H is not positive definite. Adds
  // the symbolic and numeric times to *analyse_s, *factorize_s.
  bool Factorize(double* analyse_s, double* factorize_s);
  void SolveStep();  // dx for -gradient, into `step`
  // x += dx; false if the state became non-finite (checked on the way, not
  // in another sweep over the state).
  bool Step(const Eigen::VectorXd& dx, double* step_max);
  bool AllFinite() const;
  // Damping: adds lambda max(H_ii, 1e-6) to H's diagonal (the undamped
  // diagonal is kept, so a retry damps from it); SaveState/RestoreState
  // keep the free nodes' values across a step that may be undone.
  void Damp(double lambda);
  void SaveState();
  void RestoreState();
  void WriteBack(PoseGraph* graph) const;
  void Reload(const PoseGraph& graph);
  int FactorNode(const Factor& f, int k) const {
    return f.prior >= 0 ? prior_nodes[f.prior][k] : f.nodes[k];
  }

  // Nodes, by graph node id.
  bool have_shift = false;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<std::array<double, 3>> values;
  std::vector<bool> fixed, scalar;
  std::vector<int> block_of;  // -1: no column (fixed or not referenced)
  size_t edges_taken = 0;
  // Column blocks (free nodes) in the order they were first referenced
  // (block ids). H is stored in reverse block order, newest first: block b
  // holds the columns from block_offset[b] on. The upper triangle then
  // keeps, in block b's columns, the rows of the blocks a >= b it meets.
  std::vector<int> block_node, block_offset, block_size;
  std::vector<std::vector<int>> lower_blocks;  // sorted blocks a >= b met
  // Per block, parallel to lower_blocks: rows above that block's in the
  // column (the sizes of the newer blocks), set by the layout.
  std::vector<std::vector<int>> rows_before;
  // Per block, parallel to lower_blocks: whether a slotted factor already
  // writes that block of H (PairSlot::assign).
  std::vector<std::vector<uint8_t>> written;
  int num_columns = 0;
  // Factors.
  // The big arrays of a long drive on huge pages (huge_page_allocator.h).
  HugeVector<Factor> factors;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<std::vector<int>> prior_nodes;
  HugeVector<PairSlot> slots;
  std::vector<int> slot_column_block;       // per slot: l's block
  std::vector<int> node_column, node_size;  // per factor node, flat
  int num_residuals = 0;
  size_t factors_slotted = 0;  // factors whose slots are current
  // H's upper triangle (CSC) and the gradient, both in column order.
  std::vector<int> col_ptr = {0};
  HugeVector<int> row_index;
  HugeVector<double> values_h;  // every entry written by a PairSlot::assign
  bool pattern_changed = true;
  // The layout's blocks, and whether a pair of two of them was added since
  // (otherwise new rows only enter old columns at their top, and the old
  // factors' slots move by a known shift).
  int laid_out_blocks = 0;
  bool old_pairs_added = false;
  std::vector<int> old_col_ptr, inserted_rows;
  Eigen::VectorXd gradient;
  // Per-factor scratch: residuals and Jacobians (row-major m x size).
  std::vector<double> residual, jacobian;
  std::vector<int> jacobian_offset;
  std::vector<const double*> parameter_ptrs;
  std::vector<double*> jacobian_ptrs;
  // H's back end (sparse_cholesky.h): SparseLdl on H as stored (its
  // elimination order, newest block first), or CHOLMOD with AMD.
  std::unique_ptr<SparseCholesky> linear;
  Eigen::VectorXd rhs;  // -gradient
  Eigen::VectorXd step;
  // Damping: H's diagonal as linearised (valid while `damped`, i.e. until
  // the next Linearize with Jacobians), and the state before a step.
  std::vector<double> undamped_diagonal;
  bool damped = false;
  std::vector<std::array<double, 3>> saved_values;
};

void GaussNewtonSolver::Impl::Extend(const PoseGraph& graph) {
  const size_t first_new = values.size();
  if (!have_shift) {
    // As the Ceres builder: the first free pose node (ceres_problem.h).
    for (const Node& n : graph.nodes) {
      if (!n.fixed && n.kind != NodeKind::kBias) {
        shift = n.world_T_node.Translation();
        break;
      }
    }
    have_shift = true;
  }
  CHECK_GE(graph.nodes.size(), first_new) << "the graph shrank";
  for (size_t i = first_new; i < graph.nodes.size(); ++i) {
    const Node& n = graph.nodes[i];
    const Pose2& p = n.world_T_node;
    values.push_back(n.kind == NodeKind::kBias
                         ? std::array<double, 3>{n.value, 0.0, 0.0}
                         : std::array<double, 3>{p.x_m - shift.x(),
                                                 p.y_m - shift.y(), p.yaw_rad});
    fixed.push_back(n.fixed);
    scalar.push_back(n.kind == NodeKind::kBias);
    block_of.push_back(-1);
  }
  CHECK_GE(graph.edges.size(), edges_taken) << "the graph lost edges";
  for (; edges_taken < graph.edges.size(); ++edges_taken) {
    const Edge& e = graph.edges[edges_taken];
    // The same residual blocks as AddEdgeResidual (ceres_problem.cc).
    std::optional<EdgeFactor> edge = MakeEdgeFactor(graph, e);
    if (!edge) continue;  // both nodes fixed: nothing to optimise
    Factor f;
    f.cost = edge->cost.get();
    f.num_residuals = edge->cost->num_residuals();
    f.num_nodes = edge->num_nodes;
    f.nodes = edge->nodes;
    costs.push_back(std::move(edge->cost));
    if (edge->loss != nullptr) {
      f.loss = edge->loss.get();
      losses.push_back(std::move(edge->loss));
    }
    AddFactor(f);
  }
  UpdatePattern();
}

void GaussNewtonSolver::Impl::AddPrior(const MarginalPrior& prior) {
  if (prior.sqrt_information.rows() == 0) return;
  CHECK_EQ(prior.x0.size(), prior.dimension());
  CHECK_EQ(prior.sqrt_information.cols(), prior.dimension());
  CHECK_EQ(prior.offset.size(), prior.sqrt_information.rows());
  for (size_t k = 0; k < prior.nodes.size(); ++k) {
    const int id = prior.nodes[k];
    CHECK(id >= 0 && id < static_cast<int>(values.size()))
        << "prior on node " << id << " not taken in";
    CHECK_EQ(prior.sizes[k], scalar[id] ? 1 : 3);
  }
  // The cost function a Ceres problem gets (AddPriorResidual), on the same
  // shifted state.
  costs.push_back(std::make_unique<DensePriorFactor>(prior, shift));
  prior_nodes.push_back(prior.nodes);
  Factor f;
  f.cost = costs.back().get();
  f.prior = static_cast<int>(prior_nodes.size()) - 1;
  f.num_residuals = static_cast<int>(prior.sqrt_information.rows());
  f.num_nodes = static_cast<int>(prior.nodes.size());
  AddFactor(f);
  UpdatePattern();
}

void GaussNewtonSolver::Impl::AddFactor(Factor f) {
  num_residuals += f.num_residuals;
  // Columns for free nodes met for the first time; then the pairs.
  std::vector<int> blocks;
  for (int k = 0; k < f.num_nodes; ++k) {
    const int id = FactorNode(f, k);
    if (fixed[id]) continue;
    if (block_of[id] < 0) {
      block_of[id] = static_cast<int>(block_node.size());
      block_node.push_back(id);
      block_size.push_back(scalar[id] ? 1 : 3);
      num_columns += block_size.back();
      lower_blocks.emplace_back();
      rows_before.emplace_back();
      written.emplace_back();
    }
    blocks.push_back(block_of[id]);
  }
  for (int a : blocks) {
    for (int b : blocks) {
      if (a < b) continue;
      std::vector<int>& rows = lower_blocks[b];
      const auto it = std::lower_bound(rows.begin(), rows.end(), a);
      if (it != rows.end() && *it == a) continue;
      written[b].insert(written[b].begin() + (it - rows.begin()), 0);
      rows.insert(it, a);
      pattern_changed = true;
      if (a < laid_out_blocks) old_pairs_added = true;
    }
  }
  // Scratch for the largest factor.
  int jac_size = 0;
  for (int k = 0; k < f.num_nodes; ++k)
    jac_size += f.num_residuals * (scalar[FactorNode(f, k)] ? 1 : 3);
  if (static_cast<int>(residual.size()) < f.num_residuals)
    residual.resize(f.num_residuals);
  if (static_cast<int>(jacobian.size()) < jac_size) jacobian.resize(jac_size);
  if (static_cast<int>(jacobian_offset.size()) < f.num_nodes) {
    jacobian_offset.resize(f.num_nodes);
    parameter_ptrs.resize(f.num_nodes);
    jacobian_ptrs.resize(f.num_nodes);
  }
  factors.push_back(f);
}

void GaussNewtonSolver::Impl::UpdatePattern() {
  if (!pattern_changed && factors_slotted == factors.size()) return;
  if (pattern_changed) {
    // Every new block moves all columns: lay H out again, newest block
    // first; in block b's columns the rows of the blocks a >= b met, the
    // newest first, ending on the diagonal block.
    const int num_blocks = static_cast<int>(block_node.size());
    const int old_blocks = laid_out_blocks;
    const int delta =
        old_blocks > 0 ? num_columns - static_cast<int>(col_ptr.size() - 1) : 0;
    old_col_ptr.swap(col_ptr);
    block_offset.resize(num_blocks);
    int offset = 0;
    for (int b = num_blocks - 1; b >= 0; --b) {
      block_offset[b] = offset;
      offset += block_size[b];
    }
    col_ptr.resize(num_columns + 1);
    inserted_rows.assign(old_blocks, 0);
    int nnz = 0;
    for (int b = num_blocks - 1; b >= 0; --b) {
      const std::vector<int>& rows = lower_blocks[b];
      std::vector<int>& before = rows_before[b];
      before.resize(rows.size());
      int above = 0;  // rows of the blocks newer than rows[i]
      for (size_t i = rows.size(); i-- > 0;) {
        before[i] = above;
        above += block_size[rows[i]];
        if (b < old_blocks && rows[i] >= old_blocks)
          inserted_rows[b] += block_size[rows[i]];
      }
      // Column j of the block: the newer blocks' rows, then j + 1 of its own.
      const int first = block_offset[b];
      for (int j = 0; j < block_size[b]; ++j) {
        col_ptr[first + j] = nnz;
        nnz += above - block_size[b] + j + 1;
      }
    }
    col_ptr[num_columns] = nnz;
    row_index.resize(nnz);
    for (int b = num_blocks - 1; b >= 0; --b) {
      const std::vector<int>& rows = lower_blocks[b];
      for (int j = 0; j < block_size[b]; ++j) {
        int* out = row_index.data() + col_ptr[block_offset[b] + j];
        for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
          const int a = *it;
          const int n = a == b ? j + 1 : block_size[a];
          for (int r = 0; r < n; ++r) *out++ = block_offset[a] + r;
        }
      }
    }
    values_h.resize(row_index.size());
    gradient.resize(num_columns);
    if (old_pairs_added) {
      slots.clear();
      slot_column_block.clear();
      for (std::vector<uint8_t>& w : written) std::fill(w.begin(), w.end(), 0);
      node_column.clear();
      node_size.clear();
      factors_slotted = 0;
    } else {
      // Old blocks all moved right by delta columns, and their columns
      // gained the new blocks' rows at the top.
      for (size_t i = 0; i < slots.size(); ++i) {
        PairSlot& slot = slots[i];
        const int block = slot_column_block[i];
        const int first = block_offset[block] - delta;
        for (int j = 0; j < block_size[block]; ++j) {
          slot.base[j] += col_ptr[first + delta + j] - old_col_ptr[first + j] +
                          inserted_rows[block];
        }
      }
      for (int& c : node_column)
        if (c >= 0) c += delta;
    }
    laid_out_blocks = num_blocks;
    old_pairs_added = false;
  }
  for (; factors_slotted < factors.size(); ++factors_slotted)
    ComputeSlots(&factors[factors_slotted]);
}

void GaussNewtonSolver::Impl::ComputeSlots(Factor* f) {
  CHECK_LE(f->num_nodes, 256) << "PairSlot holds 8-bit node indices";
  f->first_slot = static_cast<int>(slots.size());
  f->num_pairs = 0;
  f->first_node = static_cast<int>(node_column.size());
  for (int k = 0; k < f->num_nodes; ++k) {
    const int id = FactorNode(*f, k);
    node_column.push_back(fixed[id] ? -1 : block_offset[block_of[id]]);
    node_size.push_back(scalar[id] ? 1 : 3);
  }
  for (int k = 0; k < f->num_nodes; ++k) {
    if (fixed[FactorNode(*f, k)]) continue;
    const int bk = block_of[FactorNode(*f, k)];
    for (int l = 0; l < f->num_nodes; ++l) {
      if (fixed[FactorNode(*f, l)]) continue;
      const int bl = block_of[FactorNode(*f, l)];
      if (bk < bl) continue;
      // Row block bk (the newer) in the columns of block bl.
      PairSlot s;
      s.k = static_cast<uint8_t>(k);
      s.l = static_cast<uint8_t>(l);
      const std::vector<int>& rows = lower_blocks[bl];
      const size_t at =
          std::lower_bound(rows.begin(), rows.end(), bk) - rows.begin();
      const int prefix = rows_before[bl][at];
      s.assign = !written[bl][at];
      written[bl][at] = 1;
      for (int j = 0; j < block_size[bl]; ++j)
        s.base[j] = col_ptr[block_offset[bl] + j] + prefix;
      slots.push_back(s);
      slot_column_block.push_back(bl);
      ++f->num_pairs;
    }
  }
}

// Residuals into `residual`; with `jacobians`, the Jacobian of every free
// node k into jacobian + jacobian_offset[k] (row-major m x size, Ceres'
// layout), by the factor's own CostFunction::Evaluate; fixed nodes get no
// Jacobian (Ceres' constant blocks).
int GaussNewtonSolver::Impl::EvaluateFactor(const Factor& f, bool jacobians) {
  const double** params = parameter_ptrs.data();
  double** jac = jacobian_ptrs.data();
  int offset = 0;
  for (int k = 0; k < f.num_nodes; ++k) {
    const int id = FactorNode(f, k);
    params[k] = values[id].data();
    if (jacobians) {
      jacobian_offset[k] = offset;
      jac[k] = fixed[id] ? nullptr : jacobian.data() + offset;
      offset += f.num_residuals * (scalar[id] ? 1 : 3);
    }
  }
  const bool ok =
      f.cost->Evaluate(params, residual.data(), jacobians ? jac : nullptr);
  CHECK(ok) << "a pose-graph factor failed to evaluate";
  return f.num_residuals;
}

namespace {

// H(row block, column block) += J_k^T J_l for one pair of a factor's nodes
// (SK, SL: their sizes; M residuals, 0 = m at run time); on a diagonal
// block only its upper triangle.
template <int SK, int SL, int M>
inline void AddPair(const double* jk, const double* jl, int m,
                    const std::array<int, 3>& base, bool diagonal, bool assign,
                    double* h) {
  const int rows_m = M > 0 ? M : m;
  for (int c = 0; c < SL; ++c) {
    double* column = h + base[c];
    const int rows = diagonal ? c + 1 : SK;
    for (int a = 0; a < rows; ++a) {
      double v = 0.0;
      for (int i = 0; i < rows_m; ++i) v += jk[i * SK + a] * jl[i * SL + c];
      // 0.0 + v is v (v is never -0.0): the same values as zeroing first.
      if (assign) {
        column[a] = v;
      } else {
        column[a] += v;
      }
    }
  }
}

// One factor's share of the gradient J^T r and of H.
template <int M>
inline void Accumulate(const Factor& f, const PairSlot* slots,
                       const int* column, const int* size, int m,
                       const double* r, const double* jacobian,
                       const int* jacobian_offset, double* h, double* g) {
  const int rows_m = M > 0 ? M : m;
  for (int k = 0; k < f.num_nodes; ++k) {
    if (column[k] < 0) continue;
    const double* j = jacobian + jacobian_offset[k];
    for (int c = 0; c < size[k]; ++c) {
      double s = 0.0;
      for (int i = 0; i < rows_m; ++i) s += j[i * size[k] + c] * r[i];
      g[column[k] + c] += s;
    }
  }
  for (int p = 0; p < f.num_pairs; ++p) {
    const PairSlot& s = slots[p];
    const double* jk = jacobian + jacobian_offset[s.k];
    const double* jl = jacobian + jacobian_offset[s.l];
    const bool diagonal = s.k == s.l;
    switch (size[s.k] * 4 + size[s.l]) {
      case 15:
        AddPair<3, 3, M>(jk, jl, m, s.base, diagonal, s.assign, h);
        break;
      case 13:
        AddPair<3, 1, M>(jk, jl, m, s.base, diagonal, s.assign, h);
        break;
      case 7:
        AddPair<1, 3, M>(jk, jl, m, s.base, diagonal, s.assign, h);
        break;
      default:
        AddPair<1, 1, M>(jk, jl, m, s.base, diagonal, s.assign, h);
        break;
    }
  }
}

}  // namespace

// The cost 1/2 sum rho(|r|^2) and, with `jacobians`, H = J^T J (upper) and
// gradient = J^T r. Robust losses as Ceres' Corrector (robust_correction.h).
double GaussNewtonSolver::Impl::Linearize(bool jacobians) {
  double cost = 0.0;
  if (jacobians) {
    gradient.setZero();
    damped = false;  // H is rewritten
  }
  for (const Factor& f : factors) {
    const int m = EvaluateFactor(f, jacobians);
    double* r = residual.data();
    double sq = 0.0;
    for (int i = 0; i < m; ++i) sq += r[i] * r[i];
    if (f.loss == nullptr) {
      cost += 0.5 * sq;
    } else {
      const RobustCorrection correction(sq, *f.loss);
      cost += correction.cost();
      if (jacobians) {
        for (int k = 0; k < f.num_nodes; ++k) {
          if (node_column[f.first_node + k] < 0) continue;
          correction.CorrectJacobian(m, node_size[f.first_node + k], r,
                                     jacobian.data() + jacobian_offset[k]);
        }
      }
      correction.CorrectResiduals(m, r);
    }
    if (!jacobians) continue;
    const PairSlot* s = slots.data() + f.first_slot;
    const int* column = node_column.data() + f.first_node;
    const int* size = node_size.data() + f.first_node;
    if (m == 3) {
      Accumulate<3>(f, s, column, size, m, r, jacobian.data(),
                    jacobian_offset.data(), values_h.data(), gradient.data());
    } else if (m == 1) {
      Accumulate<1>(f, s, column, size, m, r, jacobian.data(),
                    jacobian_offset.data(), values_h.data(), gradient.data());
    } else {
      Accumulate<0>(f, s, column, size, m, r, jacobian.data(),
                    jacobian_offset.data(), values_h.data(), gradient.data());
    }
  }
  return cost;
}

bool GaussNewtonSolver::Impl::Factorize(double* analyse_s,
                                        double* factorize_s) {
  UpperCsc h;
  h.n = num_columns;
  h.col_ptr = col_ptr.data();
  h.row_index = row_index.data();
  h.values = values_h.data();
  rhs = -gradient;
  const bool ok =
      linear->Factorize(h, pattern_changed, rhs.data(), analyse_s, factorize_s);
  pattern_changed = false;
  return ok;
}

void GaussNewtonSolver::Impl::SolveStep() {
  step.resize(num_columns);
  linear->Solve(rhs.data(), step.data());
}

bool GaussNewtonSolver::Impl::Step(const Eigen::VectorXd& dx,
                                   double* step_max) {
  *step_max = 0.0;
  bool finite = true;
  for (size_t b = 0; b < block_node.size(); ++b) {
    double* x = values[block_node[b]].data();
    const double* d = dx.data() + block_offset[b];
    if (block_size[b] == 3) {
      // Pose2Manifold::Plus.
      x[0] += d[0];
      x[1] += d[1];
      x[2] = WrapAngle(x[2] + d[2]);
    } else {
      x[0] += d[0];
    }
    for (int k = 0; k < block_size[b]; ++k) {
      *step_max = std::max(*step_max, std::abs(d[k]));
      finite = finite && std::isfinite(x[k]);
    }
  }
  return finite;
}

void GaussNewtonSolver::Impl::Damp(double lambda) {
  // In column c the upper triangle's last entry is the diagonal.
  undamped_diagonal.resize(num_columns);
  for (int c = 0; c < num_columns; ++c) {
    const int d = col_ptr[c + 1] - 1;
    DCHECK_EQ(row_index[d], c);
    if (!damped) undamped_diagonal[c] = values_h[d];
    values_h[d] =
        undamped_diagonal[c] + lambda * std::max(undamped_diagonal[c], 1e-6);
  }
  damped = true;
}

void GaussNewtonSolver::Impl::SaveState() {
  saved_values.resize(block_node.size());
  for (size_t b = 0; b < block_node.size(); ++b)
    saved_values[b] = values[block_node[b]];
}

void GaussNewtonSolver::Impl::RestoreState() {
  for (size_t b = 0; b < block_node.size(); ++b)
    values[block_node[b]] = saved_values[b];
}

bool GaussNewtonSolver::Impl::AllFinite() const {
  for (size_t b = 0; b < block_node.size(); ++b)
    for (int k = 0; k < block_size[b]; ++k)
      if (!std::isfinite(values[block_node[b]][k])) return false;
  return true;
}

void GaussNewtonSolver::Impl::WriteBack(PoseGraph* graph) const {
  for (int id : block_node) {
    Node& n = graph->nodes[id];
    const std::array<double, 3>& b = values[id];
    if (n.kind == NodeKind::kBias) {
      n.value = b[0];
    } else {
      n.world_T_node = Pose2(b[0] + shift.x(), b[1] + shift.y(), b[2]);
    }
  }
}

void GaussNewtonSolver::Impl::Reload(const PoseGraph& graph) {
  for (int id : block_node) {
    const Node& n = graph.nodes[id];
    const Pose2& p = n.world_T_node;
    values[id] = n.kind == NodeKind::kBias
                     ? std::array<double, 3>{n.value, 0.0, 0.0}
                     : std::array<double, 3>{p.x_m - shift.x(),
                                             p.y_m - shift.y(), p.yaw_rad};
  }
}

GaussNewtonSolver::GaussNewtonSolver(SolverOptions::Ordering ordering,
                                     bool fuse_forward_substitution)
    : impl_(std::make_unique<Impl>(ordering, fuse_forward_substitution)) {}

GaussNewtonSolver::~GaussNewtonSolver() = default;

void GaussNewtonSolver::Extend(const PoseGraph& graph) { impl_->Extend(graph); }

void GaussNewtonSolver::AddPrior(const MarginalPrior& prior) {
  impl_->AddPrior(prior);
}

int GaussNewtonSolver::num_parameters() const { return impl_->num_columns; }

int GaussNewtonSolver::num_residuals() const { return impl_->num_residuals; }

void GaussNewtonSolver::Linearization(Eigen::MatrixXd* h, Eigen::VectorXd* g,
                                      double* cost,
                                      std::vector<int>* column_nodes) {
  *cost = impl_->Linearize(true);
  const int n = impl_->num_columns;
  h->setZero(n, n);
  for (int c = 0; c < n; ++c) {
    for (int k = impl_->col_ptr[c]; k < impl_->col_ptr[c + 1]; ++k) {
      const int r = impl_->row_index[k];
      (*h)(r, c) = (*h)(c, r) = impl_->values_h[k];
    }
  }
  *g = impl_->gradient;
  column_nodes->assign(impl_->block_node.rbegin(), impl_->block_node.rend());
}

SolverReport GaussNewtonSolver::Solve(const SolverOptions& o,
                                      PoseGraph* graph) {
  SolverReport report;
  report.method = SolverMethodName(SolverMethod::kGaussNewton);
  std::string why;
  if (!o.IsValid(&why)) {
    report.message = "invalid solver options: " + why;
    return report;
  }
  const auto start = Clock::now();
  const long faults_at_start = MinorPageFaults();
  auto t = start;
  auto lap = [&t](double* total) {
    const auto now = Clock::now();
    *total += std::chrono::duration<double>(now - t).count();
    t = now;
  };
  Impl& s = *impl_;
  s.Extend(*graph);
  lap(&report.setup_s);
  report.num_parameters = s.num_columns;
  report.num_residuals = s.num_residuals;
  auto finish = [&](SolverTermination termination) {
    // A state that is not finite is a failure whatever the loop decided.
    if (termination != SolverTermination::kFailure && !s.AllFinite())
      termination = SolverTermination::kFailure;
    SetTermination(termination, &report);
    if (report.usable) {
      s.WriteBack(graph);
    } else {
      s.Reload(*graph);
    }
    report.time_s = std::chrono::duration<double>(Clock::now() - start).count();
    report.page_faults = MinorPageFaults() - faults_at_start;
    return report;
  };
  if (s.num_columns == 0) {
    report.message = "nothing to optimise";
    SetTermination(SolverTermination::kConvergence, &report);
    report.time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return report;
  }
  double cost = s.Linearize(true);
  lap(&report.linearize_s);
  report.initial_cost = cost;
  report.final_cost = cost;
  // Damping (SolverOptions::damping). First undamped Gauss-Newton, the
  // paper's steps, even where one raises the cost (on a long GNSS outage its
  // path climbs and then converges in a few steps, where damped steps crawl
  // along the valley). If it finds no lower cost than its best within
  // kMaxStall steps (it oscillates: a parked car's unobserved heading) or
  // the state or cost stops being finite, it goes back to its best state
  // and continues as Levenberg-Marquardt: (H + lambda max(diag H, 1e-6))
  // dx = -g, a step that raises the cost undone, lambda x10 per rejected
  // step, /10 per accepted one, undamped (still rejecting rises) below
  // kMinDamping.
  constexpr int kMaxStall = 10;
  constexpr double kFirstDamping = 1e-4, kMinDamping = 1e-8;
  constexpr double kMaxDamping = 1e16;
  double lambda = 0.0;
  bool monotone = false;  // after the undamped steps stalled
  double best_cost = cost;
  int stall = 0;
  if (o.damping) s.SaveState();  // the best state so far
  for (int it = 0; it < o.max_iterations; ++it) {
    if (lambda > 0.0) s.Damp(lambda);
    const bool factorized = s.Factorize(&report.analyse_s, &report.factorize_s);
    t = Clock::now();
    if (!factorized) {
      report.message = "normal equations are singular (rank-deficient graph)";
      if (lambda == 0.0) return finish(SolverTermination::kFailure);
      // Damped and still not positive definite: more damping.
      ++report.iterations;
      ++report.rejected_steps;
      lambda *= 10.0;
      if (lambda > kMaxDamping) return finish(SolverTermination::kFailure);
      report.message.clear();
      continue;
    }
    s.SolveStep();
    const Eigen::VectorXd& dx = s.step;
    const bool last = it + 1 == o.max_iterations;
    const bool no_cost = last && !o.evaluate_final_cost;
    if (o.damping && monotone) s.SaveState();  // to undo the step
    double step_max = 0.0;
    const bool finite = s.Step(dx, &step_max);
    lap(&report.solve_s);
    ++report.iterations;
    if (lambda > 0.0) ++report.damped_steps;
    if (no_cost) {
      // The hopping window's single step per batch: no cost, no damping.
      report.final_cost = std::numeric_limits<double>::quiet_NaN();
      report.message = "reached max_iterations (final cost not evaluated)";
      if (!finite) {
        report.diverged = true;
        report.message = "state became non-finite";
        return finish(SolverTermination::kFailure);
      }
      return finish(SolverTermination::kNoConvergence);
    }
    const double previous = cost;
    if (finite) {
      // The last iteration needs only the cost (unless the step is undone).
      cost = s.Linearize(/*jacobians=*/!last);
      lap(&report.linearize_s);
    }
    const bool bad = !finite || !std::isfinite(cost);
    if (o.damping && monotone &&
        (bad || cost > previous * (1.0 + o.function_tolerance))) {
      // Undo the step and damp more: the cost never rises.
      s.RestoreState();
      cost = s.Linearize(/*jacobians=*/!last);
      lap(&report.linearize_s);
      report.final_cost = cost;
      ++report.rejected_steps;
      if (!bad && step_max < o.step_tolerance) {
        // Even a step this short raises the cost: a minimum, to tolerance.
        report.message = "step below step_tolerance";
        return finish(SolverTermination::kConvergence);
      }
      lambda = lambda == 0.0 ? kFirstDamping : lambda * 10.0;
      if (lambda > kMaxDamping) {
        report.message = "no damped step lowers the cost";
        return finish(SolverTermination::kNoConvergence);
      }
      continue;
    }
    if (o.damping && !monotone) {
      if (!bad && cost < best_cost) {
        best_cost = cost;
        s.SaveState();
        stall = 0;
      } else if (bad || ++stall >= kMaxStall ||
                 cost > o.divergence_factor *
                            std::max(report.initial_cost, 1e-12)) {
        // Undamped Gauss-Newton oscillates or diverges: back to its best
        // state, and damped from there.
        s.RestoreState();
        cost = s.Linearize(/*jacobians=*/!last);
        lap(&report.linearize_s);
        report.final_cost = cost;
        report.rejected_steps += bad ? stall + 1 : stall;
        monotone = true;
        lambda = kFirstDamping;
        continue;
      }
    }
    if (lambda > 0.0) {
      lambda /= 10.0;
      if (lambda < kMinDamping) lambda = 0.0;
    }
    report.final_cost = cost;
    if (!finite) {
      report.diverged = true;
      report.message = "state became non-finite";
      return finish(SolverTermination::kFailure);
    }
    // The state is as the finite one the step left.
    if (!std::isfinite(cost)) {
      report.diverged = true;
      report.message = "cost or state became non-finite";
      return finish(SolverTermination::kFailure);
    }
    if (cost > o.divergence_factor * std::max(report.initial_cost, 1e-12)) {
      report.diverged = true;
      report.message = "cost grew beyond the divergence factor";
      return finish(SolverTermination::kFailure);
    }
    const double decrease = (previous - cost) / std::max(previous, 1e-300);
    if (step_max < o.step_tolerance ||
        (decrease >= 0.0 && decrease < o.function_tolerance)) {
      report.message = step_max < o.step_tolerance
                           ? "step below step_tolerance"
                           : "cost decrease below function_tolerance";
      return finish(SolverTermination::kConvergence);
    }
  }
  if (o.damping && !monotone && cost > best_cost) {
    // Out of iterations on an undamped climb: the best state visited.
    s.RestoreState();
    cost = best_cost;
    report.final_cost = cost;
  }
  report.message = "reached max_iterations";
  return finish(SolverTermination::kNoConvergence);
}

}  // namespace pgloc
