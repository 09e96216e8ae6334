#include "io/export/g2o_io.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include "io/text/csv_table.h"
#include "io/text/format_util.h"

// Only the inline parts of graph/pose_graph.h and common/pose2.h are used
// (pgloc_io does not link pgloc_graph).

namespace pgloc {
namespace {

constexpr double kTieInformation = 1e12;

const char* NodeKindText(NodeKind k) {
  switch (k) {
    case NodeKind::kOrigin:
      return "origin";
    case NodeKind::kVehicle:
      return "vehicle";
    case NodeKind::kGnss:
      return "gnss";
    case NodeKind::kBias:
      return "bias";
  }
  return "vehicle";
}

const char* EdgeKindText(EdgeKind k) {
  switch (k) {
    case EdgeKind::kOdometry:
      return "odometry";
    case EdgeKind::kGnss:
      return "gnss";
    case EdgeKind::kIdentity:
      return "identity";
    case EdgeKind::kBiasPrior:
      return "bias_prior";
    case EdgeKind::kBiasWalk:
      return "bias_walk";
  }
  return "odometry";
}

const char* LossText(LossKind k) {
  switch (k) {
    case LossKind::kNone:
      return "none";
    case LossKind::kHuber:
      return "huber";
    case LossKind::kCauchy:
      return "cauchy";
  }
  return "none";
}

std::string Num(double v) { return FormatShortest(v); }

std::string PoseText(const Pose2& p) {
  return Num(p.x_m) + " " + Num(p.y_m) + " " + Num(p.yaw_rad);
}

std::string UpperTriangle(const Eigen::Matrix3d& m) {
  return Num(m(0, 0)) + " " + Num(m(0, 1)) + " " + Num(m(0, 2)) + " " +
         Num(m(1, 1)) + " " + Num(m(1, 2)) + " " + Num(m(2, 2));
}

bool IsIdentity(const Pose2& p) {
  return p.x_m == 0.0 && p.y_m == 0.0 && p.yaw_rad == 0.0;
}

bool IsXyPrior(const PoseGraph& g, const Edge& e) {
  const Node& from = g.nodes[static_cast<size_t>(e.from)];
  return from.fixed && IsIdentity(from.world_T_node) &&
         e.from_T_to.yaw_rad == 0.0 && e.information(0, 2) == 0.0 &&
         e.information(1, 2) == 0.0 && e.information(2, 0) == 0.0 &&
         e.information(2, 1) == 0.0 && e.information(2, 2) == 0.0;
}

std::string EdgeLine(int from, int to, const Pose2& z,
                     const Eigen::Matrix3d& info) {
  return "EDGE_SE2 " + std::to_string(from) + " " + std::to_string(to) + " " +
         PoseText(z) + " " + UpperTriangle(info) + "\n";
}

// Nodes g2o has no vertex type for (scalar bias states) and the edges that
// touch them are written as comments "#PGLOC <line>", which only pgloc reads.
bool Hidden(const Node& n) { return n.kind == NodeKind::kBias; }
bool Hidden(const PoseGraph& g, const Edge& e) {
  return Hidden(g.nodes[static_cast<size_t>(e.from)]) ||
         Hidden(g.nodes[static_cast<size_t>(e.to)]);
}

std::string WriteG2oNative(const PoseGraph& g) {
  std::string out = "# pgloc pose graph, g2o types_slam2d: " +
                    std::to_string(g.nodes.size()) + " nodes, " +
                    std::to_string(g.edges.size()) +
                    " edges; node 0 = UTM origin; information in the edge "
                    "frame\n";
  std::string fixed, hidden_fixed;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const Node& n = g.nodes[i];
    out += std::string("# PGLOC_NODE ") + NodeKindText(n.kind) + " " +
           Num(n.t_s) + " " + Num(n.distance_m) + " " +
           std::to_string(n.vehicle) + " " + Num(n.value) + "\n";
    out += std::string(Hidden(n) ? "#PGLOC " : "") + "VERTEX_SE2 " +
           std::to_string(i) + " " + PoseText(n.world_T_node) + "\n";
    if (n.fixed) (Hidden(n) ? hidden_fixed : fixed) += " " + std::to_string(i);
  }
  if (!fixed.empty()) out += "FIX" + fixed + "\n";
  if (!hidden_fixed.empty()) out += "#PGLOC FIX" + hidden_fixed + "\n";
  for (const Edge& e : g.edges) {
    out += std::string("# PGLOC_EDGE ") + EdgeKindText(e.kind) + " " +
           LossText(e.loss) + " " + Num(e.loss_scale) + " " +
           std::to_string(e.bias) + " " + Num(e.duration_s) + "\n";
    if (Hidden(g, e)) {
      out += "#PGLOC " + EdgeLine(e.from, e.to, e.from_T_to, e.information);
    } else if (IsXyPrior(g, e)) {
      out += "EDGE_PRIOR_SE2_XY " + std::to_string(e.to) + " " +
             Num(e.from_T_to.x_m) + " " + Num(e.from_T_to.y_m) + " " +
             Num(e.information(0, 0)) + " " + Num(e.information(0, 1)) + " " +
             Num(e.information(1, 1)) + "\n";
    } else {
      out += EdgeLine(e.from, e.to, e.from_T_to, e.information);
    }
  }
  return out;
}

// Information for Ceres' residual [R_a^T (p_b - p_a) - p_ab; dyaw]:
// B Omega B^T, B = diag(R(yaw_ab), 1).
Eigen::Matrix3d CeresInformation(const Pose2& z, const Eigen::Matrix3d& info) {
  Eigen::Matrix3d b = Eigen::Matrix3d::Identity();
  const double c = std::cos(z.yaw_rad), s = std::sin(z.yaw_rad);
  b(0, 0) = c;
  b(0, 1) = -s;
  b(1, 0) = s;
  b(1, 1) = c;
  if (z.yaw_rad == 0.0) return info;  // exactly, no rounding
  Eigen::Matrix3d out = b * info * b.transpose();
  return 0.5 * (out + out.transpose());
}

std::string WriteG2oCeres(const PoseGraph& g) {
  const size_t n = g.nodes.size();
  // Fixed nodes other than 0 are dropped unless an edge leads into them from
  // a free node.
  std::vector<bool> keep(n, true);
  std::vector<bool> tie(n, false);
  for (size_t i = 1; i < n; ++i) {
    keep[i] = !g.nodes[i].fixed && !Hidden(g.nodes[i]);
  }
  for (const Edge& e : g.edges) {
    const size_t from = static_cast<size_t>(e.from);
    const size_t to = static_cast<size_t>(e.to);
    if (Hidden(g, e)) continue;
    if (to != 0 && g.nodes[to].fixed && !g.nodes[from].fixed) {
      keep[to] = true;
      tie[to] = true;
    }
  }
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    out += "VERTEX_SE2 " + std::to_string(i) + " " +
           PoseText(g.nodes[i].world_T_node) + "\n";
  }
  const Pose2 origin_inv = g.nodes[0].world_T_node.Inverse();
  for (size_t i = 1; i < n; ++i) {
    if (!tie[i]) continue;
    out +=
        EdgeLine(0, static_cast<int>(i), origin_inv * g.nodes[i].world_T_node,
                 Eigen::Matrix3d::Identity() * kTieInformation);
  }
  for (const Edge& e : g.edges) {
    const size_t from = static_cast<size_t>(e.from);
    const size_t to = static_cast<size_t>(e.to);
    if (Hidden(g, e)) continue;
    // Both ends fixed: constant cost (the pgloc solver skips it too).
    if (g.nodes[from].fixed && g.nodes[to].fixed) continue;
    if (from != 0 && !keep[from]) {
      // Fixed F -> j: the same residual from vertex 0 with X0^-1 * XF * Z.
      const Pose2 z = origin_inv * g.nodes[from].world_T_node * e.from_T_to;
      out += EdgeLine(0, e.to, z, CeresInformation(z, e.information));
    } else {
      out += EdgeLine(e.from, e.to, e.from_T_to,
                      CeresInformation(e.from_T_to, e.information));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// Reading.

struct FileVertex {
  Pose2 pose;
  int line = 0;
  std::optional<Node> meta;
};

struct FileEdge {
  bool unary = false;
  int from_id = -1;  // -1 for unary
  int to_id = 0;
  Pose2 z;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  int line = 0;
  std::optional<Edge> meta;
};

class LineFields {
 public:
  LineFields(const std::string& path, int line,
             std::vector<std::string_view> tokens)
      : path_(path), line_(line), tokens_(std::move(tokens)) {}

  const std::vector<std::string_view>& tokens() const { return tokens_; }
  // The tag, or for a "# PGLOC_..." comment the metadata name.
  std::string tag() const {
    return std::string(tokens_[0] == "#" && tokens_.size() > 1 ? tokens_[1]
                                                               : tokens_[0]);
  }

  Status Error(const std::string& field, const std::string& reason) const {
    return DataError(FormatLocation(path_, line_, tag() + " " + field, reason));
  }
  Status CheckCount(size_t expected, const std::string& layout) const {
    if (tokens_.size() != expected) {
      return DataError(FormatLocation(
          path_, line_, tag(),
          "expected " + std::to_string(expected - 1) + " fields (" + layout +
              "), found " + std::to_string(tokens_.size() - 1)));
    }
    return Status::Ok();
  }
  Status Double(size_t i, const std::string& name, double* v) const {
    std::string reason;
    if (!ParseFiniteDouble(tokens_[i], v, &reason)) return Error(name, reason);
    return Status::Ok();
  }
  Status Id(size_t i, const std::string& name, int* v) const {
    std::string reason;
    if (!ParseInt(tokens_[i], v, &reason)) return Error(name, reason);
    if (*v < 0) return Error(name, "vertex id must be >= 0");
    return Status::Ok();
  }
  Status Pose(size_t i, Pose2* p) const {
    PGLOC_RETURN_IF_ERROR(Double(i, "x", &p->x_m));
    PGLOC_RETURN_IF_ERROR(Double(i + 1, "y", &p->y_m));
    return Double(i + 2, "theta", &p->yaw_rad);
  }
  // Upper triangle of an n x n information matrix (n = 2 or 3) at i.
  Status Information(size_t i, int n, Eigen::Matrix3d* m) const {
    m->setZero();
    size_t k = i;
    for (int r = 0; r < n; ++r) {
      for (int c = r; c < n; ++c) {
        double v = 0.0;
        PGLOC_RETURN_IF_ERROR(
            Double(k, "I" + std::to_string(r + 1) + std::to_string(c + 1), &v));
        if (r == c && v < 0.0) {
          return Error("I" + std::to_string(r + 1) + std::to_string(c + 1),
                       "information diagonal must be >= 0");
        }
        (*m)(r, c) = v;
        (*m)(c, r) = v;
        ++k;
      }
    }
    return Status::Ok();
  }

 private:
  const std::string& path_;
  int line_;
  std::vector<std::string_view> tokens_;
};

Status ParseNodeMeta(const LineFields& f, Node* node) {
  const auto& t = f.tokens();
  if (t.size() != 7) {
    return f.Error("",
                   "expected '# PGLOC_NODE kind t_s distance_m vehicle "
                   "value'");
  }
  const std::string_view kind = t[2];
  if (kind == "origin") {
    node->kind = NodeKind::kOrigin;
  } else if (kind == "vehicle") {
    node->kind = NodeKind::kVehicle;
  } else if (kind == "gnss") {
    node->kind = NodeKind::kGnss;
  } else if (kind == "bias") {
    node->kind = NodeKind::kBias;
  } else {
    return f.Error("kind", "expected origin, vehicle, gnss or bias, got " +
                               QuoteForMessage(kind));
  }
  PGLOC_RETURN_IF_ERROR(f.Double(3, "t_s", &node->t_s));
  PGLOC_RETURN_IF_ERROR(f.Double(4, "distance_m", &node->distance_m));
  std::string reason;
  if (!ParseInt(t[5], &node->vehicle, &reason))
    return f.Error("vehicle", reason);
  PGLOC_RETURN_IF_ERROR(f.Double(6, "value", &node->value));
  return Status::Ok();
}

Status ParseEdgeMeta(const LineFields& f, Edge* edge) {
  const auto& t = f.tokens();
  if (t.size() != 7) {
    return f.Error("",
                   "expected '# PGLOC_EDGE kind loss loss_scale bias "
                   "duration_s'");
  }
  const std::string_view kind = t[2];
  if (kind == "odometry") {
    edge->kind = EdgeKind::kOdometry;
  } else if (kind == "gnss") {
    edge->kind = EdgeKind::kGnss;
  } else if (kind == "identity") {
    edge->kind = EdgeKind::kIdentity;
  } else if (kind == "bias_prior") {
    edge->kind = EdgeKind::kBiasPrior;
  } else if (kind == "bias_walk") {
    edge->kind = EdgeKind::kBiasWalk;
  } else {
    return f.Error("kind",
                   "expected odometry, gnss, identity, bias_prior or "
                   "bias_walk, got " +
                       QuoteForMessage(kind));
  }
  const std::string_view loss = t[3];
  if (loss == "none") {
    edge->loss = LossKind::kNone;
  } else if (loss == "huber") {
    edge->loss = LossKind::kHuber;
  } else if (loss == "cauchy") {
    edge->loss = LossKind::kCauchy;
  } else {
    return f.Error(
        "loss", "expected none, huber or cauchy, got " + QuoteForMessage(loss));
  }
  PGLOC_RETURN_IF_ERROR(f.Double(4, "loss_scale", &edge->loss_scale));
  if (!(edge->loss_scale > 0.0)) return f.Error("loss_scale", "must be > 0");
  std::string reason;
  if (!ParseInt(t[5], &edge->bias, &reason)) return f.Error("bias", reason);
  PGLOC_RETURN_IF_ERROR(f.Double(6, "duration_s", &edge->duration_s));
  return Status::Ok();
}

}  // namespace

std::string WriteG2o(const PoseGraph& graph, bool ceres_compatible) {
  if (graph.nodes.empty()) return "";
  return ceres_compatible ? WriteG2oCeres(graph) : WriteG2oNative(graph);
}

StatusOr<PoseGraph> ReadG2o(const std::string& path,
                            std::vector<std::string>* notes) {
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));

