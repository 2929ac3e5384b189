#include "model/obt_block.h"

#include <stdexcept>

namespace dda {

Polyhedron build_obt_polyhedron(const ObtGrid& g, const std::vector<double>& z, double base_z) {
  if (g.first_top_vertex != 0 || g.start_fid != 0)
    throw std::invalid_argument("build_obt_polyhedron: expects first_top_vertex = start_fid = 0");
  if (static_cast<long long>(z.size()) != g.vertex_count())
    throw std::invalid_argument("build_obt_polyhedron: elevation count does not match the grid");
  Polyhedron p;
  p.vertices.reserve(static_cast<size_t>(g.vertex_count()) + 4);
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r)
      p.vertices.emplace_back(g.vertex_x(c), g.vertex_y(r), z[static_cast<size_t>(g.vertex_id(c, r))]);
  const int b00 = static_cast<int>(g.vertex_count()), b10 = b00 + 1, b11 = b00 + 2, b01 = b00 + 3;  // base corners
  p.vertices.emplace_back(g.x0, g.y0, base_z);
  p.vertices.emplace_back(g.x1(), g.y0, base_z);
  p.vertices.emplace_back(g.x1(), g.y1(), base_z);
  p.vertices.emplace_back(g.x0, g.y1(), base_z);

  p.faces.reserve(static_cast<size_t>(g.triangle_count()) + 5);
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      const int v00 = g.vertex_id(c, r), v10 = g.vertex_id(c + 1, r);
      const int v11 = g.vertex_id(c + 1, r + 1), v01 = g.vertex_id(c, r + 1);
      p.faces.push_back({v00, v10, v11});
      p.faces.push_back({v00, v11, v01});
    }
  // Side walls, each counter-clockwise seen from outside.
  std::vector<int> south{b00, b10};  // y = y0, outward -y: base edge left to right, top right to left
  for (int c = g.ncols; c >= 0; --c) south.push_back(g.vertex_id(c, 0));
  std::vector<int> east{b10, b11};   // x = x1, outward +x
  for (int r = g.nrows; r >= 0; --r) east.push_back(g.vertex_id(g.ncols, r));
  std::vector<int> north{b11, b01};  // y = y1, outward +y
  for (int c = 0; c <= g.ncols; ++c) north.push_back(g.vertex_id(c, g.nrows));
  std::vector<int> west{b01, b00};   // x = x0, outward -x
  for (int r = 0; r <= g.nrows; ++r) west.push_back(g.vertex_id(0, r));
  p.faces.push_back(std::move(south));
  p.faces.push_back(std::move(east));
  p.faces.push_back(std::move(north));
  p.faces.push_back(std::move(west));
  p.faces.push_back({b00, b01, b11, b10});  // base, outward -z
  return p;
}

}  // namespace dda
