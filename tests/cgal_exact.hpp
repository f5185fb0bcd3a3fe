// The exact reference for the clipping tests: the area of P ∩ Q from CGAL's Boolean
// intersection on an exact kernel (outer boundaries plus holes, which a convex pair never has).
#pragma once
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <iterator>
#include <vector>

#include "geometry/convex.hpp"

namespace crackle::test {

inline double exact_intersection_area(const std::vector<geometry::Vec2>& P, const std::vector<geometry::Vec2>& Q) {
  using K = CGAL::Exact_predicates_exact_constructions_kernel;
  auto to_cgal = [](const std::vector<geometry::Vec2>& p) {
    CGAL::Polygon_2<K> c;
    for (const auto& v : p) c.push_back(K::Point_2(v.x(), v.y()));
    return c;
  };
  std::vector<CGAL::Polygon_with_holes_2<K>> res;
  CGAL::intersection(to_cgal(P), to_cgal(Q), std::back_inserter(res));
  K::FT a = 0;
  for (const auto& pwh : res) {
    a += pwh.outer_boundary().area();
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) a += h->area();
  }
  return CGAL::to_double(a);
}

}  // namespace crackle::test
