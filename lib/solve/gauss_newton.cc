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

// The solver's state, by concern. Nodes: the variables, by graph node id.
struct NodeState {
  bool have_shift = false;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<std::array<double, 3>> values;
  std::vector<bool> fixed, scalar;
  std::vector<int> block_of;  // -1: no column (fixed or not referenced)
  size_t edges_taken = 0;
  // The free nodes' values (per column block) before a step that may be
  // undone, or the best state of the undamped steps.
  std::vector<std::array<double, 3>> saved_values;
  // The generic problem: the free states' values when a solve began.
  std::vector<std::array<double, 3>> start_values;
};

// The residual blocks and what evaluating one needs.
struct FactorStore {
  // The big arrays of a long drive on huge pages (huge_page_allocator.h).
  HugeVector<Factor> factors;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<std::vector<int>> prior_nodes;
  // Generic factors (AddFactor): per factor its handle, and whether a
  // handle's factor was removed.
  std::vector<int> handle;
  std::vector<bool> removed;
  int num_residuals = 0;
  // Per-factor scratch, sized for the largest factor: residuals and
  // Jacobians (row-major m x size).
  std::vector<double> residual, jacobian;
  std::vector<int> jacobian_offset;
  std::vector<const double*> parameter_ptrs;
  std::vector<double*> jacobian_ptrs;
};

// Where everything goes in H: the column blocks, the sparsity pattern of
// H's upper triangle (CSC, column order) and each factor's pair slots.
struct HessianLayout {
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
  HugeVector<PairSlot> slots;
  std::vector<int> slot_column_block;       // per slot: l's block
  std::vector<int> node_column, node_size;  // per factor node, flat
  size_t factors_slotted = 0;               // factors whose slots are current
  std::vector<int> col_ptr = {0};
  HugeVector<int> row_index;
  bool pattern_changed = true;
  // The layout's blocks, and whether a pair of two of them was added since
  // (otherwise new rows only enter old columns at their top, and the old
  // factors' slots move by a known shift).
  int laid_out_blocks = 0;
  bool old_pairs_added = false;
  std::vector<int> old_col_ptr, inserted_rows;
};

// The numbers of the normal equations H dx = -gradient and their solution.
struct NormalEquations {
  explicit NormalEquations(std::unique_ptr<SparseCholesky> back_end)
      : linear(std::move(back_end)) {}
  HugeVector<double> values_h;  // every entry written by a PairSlot::assign
  Eigen::VectorXd gradient;     // in column order
  // H's back end (sparse_cholesky.h): SparseLdl on H as stored (its
  // elimination order, newest block first), or CHOLMOD with AMD.
  std::unique_ptr<SparseCholesky> linear;
  Eigen::VectorXd rhs;  // -gradient
  Eigen::VectorXd step;
  // Damping: H's diagonal as linearised (valid while `damped`, i.e. until
  // the next Linearize with Jacobians).
  std::vector<double> undamped_diagonal;
  bool damped = false;
};

struct GaussNewtonSolver::Impl {
  Impl(SolverOptions::Ordering ordering, bool fuse_forward_substitution)
      : system(MakeSparseCholesky(ordering, fuse_forward_substitution)),
        ordering(ordering),
        fuse_forward_substitution(fuse_forward_substitution) {}

  // Taking in the graph: nodes, factors, and the layout of H.
  void Extend(const PoseGraph& graph);
  void AddPrior(const MarginalPrior& prior);
  void AddFactor(Factor f);
  void AddFactorBlocks(const Factor& f);
  void UpdatePattern();
  // The generic problem's factors or fixed states changed: H laid out again
  // from the factors left.
  void Relayout();
  void ComputeSlots(Factor* f);
  // Linearising and assembling: residuals (and Jacobians) of one factor,
  // and the cost with (`jacobians`) H and the gradient.
  int EvaluateFactor(const Factor& f, bool jacobians);
  double Linearize(bool jacobians);
  // Factorises H for the step dx = -H^-1 gradient (the symbolic analysis
  // when the pattern changed); false when H is not positive definite. Adds
  // the symbolic and numeric times to *analyse_s, *factorize_s.
  bool Factorize(double* analyse_s, double* factorize_s);
  void SolveStep();  // dx for -gradient, into system.step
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
  SolverReport Run(const SolverOptions& o, PoseGraph* graph, bool monotone);
  int FactorNode(const Factor& f, int k) const {
    return f.prior >= 0 ? store.prior_nodes[f.prior][k] : f.nodes[k];
  }

