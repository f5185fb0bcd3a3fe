// The shared-edge batch (shared_edge.hpp) for one lane width: the including file defines, besides
// the lane operations of shared_edge_kernel.inc, kLanes, loadu(const double*), gather(base, idx)
// (base[idx[l]] per lane) and store_lanes(double*, V). It defines
// run_batch<Damping, Friction>, which does whole groups of kLanes entries and returns where it
// stopped; the caller does the rest with the scalar form (the same operations).
// NOLINTBEGIN
/// Sums in entry order, kept in registers (a store through run.push could alias run's doubles).
struct BatchSums {
  double pe = 0.0, pd = 0.0, max_area = 0.0;
  std::uint64_t contacts = 0;
};

template <bool Damping, bool Friction>
[[gnu::always_inline]] inline void batch_group(const SliverBatch& B, std::size_t e, const ContactParams& p,
                                               double min_area, const SliverRun& run, Push* push,
                                               std::uint8_t* status, BatchSums& sums) {
  const std::uint32_t* I = B.i3 + e;
  const std::uint32_t* J = B.j3 + e;
  const double* verts = run.verts;
  SliverIn in;
  in.a1x = gather(verts + 0, B.va1 + e);
  in.a1y = gather(verts + 1, B.va1 + e);
  in.a2x = gather(verts + 0, B.va2 + e);
  in.a2y = gather(verts + 1, B.va2 + e);
  in.b1x = gather(verts + 0, B.vb1 + e);
  in.b1y = gather(verts + 1, B.vb1 + e);
  in.b2x = gather(verts + 0, B.vb2 + e);
  in.b2y = gather(verts + 1, B.vb2 + e);
  in.dphi = gather(run.pos + 2, I) - gather(run.pos + 2, J);
  in.w = loadu(B.w + e);
  in.inv_w = loadu(B.inv_w + e);
  in.ki1 = loadu(B.ki1 + e);
  in.ki2 = loadu(B.ki2 + e);
  in.dj1s = loadu(B.dj1s + e);
  in.dj1y = loadu(B.dj1y + e);
  in.dj2s = loadu(B.dj2s + e);
  in.dj2y = loadu(B.dj2y + e);
  in.f0s = loadu(B.f0s + e);
  in.f0y = loadu(B.f0y + e);
  in.inv_f0sq = loadu(B.inv_f0sq + e);
  in.h_max = loadu(B.h_max + e);
  in.kappa = loadu(B.kappa + e);
  const SliverOut o = sliver_core(in, min_area);
  SliverBodies bodies;
  bodies.rix = gather(run.pos + 0, I);
  bodies.riy = gather(run.pos + 1, I);
  bodies.rjx = gather(run.pos + 0, J);
  bodies.rjy = gather(run.pos + 1, J);
  bodies.vix = gather(run.vel + 0, I);
  bodies.viy = gather(run.vel + 1, I);
  bodies.wi = gather(run.vel + 2, I);
  bodies.vjx = gather(run.vel + 0, J);
  bodies.vjy = gather(run.vel + 1, J);
  bodies.wj = gather(run.vel + 2, J);
  bodies.damp = loadu(B.damp + e);
  const SliverForce f = sliver_force<Damping, Friction>(o, bodies, p);
  alignas(64) double fx[kLanes], fy[kLanes], ti[kLanes], tj[kLanes], pel[kLanes], pdis[kLanes], area[kLanes], st[kLanes];
  store_lanes(fx, f.fjx);
  store_lanes(fy, f.fjy);
  store_lanes(ti, f.tau_i);
  store_lanes(tj, f.tau_j);
  store_lanes(pel, f.p_el);
  store_lanes(pdis, f.p_dis);
  store_lanes(area, keep(o.contact, o.area));
  store_lanes(st, sel(o.fallback, sel(o.rot, splat(double{kSliverRotation}), splat(double{kSliverFallback})),
                      sel(o.contact, splat(double{kSliverContact}), splat(double{kSliverNone}))));
  // In entry order, whatever the width: the same sums.
  const std::uint32_t* slot = B.slot + e;
  for (std::size_t l = 0; l < kLanes; ++l) {
    push[slot[l]] = Push{fx[l], fy[l], {ti[l], tj[l]}};
    sums.pe += pel[l];
    sums.pd += pdis[l];
    sums.max_area = area[l] > sums.max_area ? area[l] : sums.max_area;
    const auto code = static_cast<std::uint8_t>(st[l]);
    sums.contacts += code == kSliverContact;
    status[e + l] = code;
  }
}

template <bool Damping, bool Friction>
std::size_t run_batch(const SliverBatch& B, std::size_t begin, std::size_t end, const ContactParams& p,
                      double min_area, SliverRun& run) {
  std::size_t e = begin;
  BatchSums sums{run.pe, run.pd, run.max_area, run.contacts};
  Push* const push = run.push;
  std::uint8_t* const status = run.status;
  for (; e + kLanes <= end; e += kLanes) batch_group<Damping, Friction>(B, e, p, min_area, run, push, status, sums);
  run.pe = sums.pe;
  run.pd = sums.pd;
  run.max_area = sums.max_area;
  run.contacts = sums.contacts;
  return e;
}
// NOLINTEND
