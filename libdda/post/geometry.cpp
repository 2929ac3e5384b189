// Block geometry for post-processing: shapes at a frame, plan outlines (vertical lines: geom/vertical_lines.h).
#include <algorithm>
#include <cmath>
#include <map>

#include "post/post_process.h"
#include "sim/block_state.h"

namespace dda {

std::vector<Vec3> frame_vertices(const Results& r, const ResultsFrame& f, size_t block) {
  const ResultsBlockFrame& b = f.blocks.at(block);
  if (!b.vertices.empty()) return b.vertices;
  const ResultsBlockInfo& info = r.blocks.at(block);
  // From the first frame's pose when it has the block's vertices (it always does): the header's
  // are taken after the start-of-run equilibrium, whose small rotation `rotation` already counts.
  const ResultsBlockFrame* first = r.frames.empty() ? nullptr : &r.frames.front().blocks.at(block);
  if (first && first->vertices.empty()) first = nullptr;
  const Mat3 R = rotation_matrix(b.rotation) * (first ? Mat3(rotation_matrix(first->rotation).transpose()) : Mat3(Mat3::Identity()));
  const Vec3 c0 = first ? first->centroid : info.centroid;
  std::vector<Vec3> out;
  out.reserve(info.vertices.size());
  for (const Vec3& v : first ? first->vertices : info.vertices) out.push_back(b.centroid + R * (v - c0));
  return out;
}

bool frame_shapes_exact(const Results& r, const ResultsFrame& f) {
  for (size_t b = 0; b < f.blocks.size(); ++b)
    if (f.blocks[b].vertices.empty() && (b >= r.settings.block_models.size() || r.settings.block_models[b] == "deformable"))
      return false;
  return true;
}

std::vector<std::pair<int, int>> footprint_edges(const std::vector<Vec3>& vertices,
                                                 const std::vector<std::vector<int>>& faces) {
  Polyhedron p{vertices, faces};
  std::vector<bool> up(faces.size());
  std::map<std::pair<int, int>, size_t> edge_face;
  for (size_t f = 0; f < faces.size(); ++f) {
    up[f] = face_normal(p, static_cast<int>(f)).z() > 1e-9;
    for (size_t k = 0; k < faces[f].size(); ++k)
      edge_face[{faces[f][k], faces[f][(k + 1) % faces[f].size()]}] = f;
  }
  std::vector<std::pair<int, int>> out;
  for (size_t f = 0; f < faces.size(); ++f) {
    if (!up[f]) continue;
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      const auto it = edge_face.find({b, a});
      if (it == edge_face.end() || !up[it->second]) out.emplace_back(a, b);
    }
  }
  return out;
}

}  // namespace dda
