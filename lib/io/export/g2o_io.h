// The pose graph as a g2o file, and a reader so pgloc can optimise .g2o
// files too.
//
// Tags (g2o types_slam2d, as registered by g2o and written by its
// VertexSE2 / EdgeSE2 / EdgeSE2XYPrior):
//   VERTEX_SE2 id x y theta
//   EDGE_SE2 i j dx dy dtheta I11 I12 I13 I22 I23 I33
//   EDGE_PRIOR_SE2_XY id x y I11 I12 I22      (EdgeSE2XYPrior, unary)
//   EDGE_PRIOR_SE2 id x y theta I11 ... I33   (EdgeSE2Prior, unary; read only)
//   FIX id [id ...]                            (after the vertices)
// Information matrices are upper triangles, row-major, in the edge frame,
// which is what PoseGraph::Edge::information holds: g2o's EdgeSE2 error is
// (Z^-1 * Xi^-1 * Xj).toVector(), the chart of pgloc's residual (see
// solve/factors/relative_pose_factor.h), and EdgeSE2XYPrior's error is
// t_j - z. So g2o optimises exactly pgloc's cost.
//
// WriteG2o (default): every node as VERTEX_SE2 (id = node index), one FIX
// line with the fixed nodes, every edge as EDGE_SE2, except an edge from a
// fixed node at the identity (the UTM origin) whose measured heading is 0
// and whose information has no heading row/column (a GNSS edge): it becomes
// EDGE_PRIOR_SE2_XY on its target. pgloc metadata g2o does not model (node
// kind, time, distance, vehicle index; edge kind, robust loss) goes into
// comment lines "# PGLOC_NODE ..." / "# PGLOC_EDGE ..." just before the line
// they describe; g2o skips '#' lines. Scalar yaw-rate bias states
// (NodeKind::kBias) have no g2o vertex type: they and their prior / random
// walk edges are written as "#PGLOC VERTEX_SE2 ..." / "#PGLOC EDGE_SE2 ..."
// lines, which only pgloc reads, and g2o sees the odometry edges without the
// bias correction (so with bias estimation on, g2o's optimum is not pgloc's).
// Numbers are written in the shortest form that reads back exactly.
//
// WriteG2o(graph, /*ceres_compatible=*/true): only VERTEX_SE2 and EDGE_SE2
// lines, no comments and no FIX, as Ceres' examples/slam/pose_graph_2d reads
// (it fixes the vertex with the lowest id, which is node 0, the origin).
// Bias states and their edges are left out. Other fixed nodes are removed
// and each edge out of one (fixed F -> j, as
// G3's GNSS nodes) is written as an edge 0 -> j with measurement X_F * Z,
// which has exactly the same residual. An edge into a fixed node other than
// 0 cannot be rewritten exactly; the node is then kept and tied to vertex 0
// by an EDGE_SE2 with its pose and information 1e12 (pgloc graphs never do
// this). Ceres' 2D residual does not rotate the translation error by the
// measured heading (r = R_a^T (p_b - p_a) - p_ab, g2o / pgloc: R_z^T of that),
// so information is written as B Omega B^T with B = diag(R(dtheta), 1),
// which makes the two costs equal. (The example takes the square root of the
// information as its Cholesky factor L and weights by L, so its cost equals
// ours only when the written information is diagonal; GNSS edges from the
// origin always are.)
//
// ReadG2o: VERTEX_SE2, EDGE_SE2, EDGE_PRIOR_SE2_XY, EDGE_PRIOR_SE2, FIX and
// '#' comments (with the PGLOC_ metadata if present); any other tag is an
// error naming file and line. Vertex ids may be any distinct integers >= 0;
// they map to node indices in increasing id order. If the lowest vertex is
// fixed (or nothing is fixed and there are no priors, in which case it is
// fixed, as Ceres and g2o's tools do) and at the identity, it is the origin
// (node 0); else a fixed origin node at the identity is inserted as node 0.
// Unary priors become edges from node 0 (EDGE_PRIOR_SE2_XY: measurement
// (x, y, 0), heading information 0). Without metadata, nodes are vehicle
// nodes with t_s = 0, edges from the origin are GNSS edges, other edges
// odometry. Errors name file, line and field: wrong field count, non-numeric
// or non-finite values, a duplicated vertex id, an edge or FIX naming an
// unknown vertex, an edge from a vertex to itself, information with a
// negative diagonal.
#ifndef PGLOC_IO_EXPORT_G2O_IO_H_
#define PGLOC_IO_EXPORT_G2O_IO_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"

namespace pgloc {

std::string WriteG2o(const PoseGraph& graph, bool ceres_compatible = false);

StatusOr<PoseGraph> ReadG2o(const std::string& path,
                            std::vector<std::string>* notes = nullptr);

}  // namespace pgloc

#endif  // PGLOC_IO_EXPORT_G2O_IO_H_