  std::map<int, FileVertex> vertices;
  std::vector<FileEdge> edges;
  std::vector<std::pair<int, int>> fixes;  // (id, line)
  std::optional<Node> node_meta;
  std::optional<Edge> edge_meta;
  int ignored_meta = 0;
  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    std::vector<std::string_view> tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;
    // "#PGLOC <line>": a line only pgloc reads (bias states).
    if (tokens[0] == "#PGLOC" && tokens.size() >= 2)
      tokens.erase(tokens.begin());
    const LineFields f(path, n, tokens);
    if (tokens[0].front() == '#') {
      if (tokens[0] == "#" && tokens.size() >= 2 &&
          (tokens[1] == "PGLOC_NODE" || tokens[1] == "PGLOC_EDGE")) {
        if (node_meta || edge_meta) ++ignored_meta;
        node_meta.reset();
        edge_meta.reset();
        if (tokens[1] == "PGLOC_NODE") {
          Node meta;
          PGLOC_RETURN_IF_ERROR(ParseNodeMeta(f, &meta));
          node_meta = meta;
        } else {
          Edge meta;
          PGLOC_RETURN_IF_ERROR(ParseEdgeMeta(f, &meta));
          edge_meta = meta;
        }
      }
      continue;
    }
    const std::string_view tag = tokens[0];
    if (tag == "VERTEX_SE2") {
      PGLOC_RETURN_IF_ERROR(f.CheckCount(5, "id x y theta"));
      int id = 0;
      PGLOC_RETURN_IF_ERROR(f.Id(1, "id", &id));
      FileVertex v;
      v.line = n;
      PGLOC_RETURN_IF_ERROR(f.Pose(2, &v.pose));
      if (vertices.count(id) > 0) {
        return f.Error("id", "duplicated vertex id " + std::to_string(id) +
                                 " (first at line " +
                                 std::to_string(vertices[id].line) + ")");
      }
      if (edge_meta) ++ignored_meta;
      v.meta = node_meta;
      vertices[id] = v;
    } else if (tag == "EDGE_SE2" || tag == "EDGE_PRIOR_SE2_XY" ||
               tag == "EDGE_PRIOR_SE2") {
      FileEdge e;
      e.line = n;
      if (tag == "EDGE_SE2") {
        PGLOC_RETURN_IF_ERROR(
            f.CheckCount(12, "i j dx dy dtheta I11 I12 I13 I22 I23 I33"));
        PGLOC_RETURN_IF_ERROR(f.Id(1, "i", &e.from_id));
        PGLOC_RETURN_IF_ERROR(f.Id(2, "j", &e.to_id));
        if (e.from_id == e.to_id) {
          return f.Error("j", "edge from a vertex to itself");
        }
        PGLOC_RETURN_IF_ERROR(f.Pose(3, &e.z));
        PGLOC_RETURN_IF_ERROR(f.Information(6, 3, &e.info));
      } else if (tag == "EDGE_PRIOR_SE2_XY") {
        PGLOC_RETURN_IF_ERROR(f.CheckCount(7, "id x y I11 I12 I22"));
        e.unary = true;
        PGLOC_RETURN_IF_ERROR(f.Id(1, "id", &e.to_id));
        PGLOC_RETURN_IF_ERROR(f.Double(2, "x", &e.z.x_m));
        PGLOC_RETURN_IF_ERROR(f.Double(3, "y", &e.z.y_m));
        PGLOC_RETURN_IF_ERROR(f.Information(4, 2, &e.info));
      } else {
        PGLOC_RETURN_IF_ERROR(
            f.CheckCount(11, "id x y theta I11 I12 I13 I22 I23 I33"));
        e.unary = true;
        PGLOC_RETURN_IF_ERROR(f.Id(1, "id", &e.to_id));
        PGLOC_RETURN_IF_ERROR(f.Pose(2, &e.z));
        PGLOC_RETURN_IF_ERROR(f.Information(5, 3, &e.info));
      }
      if (node_meta) ++ignored_meta;
      e.meta = edge_meta;
      edges.push_back(e);
    } else if (tag == "FIX") {
      if (tokens.size() < 2) return f.Error("", "FIX without a vertex id");
      for (size_t i = 1; i < tokens.size(); ++i) {
        int id = 0;
        PGLOC_RETURN_IF_ERROR(f.Id(i, "id", &id));
        if (vertices.count(id) == 0) {
          return f.Error("id", "FIX of unknown vertex " + std::to_string(id) +
                                   " (g2o needs the vertex defined first)");
        }
        fixes.emplace_back(id, n);
      }
      if (node_meta || edge_meta) ++ignored_meta;
    } else {
      return DataError(FormatLocation(
          path, n, std::string(tag),
          "unknown tag " + QuoteForMessage(tag) +
              " (pgloc reads VERTEX_SE2, EDGE_SE2, EDGE_PRIOR_SE2_XY, "
              "EDGE_PRIOR_SE2, FIX)"));
    }
    node_meta.reset();
    edge_meta.reset();
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (vertices.empty()) {
    return DataError(FormatLocation(path, 0, "", "no VERTEX_SE2 in the file"));
  }
  for (const FileEdge& e : edges) {
    for (int id : {e.from_id, e.to_id}) {
      if (id >= 0 && vertices.count(id) == 0) {
        return DataError(FormatLocation(
            path, e.line, e.unary ? "id" : (id == e.from_id ? "i" : "j"),
            "edge refers to unknown vertex " + std::to_string(id)));
      }
    }
  }