  NodeState nodes;
  FactorStore store;
  HessianLayout layout;
  NormalEquations system;
  SolverOptions::Ordering ordering;
  bool fuse_forward_substitution;
  // Relayout's per-block vectors, emptied, for AddFactorBlocks to reuse.
  struct {
    std::vector<std::vector<int>> rows, before;
    std::vector<std::vector<uint8_t>> written;
  } spare;
  bool generic = false, needs_relayout = false;
};
void GaussNewtonSolver::Impl::Extend(const PoseGraph& graph) {
  const size_t first_new = nodes.values.size();
  if (!nodes.have_shift) {
    // As the Ceres builder: the first free pose node (ceres_problem.h).
    for (const Node& n : graph.nodes) {
      if (!n.fixed && n.kind != NodeKind::kBias) {
        nodes.shift = n.world_T_node.Translation();
        break;
      }
    }
    nodes.have_shift = true;
  }
  CHECK_GE(graph.nodes.size(), first_new) << "the graph shrank";
  for (size_t i = first_new; i < graph.nodes.size(); ++i) {
    const Node& n = graph.nodes[i];
    const Pose2& p = n.world_T_node;
    nodes.values.push_back(n.kind == NodeKind::kBias
                               ? std::array<double, 3>{n.value, 0.0, 0.0}
                               : std::array<double, 3>{p.x_m - nodes.shift.x(),
                                                       p.y_m - nodes.shift.y(),
                                                       p.yaw_rad});
    nodes.fixed.push_back(n.fixed);
    nodes.scalar.push_back(n.kind == NodeKind::kBias);
    nodes.block_of.push_back(-1);
  }
  CHECK_GE(graph.edges.size(), nodes.edges_taken) << "the graph lost edges";
  for (; nodes.edges_taken < graph.edges.size(); ++nodes.edges_taken) {
    const Edge& e = graph.edges[nodes.edges_taken];
    // The same residual blocks as AddEdgeResidual (ceres_problem.cc).
    std::optional<EdgeFactor> edge = MakeEdgeFactor(graph, e);
    if (!edge) continue;  // both nodes fixed: nothing to optimise
    Factor f;
    f.cost = edge->cost.get();
    f.num_residuals = edge->cost->num_residuals();
    f.num_nodes = edge->num_nodes;
    f.nodes = edge->nodes;
    store.costs.push_back(std::move(edge->cost));
    if (edge->loss != nullptr) {
      f.loss = edge->loss.get();
      store.losses.push_back(std::move(edge->loss));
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
    CHECK(id >= 0 && id < static_cast<int>(nodes.values.size()))
        << "prior on node " << id << " not taken in";
    CHECK_EQ(prior.sizes[k], nodes.scalar[id] ? 1 : 3);
  }
  // The cost function a Ceres problem gets (AddPriorResidual), on the same
  // shifted state.
  store.costs.push_back(std::make_unique<DensePriorFactor>(prior, nodes.shift));
  store.prior_nodes.push_back(prior.nodes);
  Factor f;
  f.cost = store.costs.back().get();
  f.prior = static_cast<int>(store.prior_nodes.size()) - 1;
  f.num_residuals = static_cast<int>(prior.sqrt_information.rows());
  f.num_nodes = static_cast<int>(prior.nodes.size());
  AddFactor(f);
  UpdatePattern();
}

void GaussNewtonSolver::Impl::AddFactor(Factor f) {
  store.num_residuals += f.num_residuals;
  AddFactorBlocks(f);
  // Scratch for the largest factor.
  int jac_size = 0;
  for (int k = 0; k < f.num_nodes; ++k)
    jac_size += f.num_residuals * (nodes.scalar[FactorNode(f, k)] ? 1 : 3);
  if (static_cast<int>(store.residual.size()) < f.num_residuals)
    store.residual.resize(f.num_residuals);
  if (static_cast<int>(store.jacobian.size()) < jac_size)
    store.jacobian.resize(jac_size);
  if (static_cast<int>(store.jacobian_offset.size()) < f.num_nodes) {
    store.jacobian_offset.resize(f.num_nodes);
    store.parameter_ptrs.resize(f.num_nodes);
    store.jacobian_ptrs.resize(f.num_nodes);
  }
  store.factors.push_back(f);
}

void GaussNewtonSolver::Impl::AddFactorBlocks(const Factor& f) {
  // Columns for free nodes met for the first time; then the pairs. The
  // blocks of a factor of up to 3 nodes without a heap allocation.
  std::array<int, 3> small;
  std::vector<int> large;
  int* blocks = small.data();
  if (f.num_nodes > 3) {
    large.resize(f.num_nodes);
    blocks = large.data();
  }
  int num_blocks = 0;
  for (int k = 0; k < f.num_nodes; ++k) {
    const int id = FactorNode(f, k);
    if (nodes.fixed[id]) continue;
    if (nodes.block_of[id] < 0) {
      nodes.block_of[id] = static_cast<int>(layout.block_node.size());
      layout.block_node.push_back(id);
      layout.block_size.push_back(nodes.scalar[id] ? 1 : 3);
      layout.num_columns += layout.block_size.back();
      if (spare.rows.empty()) {
        layout.lower_blocks.emplace_back();
        layout.rows_before.emplace_back();
        layout.written.emplace_back();
      } else {
        // A relayout's emptied vectors, their capacity kept.
        layout.lower_blocks.push_back(std::move(spare.rows.back()));
        layout.rows_before.push_back(std::move(spare.before.back()));
        layout.written.push_back(std::move(spare.written.back()));
        spare.rows.pop_back();
        spare.before.pop_back();
        spare.written.pop_back();
      }
    }
    blocks[num_blocks++] = nodes.block_of[id];
  }
  for (int i = 0; i < num_blocks; ++i) {
    const int a = blocks[i];
    for (int j = 0; j < num_blocks; ++j) {
      const int b = blocks[j];
      if (a < b) continue;
      std::vector<int>& rows = layout.lower_blocks[b];
      const auto it = std::lower_bound(rows.begin(), rows.end(), a);
      if (it != rows.end() && *it == a) continue;
      layout.written[b].insert(layout.written[b].begin() + (it - rows.begin()),
                               0);
      rows.insert(it, a);
      layout.pattern_changed = true;
      if (a < layout.laid_out_blocks) layout.old_pairs_added = true;
    }
  }
}

void GaussNewtonSolver::Impl::Relayout() {
  // Drop the removed factors (their prior_nodes stay, unused), then lay out
  // H as for a new problem over the factors left, in their order: the
  // blocks in the order first met, as Extend would have met them.
  size_t kept = 0;
  store.num_residuals = 0;
  for (size_t i = 0; i < store.factors.size(); ++i) {
    if (store.removed[store.handle[i]]) continue;
    store.factors[kept] = store.factors[i];
    store.handle[kept] = store.handle[i];
    store.num_residuals += store.factors[i].num_residuals;
    ++kept;
  }
  store.factors.resize(kept);
  store.handle.resize(kept);
  // The old layout's columns forgotten (only those: the states may be many
  // more than a window's), then a fresh layout, the old one's buffers
  // reused (no allocation per slide).
  for (int id : layout.block_node) nodes.block_of[id] = -1;
  HessianLayout fresh;
  auto reuse = [](auto* from, auto* to) {
    from->clear();
    to->swap(*from);
  };
  reuse(&layout.block_node, &fresh.block_node);
  reuse(&layout.block_offset, &fresh.block_offset);
  reuse(&layout.block_size, &fresh.block_size);
  reuse(&layout.slots, &fresh.slots);
  reuse(&layout.slot_column_block, &fresh.slot_column_block);
  reuse(&layout.node_column, &fresh.node_column);
  reuse(&layout.node_size, &fresh.node_size);
  reuse(&layout.row_index, &fresh.row_index);
  for (size_t b = 0; b < layout.lower_blocks.size(); ++b) {
    layout.lower_blocks[b].clear();
    layout.rows_before[b].clear();
    layout.written[b].clear();
    spare.rows.push_back(std::move(layout.lower_blocks[b]));
    spare.before.push_back(std::move(layout.rows_before[b]));
    spare.written.push_back(std::move(layout.written[b]));
  }
  layout = std::move(fresh);
  for (const Factor& f : store.factors) AddFactorBlocks(f);
  layout.pattern_changed = true;
  // A fresh back end: its symbolic analysis is of the old pattern.
  system.linear = MakeSparseCholesky(ordering, fuse_forward_substitution);
  system.damped = false;
  UpdatePattern();
  needs_relayout = false;
}

void GaussNewtonSolver::Impl::UpdatePattern() {
  if (!layout.pattern_changed && layout.factors_slotted == store.factors.size())
    return;
  if (layout.pattern_changed) {
    // Every new block moves all columns: lay H out again, newest block
    // first; in block b's columns the rows of the blocks a >= b met, the
    // newest first, ending on the diagonal block.
    const int num_blocks = static_cast<int>(layout.block_node.size());
    const int old_blocks = layout.laid_out_blocks;
    const int delta =
        old_blocks > 0
            ? layout.num_columns - static_cast<int>(layout.col_ptr.size() - 1)
            : 0;
    layout.old_col_ptr.swap(layout.col_ptr);
    layout.block_offset.resize(num_blocks);
    int offset = 0;
    for (int b = num_blocks - 1; b >= 0; --b) {
      layout.block_offset[b] = offset;
      offset += layout.block_size[b];
    }
    layout.col_ptr.resize(layout.num_columns + 1);
    layout.inserted_rows.assign(old_blocks, 0);
    int nnz = 0;
    for (int b = num_blocks - 1; b >= 0; --b) {
      const std::vector<int>& rows = layout.lower_blocks[b];
      std::vector<int>& before = layout.rows_before[b];
      before.resize(rows.size());
      int above = 0;  // rows of the blocks newer than rows[i]
      for (size_t i = rows.size(); i-- > 0;) {
        before[i] = above;
        above += layout.block_size[rows[i]];
        if (b < old_blocks && rows[i] >= old_blocks)
          layout.inserted_rows[b] += layout.block_size[rows[i]];
      }
      // Column j of the block: the newer blocks' rows, then j + 1 of its own.
      const int first = layout.block_offset[b];
      for (int j = 0; j < layout.block_size[b]; ++j) {
        layout.col_ptr[first + j] = nnz;
        nnz += above - layout.block_size[b] + j + 1;
      }
    }
    layout.col_ptr[layout.num_columns] = nnz;
    layout.row_index.resize(nnz);
    for (int b = num_blocks - 1; b >= 0; --b) {
      const std::vector<int>& rows = layout.lower_blocks[b];
      for (int j = 0; j < layout.block_size[b]; ++j) {
        int* out = layout.row_index.data() +
                   layout.col_ptr[layout.block_offset[b] + j];
        for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
          const int a = *it;
          const int n = a == b ? j + 1 : layout.block_size[a];
          for (int r = 0; r < n; ++r) *out++ = layout.block_offset[a] + r;
        }
      }
    }
    system.values_h.resize(layout.row_index.size());
    system.gradient.resize(layout.num_columns);
    if (layout.old_pairs_added) {
      layout.slots.clear();
      layout.slot_column_block.clear();
      for (std::vector<uint8_t>& w : layout.written)
        std::fill(w.begin(), w.end(), 0);
      layout.node_column.clear();
      layout.node_size.clear();
      layout.factors_slotted = 0;
    } else {
      // Old blocks all moved right by delta columns, and their columns
      // gained the new blocks' rows at the top.
      for (size_t i = 0; i < layout.slots.size(); ++i) {
        PairSlot& slot = layout.slots[i];
        const int block = layout.slot_column_block[i];
        const int first = layout.block_offset[block] - delta;
        for (int j = 0; j < layout.block_size[block]; ++j) {
          slot.base[j] += layout.col_ptr[first + delta + j] -
                          layout.old_col_ptr[first + j] +
                          layout.inserted_rows[block];
        }
      }
      for (int& c : layout.node_column)
        if (c >= 0) c += delta;
    }
    layout.laid_out_blocks = num_blocks;
    layout.old_pairs_added = false;
  }
  for (; layout.factors_slotted < store.factors.size();
       ++layout.factors_slotted)
    ComputeSlots(&store.factors[layout.factors_slotted]);
}

