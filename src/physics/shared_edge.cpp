#include "physics/shared_edge.hpp"

#include <algorithm>
#include <cmath>

namespace crackle::physics {

namespace {

// The kernel's lane operations for one lane (shared_edge_kernel.inc).
using V = double;
using M = bool;
inline V splat(double x) { return x; }
inline M lt(V a, V b) { return a < b; }
inline M le(V a, V b) { return a <= b; }
inline M eq(V a, V b) { return a == b; }
inline M both(M a, M b) { return a && b; }
inline M either(M a, M b) { return a || b; }
inline M but_not(M a, M b) { return a && !b; }
inline V sel(M m, V a, V b) { return m ? a : b; }
inline V vsqrt(V a) { return std::sqrt(a); }
inline V vabs(V a) { return std::abs(a); }
inline V keep(M m, V a) { return m ? a : 0.0; }
constexpr std::size_t kLanes = 1;
inline V loadu(const double* p) { return *p; }
inline V gather(const double* base, const std::uint32_t* idx) { return base[idx[0]]; }
inline void store_lanes(double* p, V v) { *p = v; }

#include "physics/shared_edge_kernel.inc"
#include "physics/shared_edge_batch.inc"

}  // namespace

SharedEdgeRest shared_edge_rest(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const geometry::SharedEdgeCert& cert,
                                const geometry::ChainIndex& c) {
  SharedEdgeRest r;
  if (cert.i0 < 0 || !(cert.kappa >= 0.0)) return r;
  const Vec2 A0 = Pi[c.a[0]], A1 = Pi[c.a[1]], A2 = Pi[c.a[2]], A3 = Pi[c.a[3]];
  const Vec2 B0 = Pj[c.b[0]], B1 = Pj[c.b[1]], B2 = Pj[c.b[2]], B3 = Pj[c.b[3]];
  const double w = (A2 - A1).norm();
  if (!(w > 0.0)) return r;
  const Vec2 e = (A2 - A1) / w, m(-e.y(), e.x());
  auto frame = [&](const Vec2& x) { return Vec2(e.dot(x - A1), m.dot(x - A1)); };
  const Vec2 a0 = frame(A0), a3 = frame(A3), b0 = frame(B0), b1 = frame(B1), b2 = frame(B2), b3 = frame(B3);
  // The outer chain vertices must lie strictly off the shared-edge line, on their own grain's side.
  const double clear = std::min({a0.y(), a3.y(), -b0.y(), -b3.y()});
  if (!(clear > 0.0)) return r;
  r.w = w;
  r.inv_w = 1.0 / w;
  r.ki1 = a0.x() / a0.y();                // the line A0 → A1 through A1 = (0, 0)
  r.ki2 = (a3.x() - w) / a3.y();          // the line A2 → A3 through A2 = (w, 0)
  r.dj1s = b3.x() - b2.x();
  r.dj1y = b3.y() - b2.y();
  r.dj2s = b1.x() - b0.x();
  r.dj2y = b1.y() - b0.y();
  r.f0s = b1.x() - b2.x();
  r.f0y = b1.y() - b2.y();
  r.inv_f0sq = 1.0 / (r.f0s * r.f0s + r.f0y * r.f0y);
  r.h_max = 0.5 * clear;
  r.kappa = cert.kappa;
  return r;
}

Sliver shared_edge_overlap(const Vec2& A1, const Vec2& A2, const Vec2& B1, const Vec2& B2, double delta_phi,
                           const SharedEdgeRest& rest, double min_area) {
  Sliver out;
  if (!rest.valid()) {
    out.status = SliverStatus::fallback;
    return out;
  }
  const SliverIn in{A1.x(), A1.y(), A2.x(), A2.y(), B1.x(), B1.y(), B2.x(), B2.y(), delta_phi,
                    rest.w, rest.inv_w, rest.ki1, rest.ki2, rest.dj1s, rest.dj1y, rest.dj2s, rest.dj2y,
                    rest.f0s, rest.f0y, rest.inv_f0sq, rest.h_max, rest.kappa};
  const SliverOut o = sliver_core(in, min_area);
  out.rotation = o.rot;
  if (o.fallback) {
    out.status = SliverStatus::fallback;
    return out;
  }
  if (!o.contact) return out;
  out.status = SliverStatus::contact;
  geometry::Overlap& ov = out.overlap;
  ov.area = o.area;
  ov.centroid = Vec2(o.cx, o.cy);
  ov.normal = Vec2(o.nx, o.ny);
  ov.s1 = ov.s2 = ov.centroid;
  ov.n_crossings = 2;
  ov.valid = true;
  return out;
}

void SliverBatch::clear() {
  for (auto* v : {&slot, &i3, &j3, &va1, &va2, &vb1, &vb2}) v->clear();
  for (auto* v : {&damp, &w, &inv_w, &ki1, &ki2, &dj1s, &dj1y, &dj2s, &dj2y, &f0s, &f0y, &inv_f0sq, &h_max, &kappa})
    v->clear();
}

void SliverBatch::add(std::uint32_t s, std::uint32_t gi, std::uint32_t gj, const std::uint32_t v[4], double d,
                      const SharedEdgeRest& r) {
  slot.push_back(s);
  i3.push_back(3 * gi);
  j3.push_back(3 * gj);
  va1.push_back(2 * v[0]);
  va2.push_back(2 * v[1]);
  vb1.push_back(2 * v[2]);
  vb2.push_back(2 * v[3]);
  damp.push_back(d);
  w.push_back(r.w);
  inv_w.push_back(r.inv_w);
  ki1.push_back(r.ki1);
  ki2.push_back(r.ki2);
  dj1s.push_back(r.dj1s);
  dj1y.push_back(r.dj1y);
  dj2s.push_back(r.dj2s);
  dj2y.push_back(r.dj2y);
  f0s.push_back(r.f0s);
  f0y.push_back(r.f0y);
  inv_f0sq.push_back(r.inv_f0sq);
  h_max.push_back(r.h_max);
  kappa.push_back(r.kappa);
}

template <bool Damping, bool Friction>
void sliver_batch_scalar(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run) {
  run_batch<Damping, Friction>(b, begin, end, p, min_area, run);
}

template void sliver_batch_scalar<false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_scalar<true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_scalar<false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void sliver_batch_scalar<true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

}  // namespace crackle::physics
