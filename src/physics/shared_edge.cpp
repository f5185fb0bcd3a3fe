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
  unfold();
  for (auto& v : u_) v.clear();
  for (auto& v : d_) v.clear();
  n_ = 0;
}

void SliverBatch::add(std::uint32_t s, std::uint32_t gi, std::uint32_t gj, const std::uint32_t v[4], double d,
                      const SharedEdgeRest& r) {
  const std::uint32_t us[kU] = {s, 3 * gi, 3 * gj, 2 * v[0], 2 * v[1], 2 * v[2], 2 * v[3]};
  const double ds[kD] = {d, r.w, r.inv_w, r.ki1, r.ki2, r.dj1s, r.dj1y, r.dj2s, r.dj2y, r.f0s, r.f0y, r.inv_f0sq, r.h_max, r.kappa};
  for (std::size_t k = 0; k < kU; ++k) u_[k].push_back(us[k]);
  for (std::size_t k = 0; k < kD; ++k) d_[k].push_back(ds[k]);
  ++n_;
}

void SliverBatch::pack() {
  // Stride ≡ 64 bytes (mod 4 KiB), and room for a whole vector past the end of each array.
  auto stride = [](std::size_t n, std::size_t per_line, std::size_t per_page) {
    std::size_t s = (n + 2 * per_line + per_page - 1) / per_page * per_page + per_line;
    return s;
  };
  const std::size_t su = stride(n_, 16, 1024), sd = stride(n_, 8, 512);
  ubuf_.assign(su * kU + 16, 0);
  dbuf_.assign(sd * kD + 8, 0.0);
  const std::uint32_t* ub[kU];
  const double* db[kD];
  for (std::size_t k = 0; k < kU; ++k) {
    std::copy(u_[k].begin(), u_[k].end(), ubuf_.begin() + static_cast<std::ptrdiff_t>(k * su));
    ub[k] = ubuf_.data() + k * su;
  }
  for (std::size_t k = 0; k < kD; ++k) {
    std::copy(d_[k].begin(), d_[k].end(), dbuf_.begin() + static_cast<std::ptrdiff_t>(k * sd));
    db[k] = dbuf_.data() + k * sd;
  }
  slot = ub[0]; i3 = ub[1]; j3 = ub[2]; va1 = ub[3]; va2 = ub[4]; vb1 = ub[5]; vb2 = ub[6];
  damp = db[0]; w = db[1]; inv_w = db[2]; ki1 = db[3]; ki2 = db[4]; dj1s = db[5]; dj1y = db[6]; dj2s = db[7];
  dj2y = db[8]; f0s = db[9]; f0y = db[10]; inv_f0sq = db[11]; h_max = db[12]; kappa = db[13];
}

void SliverBatch::fold(const std::vector<std::uint32_t>& beam, const BeamLanes& lanes) {
  // As pack(): stride ≡ 64 bytes (mod 4 KiB); the doubles continue the page offsets of pack's 14.
  const std::size_t su = (n_ + 32 + 1023) / 1024 * 1024 + 16, sd = (n_ + 16 + 511) / 512 * 512 + 8;
  fbuf_u_.assign(su + 16, 0);
  fbuf_d_.assign(sd * 7 + 8 * kD + 8, 0.0);
  for (std::size_t e = 0; e < n_; ++e) fbuf_u_[e] = beam[e];
  const std::vector<double>* src[7] = {&lanes.l0, &lanes.EA, &lanes.k, &lanes.half_EA_l0, &lanes.EA_l0, &lanes.e0x, &lanes.e0y};
  const double* db[7];
  for (std::size_t q = 0; q < 7; ++q) {
    double* a = fbuf_d_.data() + 8 * kD + q * sd;
    for (std::size_t e = 0; e < n_; ++e) a[e] = (*src[q])[beam[e]];
    db[q] = a;
  }
  bslot = fbuf_u_.data();
  l0 = db[0]; EA = db[1]; bk = db[2]; half_EA_l0 = db[3]; EA_l0 = db[4]; e0x = db[5]; e0y = db[6];
}

template <bool Damping, bool Friction, bool KV>
void folded_batch_scalar(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run) {
  run_folded<Damping, Friction, KV>(b, begin, end, p, min_area, run);
}

template void folded_batch_scalar<false, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<false, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<false, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<false, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<true, false, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<true, false, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<true, true, false>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);
template void folded_batch_scalar<true, true, true>(const SliverBatch&, std::size_t, std::size_t, const ContactParams&, double, SliverRun&);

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