void GaussNewtonSolver::Impl::ComputeSlots(Factor* f) {
  CHECK_LE(f->num_nodes, 256) << "PairSlot holds 8-bit node indices";
  f->first_slot = static_cast<int>(layout.slots.size());
  f->num_pairs = 0;
  f->first_node = static_cast<int>(layout.node_column.size());
  for (int k = 0; k < f->num_nodes; ++k) {
    const int id = FactorNode(*f, k);
    layout.node_column.push_back(
        nodes.fixed[id] ? -1 : layout.block_offset[nodes.block_of[id]]);
    layout.node_size.push_back(nodes.scalar[id] ? 1 : 3);
  }
  for (int k = 0; k < f->num_nodes; ++k) {
    if (nodes.fixed[FactorNode(*f, k)]) continue;
    const int bk = nodes.block_of[FactorNode(*f, k)];
    for (int l = 0; l < f->num_nodes; ++l) {
      if (nodes.fixed[FactorNode(*f, l)]) continue;
      const int bl = nodes.block_of[FactorNode(*f, l)];
      if (bk < bl) continue;
      // Row block bk (the newer) in the columns of block bl.
      PairSlot s;
      s.k = static_cast<uint8_t>(k);
      s.l = static_cast<uint8_t>(l);
      const std::vector<int>& rows = layout.lower_blocks[bl];
      const size_t at =
          std::lower_bound(rows.begin(), rows.end(), bk) - rows.begin();
      const int prefix = layout.rows_before[bl][at];
      s.assign = !layout.written[bl][at];
      layout.written[bl][at] = 1;
      for (int j = 0; j < layout.block_size[bl]; ++j)
        s.base[j] = layout.col_ptr[layout.block_offset[bl] + j] + prefix;
      layout.slots.push_back(s);
      layout.slot_column_block.push_back(bl);
      ++f->num_pairs;
    }
  }
}