  std::set<int> fixed_ids;
  for (const auto& [id, l] : fixes) fixed_ids.insert(id);
  const bool has_prior = std::any_of(edges.begin(), edges.end(),
                                     [](const FileEdge& e) { return e.unary; });
  const int lowest = vertices.begin()->first;
  if (fixed_ids.empty() && !has_prior) {
    fixed_ids.insert(lowest);
    if (notes) {
      notes->push_back(path + ": no FIX line and no prior: vertex " +
                       std::to_string(lowest) +
                       " fixed (gauge), as Ceres' pose_graph_2d does");
    }
  }
  const bool lowest_is_origin =
      fixed_ids.count(lowest) > 0 && IsIdentity(vertices.begin()->second.pose);

  PoseGraph g;
  std::map<int, int> index;
  if (!lowest_is_origin) {
    Node origin;
    origin.kind = NodeKind::kOrigin;
    origin.fixed = true;
    g.nodes.push_back(origin);
    if (notes) {
      notes->push_back(path + ": vertex " + std::to_string(lowest) +
                       " is not a fixed vertex at the identity; a fixed "
                       "origin node was added as node 0");
    }
  }
  for (const auto& [id, v] : vertices) {
    Node node;
    if (v.meta) node = *v.meta;
    const bool is_origin = lowest_is_origin && g.nodes.empty();
    if (!v.meta) node.kind = is_origin ? NodeKind::kOrigin : NodeKind::kVehicle;
    node.world_T_node = v.pose;
    node.fixed = fixed_ids.count(id) > 0;
    index[id] = static_cast<int>(g.nodes.size());
    g.nodes.push_back(node);
  }
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    if (g.nodes[i].kind == NodeKind::kVehicle) {
      g.vehicle_nodes.push_back(static_cast<int>(i));
    }
  }
  for (const FileEdge& fe : edges) {
    Edge e;
    if (fe.meta) e = *fe.meta;
    e.from = fe.unary ? 0 : index[fe.from_id];
    e.to = index[fe.to_id];
    e.from_T_to = fe.z;
    e.information = fe.info;
    if (!fe.meta) e.kind = e.from == 0 ? EdgeKind::kGnss : EdgeKind::kOdometry;
    if (e.bias >= 0) {
      const auto it = index.find(e.bias);
      if (it == index.end()) {
        return DataError(FormatLocation(
            path, fe.line, "PGLOC_EDGE bias",
            "bias node " + std::to_string(e.bias) + " is not in the file"));
      }
      e.bias = it->second;
    }
    g.edges.push_back(e);
  }
  if (notes) {
    notes->push_back(path + ": g2o graph with " +
                     std::to_string(g.nodes.size()) + " nodes, " +
                     std::to_string(g.edges.size()) + " edges");
    if (ignored_meta > 0) {
      notes->push_back(path + ": " + std::to_string(ignored_meta) +
                       " PGLOC_ metadata comments did not precede a matching "
                       "line and were ignored");
    }
  }
  return g;
}

}  // namespace pgloc
