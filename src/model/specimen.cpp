#include "model/specimen.hpp"

#include <numeric>

namespace crackle::model {

std::vector<Vec2> Plate::corners() const {
  const double h = 0.5 * side;
  return {centre + Vec2{-h, -h}, centre + Vec2{h, -h}, centre + Vec2{h, h}, centre + Vec2{-h, h}};
}

std::vector<Vec2> Specimen::initial_polygon(std::size_t g) const {
  std::vector<Vec2> out;
  for (const Vec2& v : local_vertices(g)) out.push_back(grains[g].centroid + v);
  return out;
}

double Specimen::mean_grain_area() const {
  if (grains.empty()) return 0.0;
  double a = 0.0;
  for (const auto& g : grains) a += g.area;
  return a / static_cast<double>(grains.size());
}

}  // namespace crackle::model