// Residuals into `residual`; with `jacobians`, the Jacobian of every free
// node k into jacobian + jacobian_offset[k] (row-major m x size, Ceres'
// layout), by the factor's own CostFunction::Evaluate; fixed nodes get no
// Jacobian (Ceres' constant blocks).
int GaussNewtonSolver::Impl::EvaluateFactor(const Factor& f, bool jacobians) {
  const double** params = store.parameter_ptrs.data();
  double** jac = store.jacobian_ptrs.data();
  int offset = 0;
  for (int k = 0; k < f.num_nodes; ++k) {
    const int id = FactorNode(f, k);
    params[k] = nodes.values[id].data();
    if (jacobians) {
      store.jacobian_offset[k] = offset;
      jac[k] = nodes.fixed[id] ? nullptr : store.jacobian.data() + offset;
      offset += f.num_residuals * (nodes.scalar[id] ? 1 : 3);
    }
  }
  const bool ok = f.cost->Evaluate(params, store.residual.data(),
                                   jacobians ? jac : nullptr);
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
    system.gradient.setZero();
    system.damped = false;  // H is rewritten
  }
  for (const Factor& f : store.factors) {
    const int m = EvaluateFactor(f, jacobians);
    double* r = store.residual.data();
    double sq = 0.0;
    for (int i = 0; i < m; ++i) sq += r[i] * r[i];
    if (f.loss == nullptr) {
      cost += 0.5 * sq;
    } else {
      const RobustCorrection correction(sq, *f.loss);
      cost += correction.cost();
      if (jacobians) {
        for (int k = 0; k < f.num_nodes; ++k) {
          if (layout.node_column[f.first_node + k] < 0) continue;
          correction.CorrectJacobian(
              m, layout.node_size[f.first_node + k], r,
              store.jacobian.data() + store.jacobian_offset[k]);
        }
      }
      correction.CorrectResiduals(m, r);
    }
    if (!jacobians) continue;
    const PairSlot* s = layout.slots.data() + f.first_slot;
    const int* column = layout.node_column.data() + f.first_node;
    const int* size = layout.node_size.data() + f.first_node;
    if (m == 3) {
      Accumulate<3>(f, s, column, size, m, r, store.jacobian.data(),
                    store.jacobian_offset.data(), system.values_h.data(),
                    system.gradient.data());
    } else if (m == 1) {
      Accumulate<1>(f, s, column, size, m, r, store.jacobian.data(),
                    store.jacobian_offset.data(), system.values_h.data(),
                    system.gradient.data());
    } else {
      Accumulate<0>(f, s, column, size, m, r, store.jacobian.data(),
                    store.jacobian_offset.data(), system.values_h.data(),
                    system.gradient.data());
    }
  }
  return cost;
}

