#include "model/snapshot.hpp"

#include <cmath>

namespace crackle::model {

std::vector<Vec2> Snapshot::polygon(std::size_t g) const {
  const auto local = specimen->local_vertices(g);
  const double c = std::cos(angle[g]), s = std::sin(angle[g]);
  std::vector<Vec2> out;
  out.reserve(local.size());
  for (const Vec2& v : local) out.emplace_back(position[g].x() + c * v.x() - s * v.y(),
                                               position[g].y() + s * v.x() + c * v.y());
  return out;
}

std::vector<Vec2> Snapshot::plate_polygon(std::size_t p) const {
  Plate moved = specimen->plates[p];
  moved.centre = plate_centre[p];
  return moved.corners();
}

}  // namespace crackle::model
