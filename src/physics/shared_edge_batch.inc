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
/// The folded form (contact.bonded_overlap = "shared_edge" with the pair's beam intact): per entry
/// the beam force law (beam_force_e0, the operations of beam_batch.cpp's AVX2 kernel lane by lane)
/// and the sliver, from one gather of the two grains' poses and velocities, written as one push,
/// beam + sliver, to the beam's place (B.bslot). A lane whose beam needs the library atan2 or an
/// angle wrap takes beam_force_e0 in the lane loop (the same in every width). Sums in entry order:
/// the beams' energies and powers into run.u, run.pb, the slivers' as run_batch's.
template <bool Damping, bool Friction, bool KV>
[[gnu::always_inline]] inline void folded_group(const SliverBatch& B, std::size_t e, const ContactParams& p,
                                                double min_area, const SliverRun& run, Push* bpush,
                                                std::uint8_t* status, BatchSums& sums, double& u, double& pb,
                                                std::size_t count = kLanes) {
  const std::uint32_t* I = B.i3 + e;
  const std::uint32_t* J = B.j3 + e;
  const double* verts = run.verts;
  const V zero = splat(0.0);
  SliverIn in;
  in.a1x = gather(verts + 0, B.va1 + e);
  in.a1y = gather(verts + 1, B.va1 + e);
  in.a2x = gather(verts + 0, B.va2 + e);
  in.a2y = gather(verts + 1, B.va2 + e);
  in.b1x = gather(verts + 0, B.vb1 + e);
  in.b1y = gather(verts + 1, B.vb1 + e);
  in.b2x = gather(verts + 0, B.vb2 + e);
  in.b2y = gather(verts + 1, B.vb2 + e);
  const V phi_i = gather(run.pos + 2, I), phi_j = gather(run.pos + 2, J);
  in.dphi = phi_i - phi_j;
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
  // The beam, as beam_force_e0.
  const V dx = bodies.rjx - bodies.rix, dy = bodies.rjy - bodies.riy;
  const V len = vsqrt(dx * dx + dy * dy);
  const V il = splat(1.0) / len;
  const V ex = dx * il, ey = dy * il;
  const V e0x = loadu(B.e0x + e), e0y = loadu(B.e0y + e);
  const V cy = e0x * dy - e0y * dx, cx = e0x * dx + e0y * dy;
  M ok = both(lt(zero, cx), lt(vabs(cy), splat(0.4375) * cx));  // chord_atan2's polynomial branch
  const V t = cy / sel(ok, cx, splat(1.0));
  const V z = t * t, w = z * z;
  V q1 = w * splat(1.62858201153657823623e-02);
  q1 = w * (splat(4.97687799461593236017e-02) + q1);
  q1 = w * (splat(6.66107313738753120669e-02) + q1);
  q1 = w * (splat(9.09088713343650656196e-02) + q1);
  q1 = w * (splat(1.42857142725034663711e-01) + q1);
  const V s1 = z * (splat(3.33333333333329318027e-01) + q1);
  V q2 = w * splat(-3.65315727442169155270e-02);
  q2 = w * (splat(-5.83357013379057348645e-02) + q2);
  q2 = w * (splat(-7.69187620504482999495e-02) + q2);
  q2 = w * (splat(-1.11111104054623557880e-01) + q2);
  const V s2 = w * (splat(-1.99999999998764832476e-01) + q2);
  const V beta = t - t * (s1 + s2);
  const V l0 = loadu(B.l0 + e);
  const V eps = (len - l0) / l0;
  V t1 = phi_i - beta, t2 = phi_j - beta;
  // wrap_angle leaves a in (-π, π] unchanged.
  const V pi = splat(3.141592653589793), mpi = splat(-3.141592653589793);
  ok = both(ok, both(both(le(t1, pi), lt(mpi, t1)), both(le(t2, pi), lt(mpi, t2))));
  const V k = loadu(B.bk + e);
  const V energy = loadu(B.half_EA_l0 + e) * eps * eps + splat(2.0) * k * (t1 * t1 + t1 * t2 + t2 * t2);
  V ee = eps, power = zero;
  if constexpr (KV) {
    const V dvx = bodies.vjx - bodies.vix, dvy = bodies.vjy - bodies.viy;
    const V eps_dot = (ex * dvx + ey * dvy) / l0;
    const V beta_dot = (ex * dvy - ey * dvx) * il;
    const V t1_dot = bodies.wi - beta_dot, t2_dot = bodies.wj - beta_dot;
    const V eta = splat(run.eta);
    ee = ee + eta * eps_dot;
    t1 = t1 + eta * t1_dot;
    t2 = t2 + eta * t2_dot;
    power = eta * (loadu(B.EA_l0 + e) * eps_dot * eps_dot +
                   splat(4.0) * k * (t1_dot * t1_dot + t1_dot * t2_dot + t2_dot * t2_dot));
  }
  const V N = loadu(B.EA + e) * ee;
  const V Q = splat(6.0) * k * (t1 + t2) * il;
  const V mk = zero - k;
  const V mi = mk * (splat(4.0) * t1 + splat(2.0) * t2);
  const V mj = mk * (splat(2.0) * t1 + splat(4.0) * t2);
  const V bfx = (zero - Q) * ey - N * ex, bfy = Q * ex - N * ey;
  alignas(64) double fx[kLanes], fy[kLanes], ti[kLanes], tj[kLanes], sfx[kLanes], sfy[kLanes], sti[kLanes], stj[kLanes],
      pel[kLanes], pdis[kLanes], area[kLanes], st[kLanes], en[kLanes], pw[kLanes], good[kLanes];
  store_lanes(fx, bfx + f.fjx);
  store_lanes(fy, bfy + f.fjy);
  store_lanes(ti, mi + f.tau_i);
  store_lanes(tj, mj + f.tau_j);
  store_lanes(sfx, f.fjx);
  store_lanes(sfy, f.fjy);
  store_lanes(sti, f.tau_i);
  store_lanes(stj, f.tau_j);
  store_lanes(pel, f.p_el);
  store_lanes(pdis, f.p_dis);
  store_lanes(en, energy);
  store_lanes(pw, power);
  store_lanes(good, keep(ok, splat(1.0)));
  store_lanes(area, keep(o.contact, o.area));
  store_lanes(st, sel(o.fallback, sel(o.rot, splat(double{kSliverRotation}), splat(double{kSliverFallback})),
                      sel(o.contact, splat(double{kSliverContact}), splat(double{kSliverNone}))));
  const std::uint32_t* bslot = B.bslot + e;
  for (std::size_t l = 0; l < count; ++l) {
    if (good[l] != 0.0) [[likely]] {
      bpush[bslot[l]] = Push{fx[l], fy[l], {ti[l], tj[l]}};
      u += en[l];
      pb += pw[l];
    } else {
      // The library atan2 or an angle wrap: the scalar law (beam_batch_scalar's call).
      const BeamSlot& bs = run.beams[bslot[l]];
      const std::uint32_t i = I[l], j = J[l];
      const double* pos = run.pos;
      const double* vel = run.vel;
      const Vec2 xi{pos[i], pos[i + 1]}, xj{pos[j], pos[j + 1]};
      BeamResult r;
      if constexpr (KV) {
        const BeamRates rates{{vel[i], vel[i + 1]}, {vel[j], vel[j + 1]}, vel[i + 2], vel[j + 2], run.eta};
        r = beam_force_e0<true>(xi, xj, pos[i + 2], pos[j + 2], bs.rest, bs.e0, rates);
      } else {
        r = beam_force_e0<false>(xi, xj, pos[i + 2], pos[j + 2], bs.rest, bs.e0);
      }
      bpush[bslot[l]] = Push{r.f_j.x() + sfx[l], r.f_j.y() + sfy[l], {r.m_i + sti[l], r.m_j + stj[l]}};
      u += r.energy;
      pb += r.power;
    }
    sums.pe += pel[l];
    sums.pd += pdis[l];
    sums.max_area = area[l] > sums.max_area ? area[l] : sums.max_area;
    const auto code = static_cast<std::uint8_t>(st[l]);
    sums.contacts += code == kSliverContact;
    status[e + l] = code;
  }
}