bool GaussNewtonSolver::Impl::Factorize(double* analyse_s,
                                        double* factorize_s) {
  UpperCsc h;
  h.n = layout.num_columns;
  h.col_ptr = layout.col_ptr.data();
  h.row_index = layout.row_index.data();
  h.values = system.values_h.data();
  system.rhs = -system.gradient;
  const bool ok = system.linear->Factorize(
      h, layout.pattern_changed, system.rhs.data(), analyse_s, factorize_s);
  layout.pattern_changed = false;
  return ok;
}

void GaussNewtonSolver::Impl::SolveStep() {
  system.step.resize(layout.num_columns);
  system.linear->Solve(system.rhs.data(), system.step.data());
}

bool GaussNewtonSolver::Impl::Step(const Eigen::VectorXd& dx,
                                   double* step_max) {
  *step_max = 0.0;
  bool finite = true;
  for (size_t b = 0; b < layout.block_node.size(); ++b) {
    double* x = nodes.values[layout.block_node[b]].data();
    const double* d = dx.data() + layout.block_offset[b];
    if (layout.block_size[b] == 3) {
      // Pose2Manifold::Plus.
      x[0] += d[0];
      x[1] += d[1];
      x[2] = WrapAngle(x[2] + d[2]);
    } else {
      x[0] += d[0];
    }
    for (int k = 0; k < layout.block_size[b]; ++k) {
      *step_max = std::max(*step_max, std::abs(d[k]));
      finite = finite && std::isfinite(x[k]);
    }
  }
  return finite;
}

void GaussNewtonSolver::Impl::Damp(double lambda) {
  // In column c the upper triangle's last entry is the diagonal.
  system.undamped_diagonal.resize(layout.num_columns);
  for (int c = 0; c < layout.num_columns; ++c) {
    const int d = layout.col_ptr[c + 1] - 1;
    DCHECK_EQ(layout.row_index[d], c);
    if (!system.damped) system.undamped_diagonal[c] = system.values_h[d];
    system.values_h[d] = system.undamped_diagonal[c] +
                         lambda * std::max(system.undamped_diagonal[c], 1e-6);
  }
  system.damped = true;
}

void GaussNewtonSolver::Impl::SaveState() {
  nodes.saved_values.resize(layout.block_node.size());
  for (size_t b = 0; b < layout.block_node.size(); ++b)
    nodes.saved_values[b] = nodes.values[layout.block_node[b]];
}

void GaussNewtonSolver::Impl::RestoreState() {
  for (size_t b = 0; b < layout.block_node.size(); ++b)
    nodes.values[layout.block_node[b]] = nodes.saved_values[b];
}

bool GaussNewtonSolver::Impl::AllFinite() const {
  for (size_t b = 0; b < layout.block_node.size(); ++b)
    for (int k = 0; k < layout.block_size[b]; ++k)
      if (!std::isfinite(nodes.values[layout.block_node[b]][k])) return false;
  return true;
}

void GaussNewtonSolver::Impl::WriteBack(PoseGraph* graph) const {
  for (int id : layout.block_node) {
    Node& n = graph->nodes[id];
    const std::array<double, 3>& b = nodes.values[id];
    if (n.kind == NodeKind::kBias) {
      n.value = b[0];
    } else {
      n.world_T_node =
          Pose2(b[0] + nodes.shift.x(), b[1] + nodes.shift.y(), b[2]);
    }
  }
}

