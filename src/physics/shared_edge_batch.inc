// The shared-edge batch (shared_edge.hpp) for one lane width: the including file defines, besides
// the lane operations of shared_edge_kernel.inc, kLanes, loadu(const double*), gather(base, idx,
// stride, offset) (base[idx[l] * stride + offset] per lane) and store_lanes(double*, V). It defines
// run_batch<Damping, Friction>, which does whole groups of kLanes entries and returns where it
// stopped; the caller does the rest with the scalar form (the same operations).
// NOLINTBEGIN
template <bool Damping, bool Friction>
void batch_group(const SliverBatch& B, std::size_t e, const ContactParams& p, double min_area, SliverRun& run) {
  const std::uint32_t* I = B.i.data() + e;
  const std::uint32_t* J = B.j.data() + e;
  const double* verts = run.verts;
  SliverIn in;
  in.a1x = gather(verts, B.va1.data() + e, 2, 0);
  in.a1y = gather(verts, B.va1.data() + e, 2, 1);
  in.a2x = gather(verts, B.va2.data() + e, 2, 0);
  in.a2y = gather(verts, B.va2.data() + e, 2, 1);
  in.b1x = gather(verts, B.vb1.data() + e, 2, 0);
  in.b1y = gather(verts, B.vb1.data() + e, 2, 1);
  in.b2x = gather(verts, B.vb2.data() + e, 2, 0);
  in.b2y = gather(verts, B.vb2.data() + e, 2, 1);
  in.dphi = gather(run.pos, I, 3, 2) - gather(run.pos, J, 3, 2);
  in.w = loadu(B.w.data() + e);
  in.inv_w = loadu(B.inv_w.data() + e);
  in.ki1 = loadu(B.ki1.data() + e);
  in.ki2 = loadu(B.ki2.data() + e);
  in.dj1s = loadu(B.dj1s.data() + e);
  in.dj1y = loadu(B.dj1y.data() + e);
  in.dj2s = loadu(B.dj2s.data() + e);
  in.dj2y = loadu(B.dj2y.data() + e);
  in.f0s = loadu(B.f0s.data() + e);
  in.f0y = loadu(B.f0y.data() + e);
  in.inv_f0sq = loadu(B.inv_f0sq.data() + e);
  in.h_max = loadu(B.h_max.data() + e);
  in.kappa = loadu(B.kappa.data() + e);
  const SliverOut o = sliver_core(in, min_area);
  SliverBodies bodies;
  bodies.rix = gather(run.pos, I, 3, 0);
  bodies.riy = gather(run.pos, I, 3, 1);
  bodies.rjx = gather(run.pos, J, 3, 0);
  bodies.rjy = gather(run.pos, J, 3, 1);
  bodies.vix = gather(run.vel, I, 3, 0);
  bodies.viy = gather(run.vel, I, 3, 1);
  bodies.wi = gather(run.vel, I, 3, 2);
  bodies.vjx = gather(run.vel, J, 3, 0);
  bodies.vjy = gather(run.vel, J, 3, 1);
  bodies.wj = gather(run.vel, J, 3, 2);
  bodies.damp = loadu(B.damp.data() + e);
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
  for (std::size_t l = 0; l < kLanes; ++l) {
    run.push[B.slot[e + l]] = Push{fx[l], fy[l], {ti[l], tj[l]}};
    run.pe += pel[l];
    run.pd += pdis[l];
    run.max_area = area[l] > run.max_area ? area[l] : run.max_area;
    const auto code = static_cast<std::uint8_t>(st[l]);
    run.contacts += code == kSliverContact;
    run.status[e + l] = code;
  }
}

template <bool Damping, bool Friction>
std::size_t run_batch(const SliverBatch& B, std::size_t begin, std::size_t end, const ContactParams& p,
                      double min_area, SliverRun& run) {
  std::size_t e = begin;
  for (; e + kLanes <= end; e += kLanes) batch_group<Damping, Friction>(B, e, p, min_area, run);
  return e;
}
// NOLINTEND