template <bool Damping, bool Friction, bool KV>
std::size_t run_folded(const SliverBatch& B, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run) {
  std::size_t e = begin;
  BatchSums sums{run.pe, run.pd, run.max_area, run.contacts};
  double u = run.u, pb = run.pb;
  Push* const bpush = run.beam_push;
  std::uint8_t* const status = run.status;
  for (; e + kLanes <= end; e += kLanes)
    folded_group<Damping, Friction, KV>(B, e, p, min_area, run, bpush, status, sums, u, pb);
  run.pe = sums.pe;
  run.pd = sums.pd;
  run.max_area = sums.max_area;
  run.contacts = sums.contacts;
  run.u = u;
  run.pb = pb;
  return e;
}

/// The last end - e < kLanes entries as one group whose lanes past `end` compute whatever the
/// arrays hold there (the next entries, or the padding past the last: pack() and fold() leave room
/// for a whole vector) and are dropped. Lane by lane the same operations: the same bits.
template <bool Damping, bool Friction, bool KV>
void run_folded_tail(const SliverBatch& B, std::size_t e, std::size_t end, const ContactParams& p, double min_area,
                     SliverRun& run) {
  if (e >= end) return;
  BatchSums sums{run.pe, run.pd, run.max_area, run.contacts};
  double u = run.u, pb = run.pb;
  folded_group<Damping, Friction, KV>(B, e, p, min_area, run, run.beam_push, run.status, sums, u, pb, end - e);
  run.pe = sums.pe;
  run.pd = sums.pd;
  run.max_area = sums.max_area;
  run.contacts = sums.contacts;
  run.u = u;
  run.pb = pb;
}
// NOLINTEND