void GaussNewtonSolver::Impl::Reload(const PoseGraph& graph) {
  for (int id : layout.block_node) {
    const Node& n = graph.nodes[id];
    const Pose2& p = n.world_T_node;
    nodes.values[id] =
        n.kind == NodeKind::kBias
            ? std::array<double, 3>{n.value, 0.0, 0.0}
            : std::array<double, 3>{p.x_m - nodes.shift.x(),
                                    p.y_m - nodes.shift.y(), p.yaw_rad};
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

int GaussNewtonSolver::AddState(int size, const double* value, bool fixed) {
  CHECK(size == 1 || size == 3) << "a state is a pose (3) or a scalar (1)";
  Impl& s = *impl_;
  CHECK(s.generic || s.nodes.values.empty())
      << "a solver fed by Extend takes no generic states";
  s.generic = true;
  s.nodes.values.push_back(
      {value[0], size == 3 ? value[1] : 0.0, size == 3 ? value[2] : 0.0});
  s.nodes.fixed.push_back(fixed);
  s.nodes.scalar.push_back(size == 1);
  s.nodes.block_of.push_back(-1);
  return static_cast<int>(s.nodes.values.size()) - 1;
}

int GaussNewtonSolver::AddFactor(const ceres::CostFunction* cost,
                                 const ceres::LossFunction* loss,
                                 const std::vector<int>& states) {
  Impl& s = *impl_;
  CHECK(s.generic) << "AddFactor needs generic states (AddState)";
  CHECK(cost != nullptr);
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  CHECK_EQ(sizes.size(), states.size()) << "one state per parameter block";
  Factor f;
  f.cost = cost;
  f.loss = loss;
  f.num_residuals = cost->num_residuals();
  f.num_nodes = static_cast<int>(states.size());
  for (size_t k = 0; k < states.size(); ++k) {
    CHECK(states[k] >= 0 && states[k] < num_states()) << "unknown state";
    CHECK_EQ(sizes[k], s.nodes.scalar[states[k]] ? 1 : 3)
        << "parameter block " << k << " does not match its state's size";
  }
  if (states.size() <= 3) {
    for (size_t k = 0; k < states.size(); ++k) f.nodes[k] = states[k];
  } else {
    // More than three blocks (a dense prior): the node list lives apart.
    s.store.prior_nodes.push_back(states);
    f.prior = static_cast<int>(s.store.prior_nodes.size()) - 1;
  }
  const int handle = static_cast<int>(s.store.removed.size());
  s.store.removed.push_back(false);
  s.store.handle.push_back(handle);
  s.AddFactor(f);
  return handle;
}

void GaussNewtonSolver::RemoveFactors(const std::vector<int>& handles) {
  Impl& s = *impl_;
  for (int h : handles) {
    CHECK(h >= 0 && h < static_cast<int>(s.store.removed.size()));
    CHECK(!s.store.removed[h]) << "factor " << h << " removed twice";
    s.store.removed[h] = true;
    s.needs_relayout = true;
  }
}

void GaussNewtonSolver::SetFixed(int state, bool fixed) {
  Impl& s = *impl_;
  CHECK(s.generic && state >= 0 && state < num_states());
  if (s.nodes.fixed[state] == fixed) return;
  s.nodes.fixed[state] = fixed;
  s.needs_relayout = true;
}

const double* GaussNewtonSolver::state(int id) const {
  CHECK(id >= 0 && id < num_states());
  return impl_->nodes.values[id].data();
}

void GaussNewtonSolver::SetState(int id, const double* value) {
  CHECK(id >= 0 && id < num_states());
  std::array<double, 3>& v = impl_->nodes.values[id];
  const int size = impl_->nodes.scalar[id] ? 1 : 3;
  for (int k = 0; k < size; ++k) v[k] = value[k];
}

int GaussNewtonSolver::num_states() const {
  return static_cast<int>(impl_->nodes.values.size());
}

int GaussNewtonSolver::num_factors() const {
  const Impl& s = *impl_;
  int n = 0;
  for (size_t i = 0; i < s.store.factors.size(); ++i)
    n += !s.store.removed.empty() && s.store.removed[s.store.handle[i]] ? 0 : 1;
  return n;
}

int GaussNewtonSolver::num_parameters() const {
  return impl_->layout.num_columns;
}

int GaussNewtonSolver::num_residuals() const {
  return impl_->store.num_residuals;
}

void GaussNewtonSolver::Linearization(Eigen::MatrixXd* h, Eigen::VectorXd* g,
                                      double* cost,
                                      std::vector<int>* column_nodes) {
  if (impl_->needs_relayout) impl_->Relayout();
  impl_->UpdatePattern();
  *cost = impl_->Linearize(true);
  const int n = impl_->layout.num_columns;
  h->setZero(n, n);
  for (int c = 0; c < n; ++c) {
    for (int k = impl_->layout.col_ptr[c]; k < impl_->layout.col_ptr[c + 1];
         ++k) {
      const int r = impl_->layout.row_index[k];
      (*h)(r, c) = (*h)(c, r) = impl_->system.values_h[k];
    }
  }
  *g = impl_->system.gradient;
  column_nodes->assign(impl_->layout.block_node.rbegin(),
                       impl_->layout.block_node.rend());
}

namespace {

// Where a solve's time goes (SolverReport's setup_s ... solve_s): each Lap
// adds the time since the previous one to a total.
class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()), last_(start_) {}
  void Lap(double* total) {
    const auto now = Clock::now();
    *total += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  void Skip() { last_ = Clock::now(); }  // time not counted anywhere
  double Total() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

 private:
  Clock::time_point start_, last_;
};

// Damping (SolverOptions::damping) and step acceptance. First undamped
// Gauss-Newton, the paper's steps, even where one raises the cost (on a long
// GNSS outage its path climbs and then converges in a few steps, where
// damped steps crawl along the valley). If it finds no lower cost than its
// best within kMaxStall steps (it oscillates: a parked car's unobserved
// heading) or the state or cost stops being finite, it goes back to its
// best state and continues as Levenberg-Marquardt: (H + lambda max(diag H,
// 1e-6)) dx = -g, a step that raises the cost undone, lambda x10 per
// rejected step, /10 per accepted one, undamped (still rejecting rises)
// below kMinDamping. Without damping every step is accepted.
class StepControl {
 public:
  enum class Verdict {
    kAccept,
    kUndo,        // damped phase: the step raised the cost
    kBackToBest,  // undamped phase stalled or diverged: damp from the best
  };
  // monotone: Levenberg-Marquardt from the first step (no undamped phase)
  // with Ceres' schedule for a good step (its trust region radius grows up
  // to 3x: lambda / 3) and for rejected ones (radius / 2, / 4, ...: lambda x
  // 2, x 4, ...), the schedule the tightly-coupled window ran with in Ceres.
  // On smartLoc's online window the x10 / /10 schedule gives 10.41 / 9.60 m
  // RMSE (plain / RTKLIB), this one 9.85 / 9.48 m (Ceres 9.88 / 9.10).
  StepControl(const SolverOptions& o, double initial_cost, bool monotone)
      : o_(o),
        initial_cost_(initial_cost),
        lambda_(monotone ? kFirstDamping : 0.0),
        monotone_(monotone),
        ceres_schedule_(monotone),
        best_cost_(initial_cost) {}

  double lambda() const { return lambda_; }
  // The state must be saved before the step (it may be undone).
  bool SaveBeforeStep() const { return o_.damping && monotone_; }
  // H + damping was not positive definite: false when there is no damping
  // to raise (undamped: the graph is singular) or it is at its limit.
  bool RetrySingular() {
    if (lambda_ == 0.0) return false;
    lambda_ *= 10.0;
    return lambda_ <= kMaxDamping;
  }
  // A step from `previous` to `cost` (bad: the state or cost is not
  // finite). kAccept and kBackToBest may save the state as the best
  // (*save_best); *rejected counts the steps undone.
  Verdict Judge(double previous, double cost, bool bad, bool* save_best,
                int* rejected) {
    *save_best = false;
    if (!o_.damping) return Verdict::kAccept;
    if (monotone_) {
      if (bad || cost > previous * (1.0 + o_.function_tolerance)) {
        ++*rejected;
        return Verdict::kUndo;
      }
      return Verdict::kAccept;
    }
    if (!bad && cost < best_cost_) {
      best_cost_ = cost;
      *save_best = true;
      stall_ = 0;
    } else if (bad || ++stall_ >= kMaxStall ||
               cost > o_.divergence_factor * std::max(initial_cost_, 1e-12)) {
      *rejected += bad ? stall_ + 1 : stall_;
      monotone_ = true;
      lambda_ = kFirstDamping;
      return Verdict::kBackToBest;
    }
    return Verdict::kAccept;
  }
  // After kUndo: false when no damping is left to try.
  bool DampMore() {
    if (ceres_schedule_) {
      lambda_ = lambda_ == 0.0 ? kFirstDamping : lambda_ * growth_;
      growth_ *= 2.0;
    } else {
      lambda_ = lambda_ == 0.0 ? kFirstDamping : lambda_ * 10.0;
    }
    return lambda_ <= kMaxDamping;
  }
  void Accepted() {
    if (lambda_ > 0.0) {
      lambda_ /= ceres_schedule_ ? 3.0 : 10.0;
      growth_ = 2.0;
      if (lambda_ < kMinDamping) lambda_ = 0.0;
    }
  }
  // Out of iterations on an undamped climb: the best state is better.
  bool EndsAboveBest(double cost) const {
    return o_.damping && !monotone_ && cost > best_cost_;
  }
  double best_cost() const { return best_cost_; }

 private:
  static constexpr int kMaxStall = 10;
  static constexpr double kFirstDamping = 1e-4, kMinDamping = 1e-8;
  static constexpr double kMaxDamping = 1e16;
  const SolverOptions& o_;
  const double initial_cost_;
  double lambda_ = 0.0;
  bool monotone_ = false;  // after the undamped steps stalled
  const bool ceres_schedule_;
  double growth_ = 2.0;  // the next rejection's factor (Ceres' schedule)
  double best_cost_;
  int stall_ = 0;
};

// The termination test after an accepted step from cost `previous` to
// `cost` (the step's largest component step_max, `finite`: the state after
// it): nullopt to go on; otherwise the reason in report->message (and
// report->diverged).
std::optional<SolverTermination> TestTermination(const SolverOptions& o,
                                                 double previous, double cost,
                                                 bool finite, double step_max,
                                                 SolverReport* report) {
  if (!finite) {
    report->diverged = true;
    report->message = "state became non-finite";
    return SolverTermination::kFailure;
  }
  // The state is as the finite one the step left.
  if (!std::isfinite(cost)) {
    report->diverged = true;
    report->message = "cost or state became non-finite";
    return SolverTermination::kFailure;
  }
  if (cost > o.divergence_factor * std::max(report->initial_cost, 1e-12)) {
    report->diverged = true;
    report->message = "cost grew beyond the divergence factor";
    return SolverTermination::kFailure;
  }
  const double decrease = (previous - cost) / std::max(previous, 1e-300);
  if (step_max < o.step_tolerance) {
    report->message = "step below step_tolerance";
    return SolverTermination::kConvergence;
  }
  if (decrease >= 0.0 && decrease < o.function_tolerance) {
    report->message = "cost decrease below function_tolerance";
    return SolverTermination::kConvergence;
  }
  return std::nullopt;
}

// The hopping window's single step per batch (max_iterations reached
// without evaluate_final_cost): no cost, no damping.
SolverTermination EndWithoutCost(bool finite, SolverReport* report) {
  report->final_cost = std::numeric_limits<double>::quiet_NaN();
  if (!finite) {
    report->diverged = true;
    report->message = "state became non-finite";
    return SolverTermination::kFailure;
  }
  report->message = "reached max_iterations (final cost not evaluated)";
  return SolverTermination::kNoConvergence;
}

}  // namespace

SolverReport GaussNewtonSolver::Solve(const SolverOptions& o,
                                      PoseGraph* graph) {
  CHECK(!impl_->generic) << "a generic problem is solved by SolveStates";
  return impl_->Run(o, graph, /*monotone=*/false);
}

SolverReport GaussNewtonSolver::SolveStates(const SolverOptions& o,
                                            bool monotone) {
  return impl_->Run(o, nullptr, monotone);
}

// One solve: of `graph` (extended first, written back or reloaded), or of
// the generic problem (graph null: kept, or reset to the state before).
SolverReport GaussNewtonSolver::Impl::Run(const SolverOptions& o,
                                          PoseGraph* graph, bool monotone) {
  SolverReport report;
  report.method = SolverMethodName(SolverMethod::kGaussNewton);
  std::string why;
  if (!o.IsValid(&why)) {
    report.message = "invalid solver options: " + why;
    return report;
  }
  Stopwatch clock;
  const long faults_at_start = MinorPageFaults();
  Impl& s = *this;
  if (graph != nullptr) {
    s.Extend(*graph);
  } else if (s.needs_relayout) {
    s.Relayout();
  } else {
    s.UpdatePattern();
  }
  clock.Lap(&report.setup_s);
  report.num_parameters = s.layout.num_columns;
  report.num_residuals = s.store.num_residuals;
  if (s.layout.num_columns == 0) {
    report.message = "nothing to optimise";
    SetTermination(SolverTermination::kConvergence, &report);
    report.time_s = clock.Total();
    return report;
  }
  auto finish = [&](SolverTermination termination) {
    // A state that is not finite is a failure whatever the loop decided.
    if (termination != SolverTermination::kFailure && !s.AllFinite())
      termination = SolverTermination::kFailure;
    SetTermination(termination, &report);
    if (report.usable) {
      if (graph != nullptr) s.WriteBack(graph);
    } else if (graph != nullptr) {
      s.Reload(*graph);
    } else {
      for (size_t b = 0; b < s.layout.block_node.size(); ++b)
        s.nodes.values[s.layout.block_node[b]] = s.nodes.start_values[b];
    }
    report.time_s = clock.Total();
    report.page_faults = MinorPageFaults() - faults_at_start;
    return report;
  };
  if (graph == nullptr) {
    s.nodes.start_values.resize(s.layout.block_node.size());
    for (size_t b = 0; b < s.layout.block_node.size(); ++b)
      s.nodes.start_values[b] = s.nodes.values[s.layout.block_node[b]];
  }
  double cost = s.Linearize(true);
  clock.Lap(&report.linearize_s);
  report.initial_cost = report.final_cost = cost;
  StepControl control(o, cost, monotone && o.damping);
  if (o.damping) s.SaveState();  // the best state so far
  for (int it = 0; it < o.max_iterations; ++it) {
    const bool last = it + 1 == o.max_iterations;
    if (control.lambda() > 0.0) s.Damp(control.lambda());
    const bool factorized = s.Factorize(&report.analyse_s, &report.factorize_s);
    clock.Skip();
    if (!factorized) {
      if (control.lambda() > 0.0) {  // a damped attempt: counts as a step
        ++report.iterations;
        ++report.rejected_steps;
      }
      if (control.RetrySingular()) continue;
      report.message = "normal equations are singular (rank-deficient graph)";
      return finish(SolverTermination::kFailure);
    }
    s.SolveStep();
    if (control.SaveBeforeStep()) s.SaveState();  // to undo the step
    double step_max = 0.0;
    const bool finite = s.Step(s.system.step, &step_max);
    clock.Lap(&report.solve_s);
    ++report.iterations;
    if (control.lambda() > 0.0) ++report.damped_steps;
    if (last && !o.evaluate_final_cost)
      return finish(EndWithoutCost(finite, &report));
    const double previous = cost;
    if (finite) {
      // The last iteration needs only the cost (unless the step is undone).
      cost = s.Linearize(/*jacobians=*/!last);
      clock.Lap(&report.linearize_s);
    }
    const bool bad = !finite || !std::isfinite(cost);
    bool save_best = false;
    const StepControl::Verdict verdict =
        control.Judge(previous, cost, bad, &save_best, &report.rejected_steps);
    if (save_best) s.SaveState();
    if (verdict != StepControl::Verdict::kAccept) {
      // Undo the step (kUndo) or go back to the best state (kBackToBest).
      s.RestoreState();
      cost = s.Linearize(/*jacobians=*/!last);
      clock.Lap(&report.linearize_s);
      report.final_cost = cost;
      if (verdict == StepControl::Verdict::kBackToBest) continue;
      if (!bad && step_max < o.step_tolerance) {
        // Even a step this short raises the cost: a minimum, to tolerance.
        report.message = "step below step_tolerance";
        return finish(SolverTermination::kConvergence);
      }
      if (control.DampMore()) continue;
      report.message = "no damped step lowers the cost";
      return finish(SolverTermination::kNoConvergence);
    }
    control.Accepted();
    report.final_cost = cost;
    if (const auto end =
            TestTermination(o, previous, cost, finite, step_max, &report))
      return finish(*end);
  }
  if (control.EndsAboveBest(cost)) {
    s.RestoreState();
    cost = control.best_cost();
    report.final_cost = cost;
  }
  report.message = "reached max_iterations";
  return finish(SolverTermination::kNoConvergence);
}

}  // namespace pgloc
