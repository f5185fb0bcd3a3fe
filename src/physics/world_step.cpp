// The time step and its phases, in the order the World runs them (World::phases_): predict,
// plates, vertices, neighbours, forces (beams and contacts), plate contacts, damping, loads,
// correct, breaking.
#include "physics/world.hpp"

#include "physics/fast_math.hpp"
#include "physics/neighbour_batch.hpp"
#include "physics/world_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crackle::physics {
using namespace world_detail;

void World::phase_loads() {
  double p = 0.0;
  for (const auto& [g, f] : loads_)
    for (int k = 0; k < 3; ++k) {
      force_[3 * g + k] += f[static_cast<std::size_t>(k)];
      p += f[static_cast<std::size_t>(k)] * vel_[3 * g + k];
    }
  acc_energy_.external_work += p * ts_.dt;
}

void World::step() {
  if (finished()) return;
  if (step_ == 0) {
    const auto e = energy();
    initial_energy_ = e.kinetic + e.beam_elastic;
  }
  for (auto& ph : phases_) {
    if (ph.run == nullptr) continue;  // a part of the forces pass, which times it
    if (ph.run == &World::phase_forces) {  // shares its own time among its phases
      phase_forces();
      continue;
    }
    const auto t0 = Clock::now();
    (this->*ph.run)();
    ph.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  ++step_;
  t_ += ts_.dt;
  // Stop conditions.
  if (def_.run.stop_when_broken && !breakable_rank_.empty() && n_broken_ == breakable_rank_.size())
    stop_reason_ = "all weak-line beams broken";
  else if (def_.run.t_max > 0 && t_ >= def_.run.t_max)
    stop_reason_ = "t_max reached";
  else if (step_ >= static_cast<std::uint64_t>(def_.run.max_steps))
    stop_reason_ = "max_steps reached";
  else if (plate_disp_ > sp_.height && def_.effects.plates)
    // The loading plate has moved the bar's height: past the bar, nothing more can load it.
    stop(fmt::format("{}: the loading plate has moved {:.4g} l_p, more than the bar's height {:.4g} l_p, with {} of {} "
                     "weak-line beams broken: the run can no longer end by breaking (check plates.speed, the "
                     "thresholds, and effects.breaking)",
                     def_.source, plate_disp_, sp_.height, n_broken_, breakable_rank_.size()),
         true);
  if ((step_ & 63) == 0 || finished()) check_health();
}

double plate_velocity(const scene::PlatesDef& p, double t) {
  if (p.ramp_time <= 0.0 || t >= p.ramp_time) return p.speed;
  if (t <= 0.0) return 0.0;
  return 0.5 * p.speed * (1.0 - std::cos(M_PI * t / p.ramp_time));
}

double plate_displacement(const scene::PlatesDef& p, double t) {
  if (t <= 0.0) return 0.0;
  if (p.ramp_time <= 0.0) return p.speed * t;
  if (t >= p.ramp_time) return p.speed * (t - 0.5 * p.ramp_time);
  return p.speed * (0.5 * t - p.ramp_time / (2.0 * M_PI) * std::sin(M_PI * t / p.ramp_time));
}

// ---- phases ---------------------------------------------------------------------------

void World::phase_predict() {
  integ_->predict(pos_, vel_);
  if (!sum_forces_) std::fill(force_.begin(), force_.end(), 0.0);
}

void World::phase_move_plates() {
  // The top plate moves down at v0; the supports are fixed. Evaluated at t + Δt. Held where it
  // is under the quasi-static driving (hold_plate); from a start point after start_moving.
  const double t = t_ + ts_.dt;
  if (plate_held_) {
    plate_speed_ = 0.0;
  } else if (moving_from_origin_) {
    plate_disp_ = move_origin_d_ + def_.plates.speed * (t - move_origin_t_);
    plate_speed_ = def_.plates.speed;
  } else {
    plate_disp_ = plate_displacement(def_.plates, t);
    plate_speed_ = plate_velocity(def_.plates, t);
  }
  place_plates();
}

void World::place_plates() {
  for (std::size_t p = 0; p < plates_.size(); ++p) {
    model::Plate moved = plates_[p];
    if (moved.moving) moved.centre.y() -= plate_disp_;
    plate_poly_[p] = moved.corners();
  }
}

void World::phase_vertices() {
  const Vec2* local_all = sp_.vertices.data();
#pragma omp parallel for schedule(static) if (n_ > kParallelMin)
  for (std::size_t g = 0; g < n_; ++g) {
    double s, c;
    small_sincos(pos_[3 * g + 2], s, c);
    const double X = pos_[3 * g], Y = pos_[3 * g + 1];
    const std::size_t first = first_vertex_[g], nv = n_vertices_[g];
    const Vec2* local = local_all + first;
    Vec2* out = verts_.data() + first;
    double xlo = std::numeric_limits<double>::infinity(), ylo = xlo, xhi = -xlo, yhi = -xlo;
    for (std::size_t k = 0; k < nv; ++k) {
      const double x = X + (c * local[k].x() - s * local[k].y());
      const double y = Y + (s * local[k].x() + c * local[k].y());
      out[k] = Vec2(x, y);
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
    double* b = box_.data() + 4 * g;
    b[0] = xlo;
    b[1] = ylo;
    b[2] = xhi;
    b[3] = yhi;
  }
}

void World::phase_neighbors() {
  if (!need_rebuild_) {
    // Rebuild when anything moved more than half the skin since the last build.
    const double half = 0.5 * def_.contact.skin;
    if (std::abs(plate_disp_ - ref_plate_disp_) > half) need_rebuild_ = true;
    bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved) if (n_ > kParallelMin)
    for (std::size_t g = 0; g < n_; ++g) {
      const double dx = pos_[3 * g] - ref_pos_[3 * g], dy = pos_[3 * g + 1] - ref_pos_[3 * g + 1];
      const double dphi = std::abs(pos_[3 * g + 2] - ref_pos_[3 * g + 2]);
      moved = moved || (std::sqrt(dx * dx + dy * dy) + dphi * radius_[g] > half);
    }
    need_rebuild_ = need_rebuild_ || moved;
  }
  if (need_rebuild_) rebuild_neighbors();
}

void World::rebuild_neighbors() {
  need_rebuild_ = false;
  ++stats_.rebuilds;
  ref_pos_ = pos_;
  ref_plate_disp_ = plate_disp_;
  const double skin = def_.contact.skin;
  const auto& fx = def_.effects;
  pairs_.clear();
  stats_.neighbour_pairs = 0;
  if (fx.contacts || fx.bonded_contacts) {
    // Cell list over the grains' bounding circles.
    const double rmax = *std::max_element(radius_.begin(), radius_.end());
    const double cell = 2.0 * rmax + skin;
    double xmin = pos_[0], ymin = pos_[1], xmax = pos_[0], ymax = pos_[1];
    for (std::size_t g = 0; g < n_; ++g) {
      xmin = std::min(xmin, pos_[3 * g]);
      xmax = std::max(xmax, pos_[3 * g]);
      ymin = std::min(ymin, pos_[3 * g + 1]);
      ymax = std::max(ymax, pos_[3 * g + 1]);
    }
    const auto nx = static_cast<std::size_t>((xmax - xmin) / cell) + 1;
    const auto ny = static_cast<std::size_t>((ymax - ymin) / cell) + 1;
    std::vector<std::uint32_t> head(nx * ny, UINT32_MAX), next(n_, UINT32_MAX);
    auto cell_of = [&](std::size_t g, std::size_t& cx, std::size_t& cy) {
      cx = std::min(nx - 1, static_cast<std::size_t>((pos_[3 * g] - xmin) / cell));
      cy = std::min(ny - 1, static_cast<std::size_t>((pos_[3 * g + 1] - ymin) / cell));
    };
    for (std::size_t g = n_; g-- > 0;) {
      std::size_t cx, cy;
      cell_of(g, cx, cy);
      next[g] = head[cy * nx + cx];
      head[cy * nx + cx] = static_cast<std::uint32_t>(g);
    }
    for (std::uint32_t i = 0; i < n_; ++i) {
      std::size_t cx, cy;
      cell_of(i, cx, cy);
      for (std::size_t yy = cy > 0 ? cy - 1 : 0; yy <= std::min(ny - 1, cy + 1); ++yy)
        for (std::size_t xx = cx > 0 ? cx - 1 : 0; xx <= std::min(nx - 1, cx + 1); ++xx)
          for (auto j = head[yy * nx + xx]; j != UINT32_MAX; j = next[j]) {
            if (j <= i) continue;
            const double dx = pos_[3 * j] - pos_[3 * i], dy = pos_[3 * j + 1] - pos_[3 * i + 1];
            const double r = radius_[i] + radius_[j] + skin;
            if (dx * dx + dy * dy > r * r) continue;
            bool bonded = false;
            std::int64_t beam = -1;
            for (const auto& [nb, b] : adj_[i])
              if (nb == j) {
                beam = b;
                if (!broken_[b] && fx.beams) bonded = true;
              }
            if (!(bonded ? fx.bonded_contacts : fx.contacts)) continue;
            Pair p{i, j, geometry::SharedEdgeCert{}, damping_scale(mass_[i], mass_[j], grain_contact_), {}};
            // (A chain index holds polygons of up to 256 vertices; larger ones take the general path.)
            if (beam >= 0 && n_vertices_[i] <= geometry::kMaxChainVertices && n_vertices_[j] <= geometry::kMaxChainVertices)
              p.cert = shared_[static_cast<std::size_t>(beam)];
            // Until the next rebuild every point of a grain moves less than skin/2 (the trigger
            // in phase_neighbors), so a gap between the outlines wider than the skin cannot close:
            // such a pair would only ever push zeros. Tessellation neighbours touch (gap ≈ 0).
            if (p.cert.i0 < 0 && geometry::separation_gap(polygon(i), polygon(j)) > skin) continue;
            if (p.cert.i0 >= 0) {
              p.chain = geometry::chain_index(p.cert, n_vertices_[i], n_vertices_[j]);
            } else {
              // Start clipping with the edge of j that faces i (outward normal closest to the
              // direction to i): it usually cuts most.
              const auto Pj = polygon(j);
              const Vec2 d(pos_[3 * i] - pos_[3 * j], pos_[3 * i + 1] - pos_[3 * j + 1]);
              double best = -std::numeric_limits<double>::infinity();
              for (std::size_t k = 0; k < Pj.size(); ++k) {
                const Vec2 e = Pj[k + 1 == Pj.size() ? 0 : k + 1] - Pj[k];
                const double score = (e.y() * d.x() - e.x() * d.y()) / e.norm();
                if (score > best && k < geometry::kMaxChainVertices) {
                  best = score;
                  p.chain.a[0] = static_cast<std::uint8_t>(k);
                }
              }
            }
            pairs_.push_back(p);
          }
    }
    // Deterministic order whatever the traversal.
    std::sort(pairs_.begin(), pairs_.end(),
              [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    for (const auto& p : pairs_) stats_.neighbour_pairs += p.cert.i0 >= 0;
    sep_edge_.assign(pairs_.size(), -1);
    layout_pairs();
    layout_sums();
  }
  stats_.pairs = pairs_.size();
  plate_pairs_.clear();
  if (fx.plates) {
    for (std::uint32_t p = 0; p < plates_.size(); ++p) {
      const Vec2 c = 0.25 * (plate_poly_[p][0] + plate_poly_[p][1] + plate_poly_[p][2] + plate_poly_[p][3]);
      const double rp = plates_[p].side * std::sqrt(0.5);
      for (std::uint32_t g = 0; g < n_; ++g) {
        const double dx = pos_[3 * g] - c.x(), dy = pos_[3 * g + 1] - c.y();
        const double r = rp + radius_[g] + skin;
        if (dx * dx + dy * dy <= r * r) plate_pairs_.emplace_back(p, g);
      }
    }
  }
}

template <bool KV>
void World::beams_range(std::size_t s0, std::size_t s1, double& u, double& p) {
  const BeamBatch batch{slot_.data(), &lanes_, pos_.data(), vel_.data(), eta_, beam_push_.push};
  auto run = [&](std::size_t a, std::size_t b) {
    if (avx2_)
      beam_batch_avx2<KV>(batch, a, b, u, p);
    else
      beam_batch_scalar<KV>(batch, a, b, u, p);
  };
  if (!fold_) {
    run(s0, s1);
    return;
  }
  // The folded beams are the contacts pass's (with their slivers): the runs of the others here.
  for (std::size_t s = s0; s < s1;) {
    while (s < s1 && beam_folded_[s] != 0) ++s;
    std::size_t t = s;
    while (t < s1 && beam_folded_[t] == 0) ++t;
    if (t > s) run(s, t);
    s = t;
  }
}

template <bool Damping, bool Friction>
void World::contacts_range(std::size_t s0, std::size_t s1, TileSums& part) {
  auto apply = [&](std::size_t s, const geometry::Overlap& o) {
    const Pair& pr = pairs_[s];
    const std::uint32_t i = pr.i, j = pr.j;
    sep_edge_[s] = -1;
    const ContactBody bi{{pos_[3 * i], pos_[3 * i + 1]}, {vel_[3 * i], vel_[3 * i + 1]}, vel_[3 * i + 2], mass_[i]};
    const ContactBody bj{{pos_[3 * j], pos_[3 * j + 1]}, {vel_[3 * j], vel_[3 * j + 1]}, vel_[3 * j + 2], mass_[j]};
    const ContactForce f = contact_force_scaled<Damping, Friction>(o, bi, bj, grain_contact_, pr.damp_scale);
    // The serial scatter this replaces did force_i -= f_j: the same as adding -1 × f_j (sum_grain).
    pair_push_.push[s] = Push{f.f_j.x(), f.f_j.y(), {f.tau_i, f.tau_j}};
    // Powers at the contact point: elastic part into the "spring", damping parts dissipated.
    part.pe += -f.fn_elastic * f.vn;
    part.pd += -(f.fn_damping * f.vn + f.ft * f.vt);
    ++part.evaluated;
    part.multi += o.n_crossings > 2;
    part.no_chord += o.n_crossings < 2;
    part.max_area = std::max(part.max_area, o.area);
  };
  // The general clipper, for pairs without a certificate that holds now. Cached separating
  // edge: most candidate pairs stay separated by the edge line that separated them last step.
  // (i, j: pair s's grains, passed in: the record is read only when the cached edge fails.)
  auto generic = [&](std::size_t s, std::uint32_t i, std::uint32_t j) {
    const auto pi = polygon(i);
    const auto pj = polygon(j);
    std::int32_t& sep = sep_edge_[s];
    if (sep >= 0) {
      const auto k = static_cast<std::size_t>(sep);
      if (k < pi.size() ? geometry::edge_separates(pi, k, pj) : geometry::edge_separates(pj, k - pi.size(), pi))
        return;
    }
    const Vec2 Ri{pos_[3 * i], pos_[3 * i + 1]}, Rj{pos_[3 * j], pos_[3 * j + 1]};
    const geometry::Overlap o = geometry::overlap_from_edge(pi, pj, Ri, Rj, min_area_, pairs_[s].first_edge());
    if (!o.valid) {
      sep = geometry::find_separating_edge(pi, pj);
      return;
    }
    apply(s, o);
  };
  // With AVX2, every pair of certified tessellation neighbours goes to the lanes of the
  // vector kernel (certificate tests, overlap and force, neighbour_batch.hpp), a batch at a
  // time, applied in pair order within the batch; the few lanes it hands back take
  // neighbour_overlap, those whose certificate does not hold now the general clipper.
  thread_local NeighbourLanes lanes;
  lanes.n = 0;
  auto flush = [&] {
    if (lanes.n == 0) return;
    if (avx512_)
      neighbour_contacts_avx512<Damping, Friction>(lanes, grain_contact_, min_area_);
    else
      neighbour_contacts_avx2<Damping, Friction>(lanes, grain_contact_, min_area_);
    for (std::size_t l = 0; l < lanes.n; ++l) {
      const std::size_t s = lanes.pair[l];
      const double status = lanes.status[l];
      if (status >= NeighbourLanes::kHandBack) {  // rare: decided by the scalar rules
        const Pair& pr = pairs_[s];
        const std::uint32_t i = pr.i, j = pr.j;
        if (status == NeighbourLanes::kGeneric) {
          generic(s, i, j);
          continue;
        }
        geometry::Overlap o;
        geometry::neighbour_overlap(polygon(i), polygon(j), {pos_[3 * i], pos_[3 * i + 1]},
                                    {pos_[3 * j], pos_[3 * j + 1]}, pos_[3 * i + 2] - pos_[3 * j + 2], pr.cert,
                                    min_area_, o);
        if (o.valid) apply(s, o);
        continue;
      }
      // kContact or kNone, without a branch: a lane with no contact holds zeros.
      const bool contact = status == NeighbourLanes::kContact;
      sep_edge_[s] = contact ? -1 : sep_edge_[s];
      pair_push_.push[s] = Push{lanes.fjx[l], lanes.fjy[l], {lanes.tau_i[l], lanes.tau_j[l]}};
      part.pe += lanes.p_el[l];
      part.pd += lanes.p_dis[l];
      part.evaluated += contact;
      part.max_area = std::max(part.max_area, lanes.area[l]);
    }
    lanes.n = 0;
  };
  auto visit = [&](std::size_t s) {
    const Pair& pr = pairs_[s];
    const std::uint32_t i = pr.i, j = pr.j;
    // No force unless a contact is found below (a lane's result overwrites this in flush).
    pair_push_.push[s] = Push{0.0, 0.0, {0.0, 0.0}};
    if (pr.cert.i0 >= 0) {
      // Tessellation neighbours near their rest shapes: the O(1) test and overlap.
      if (avx2_) {
        // The pair takes the next lane, which is kept unless the pair is apart under its
        // certificate (no force); put forms φ_i - φ_j itself.
        lanes.put(polygon(i).data(), polygon(j).data(), pr.chain, pr.cert, pos_.data() + 3 * i, pos_.data() + 3 * j,
                  vel_.data() + 3 * i, vel_.data() + 3 * j, pr.damp_scale, static_cast<std::uint32_t>(s));
        if (lanes.n == NeighbourLanes::W) flush();
        return;
      }
      const double dphi = pos_[3 * i + 2] - pos_[3 * j + 2];
      geometry::Overlap o;
      const auto res = geometry::neighbour_overlap(polygon(i), polygon(j), {pos_[3 * i], pos_[3 * i + 1]},
                                                   {pos_[3 * j], pos_[3 * j + 1]}, dphi, pr.cert, min_area_, o);
      if (res == geometry::NeighbourResult::separated) return;
      if (res == geometry::NeighbourResult::computed) {
        if (o.valid) apply(s, o);
        return;
      }
    } else {
      const double* bxi = box_.data() + 4 * i;
      const double* bxj = box_.data() + 4 * j;
      if (bxi[0] > bxj[2] || bxj[0] > bxi[2] || bxi[1] > bxj[3] || bxj[1] > bxi[3]) return;
    }
    generic(s, i, j);
  };
  if (shared_edge_) {
    // contact.bonded_overlap = "shared_edge": the bonded pairs of this range by the closed form
    // (entries sorted by slot), those it hands back and all other pairs by the exact path.
    const std::uint32_t* slots = sliver_batch_.slot;
    const std::uint32_t* slots_end = slots + sliver_batch_.size();
    const std::size_t e0 = static_cast<std::size_t>(std::lower_bound(slots, slots_end, s0) - slots);
    const std::size_t e1 = static_cast<std::size_t>(std::lower_bound(slots, slots_end, s1) - slots);
    SliverRun run{pos_.data(), vel_.data(), verts_.front().data(), pair_push_.push, sliver_status_.data()};
    if (fold_) {
      // With the entries' beams (beams_range left them out), one push each to the beam's place.
      run.beams = slot_.data();
      run.beam_push = beam_push_.push;
      run.eta = eta_;
      // One ISA dispatch for both values of the beams' Kelvin–Voigt switch (a template argument).
      auto folded = [&](auto kv) {
        constexpr bool KV = decltype(kv)::value;
        if (avx512_)
          folded_batch_avx512<Damping, Friction, KV>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
        else if (avx2_)
          folded_batch_avx2<Damping, Friction, KV>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
        else
          folded_batch_scalar<Damping, Friction, KV>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
      };
      if (fold_kv_)
        folded(std::true_type{});
      else
        folded(std::false_type{});
      part.u += run.u;
      part.p_beam += run.pb;
    } else if (avx512_)
      sliver_batch_avx512<Damping, Friction>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
    else if (avx2_)
      sliver_batch_avx2<Damping, Friction>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
    else
      sliver_batch_scalar<Damping, Friction>(sliver_batch_, e0, e1, grain_contact_, min_area_, run);
    part.pe += run.pe;
    part.pd += run.pd;
    part.evaluated += run.contacts;
    part.max_area = std::max(part.max_area, run.max_area);
    part.sliver += e1 - e0;
    for (std::size_t e = e0; e < e1; ++e) {
      if (sliver_status_[e] < kSliverFallback) continue;
      ++part.fallback;
      part.rotation += sliver_status_[e] == kSliverRotation;
      visit(slots[e]);
    }
    auto below = [](const OtherPair& o, std::size_t s) { return o.slot < s; };
    const std::size_t o0 = static_cast<std::size_t>(std::lower_bound(others_.begin(), others_.end(), s0, below) - others_.begin());
    const std::size_t o1 = static_cast<std::size_t>(std::lower_bound(others_.begin(), others_.end(), s1, below) - others_.begin());
    for (std::size_t k = o0; k < o1; ++k) {
      const OtherPair& op = others_[k];
      if (op.certified != 0) {
        visit(op.slot);
        continue;
      }
      // visit's path for a pair without a certificate, with i and j from the record.
      pair_push_.push[op.slot] = Push{0.0, 0.0, {0.0, 0.0}};
      const double* bxi = box_.data() + 4 * op.i;
      const double* bxj = box_.data() + 4 * op.j;
      if (bxi[0] > bxj[2] || bxj[0] > bxi[2] || bxi[1] > bxj[3] || bxj[1] > bxi[3]) continue;
      generic(op.slot, op.i, op.j);
    }
    flush();
    if (fold_) {
      // A fallback's exact push (zeros when apart), which the sums do not read at the pair's
      // place, onto its beam's, in entry order.
      for (std::size_t e = e0; e < e1; ++e) {
        if (sliver_status_[e] < kSliverFallback) continue;
        const Push& q = pair_push_.push[slots[e]];
        Push& b = beam_push_.push[sliver_batch_.bslot[e]];
        b = Push{b.fx + q.fx, b.fy + q.fy, {b.m[0] + q.m[0], b.m[1] + q.m[1]}};
      }
    }
    return;
  }
  for (std::size_t s = s0; s < s1; ++s) visit(s);
  flush();
}

void World::sum_grain(std::size_t g) {
  // Beams then contacts, each in ascending item order (see Pushes).
  if (avx2_)
    sum_pushes_avx2(push_store_.data(), sum_order_.data(), sum_start_[g], sum_start_[g + 1], &force_[3 * g]);
  else
    sum_pushes(push_store_.data(), sum_order_.data(), sum_start_[g], sum_start_[g + 1], &force_[3 * g]);
}

std::uint32_t World::first_partner(std::size_t g) const {
  // Items are sorted by (i, j) and j_slot by (j, i): the first item with j = g has the smallest i.
  std::uint32_t lo = static_cast<std::uint32_t>(g);
  if (beam_push_.laid_out() && beam_push_.j_start[g] < beam_push_.j_start[g + 1])
    lo = std::min(lo, slot_[beam_push_.j_slot[beam_push_.j_start[g]]].i);
  if (pair_push_.laid_out() && pair_push_.j_start[g] < pair_push_.j_start[g + 1])
    lo = std::min(lo, pairs_[pair_push_.j_slot[pair_push_.j_start[g]]].i);
  return lo;
}

void World::phase_forces() {
  // One pass over tiles of kTileGrains grains in grain order: the tile's beams and contact pairs
  // (the items whose i lies in the tile; items are sorted by (i, j)), then the force sums of its
  // grains, while their pushes are still in the cache. A grain's items are those where it is i
  // (this tile) and those where it is j, whose i is smaller: done in this tile or an earlier
  // one. Each thread takes one contiguous range of tiles, balanced by the time each tile took
  // in the last step (a bent bar overlaps on its compressed side: equal counts are not equal
  // work); a grain with an item in an earlier thread's range is summed after the pass. Sums are
  // formed per tile (fixed, whatever the thread count) and then in tile order, so the results
  // do not depend on the thread count or on the split, and each grain's force is summed in the
  // same order as by a serial scatter. The wall time of the pass is shared among the beams,
  // contacts and sum_forces phases in proportion to the time the threads spent in each.
  const auto t_pass = Clock::now();
  const std::size_t ntiles = (n_ + kTileGrains - 1) / kTileGrains;
  tile_sums_.assign(ntiles, TileSums{});
  int nt = 1;
#ifdef _OPENMP
  if (n_ > kParallelMin) nt = std::max(1, omp_get_max_threads());
#endif
  if (tile_work_.size() != ntiles) tile_work_.assign(ntiles, 1.0);
  split_.assign(static_cast<std::size_t>(nt) + 1, ntiles);
  split_[0] = 0;
  {
    double total = 0.0;
    for (std::size_t t = 0; t < ntiles; ++t) total += tile_work_[t];
    double acc = 0.0;
    std::size_t r = 1;
    for (std::size_t t = 0; t < ntiles && r < static_cast<std::size_t>(nt); ++t) {
      acc += tile_work_[t];
      while (r < static_cast<std::size_t>(nt) && acc >= total * static_cast<double>(r) / nt) split_[r++] = t + 1;
    }
  }
  deferred_.resize(static_cast<std::size_t>(nt));
  sub_seconds_.assign(3 * static_cast<std::size_t>(nt), 0.0);
  const bool beams = !slot_.empty() && beams_fn_ != nullptr, contacts = !pairs_.empty() && contacts_fn_ != nullptr;
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
#ifdef _OPENMP
    // Should the runtime give fewer threads than asked for, the ones it gives take every range.
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto got = static_cast<std::size_t>(omp_get_num_threads());
#else
    const std::size_t tid = 0, got = 1;
#endif
    double* sub = sub_seconds_.data() + 3 * tid;
    for (std::size_t range = tid; range < static_cast<std::size_t>(nt); range += got) {
      std::vector<std::uint32_t>& deferred = deferred_[range];
      deferred.clear();
      const std::size_t range_start = split_[range] * kTileGrains;
      for (std::size_t t = split_[range]; t < split_[range + 1]; ++t) {
        const std::size_t g0 = t * kTileGrains, g1 = std::min(n_, g0 + kTileGrains);
        TileSums& part = tile_sums_[t];
        const auto c0 = Clock::now();
        if (beams) (this->*beams_fn_)(beam_push_.i_start[g0], beam_push_.i_start[g1], part.u, part.p_beam);
        const auto c1 = Clock::now();
        if (contacts) (this->*contacts_fn_)(pair_push_.i_start[g0], pair_push_.i_start[g1], part);
        const auto c2 = Clock::now();
        for (std::size_t g = g0; g < g1; ++g) {
          if (range_start > 0 && first_partner_[g] < range_start)
            deferred.push_back(static_cast<std::uint32_t>(g));
          else
            sum_grain(g);
        }
        const auto c3 = Clock::now();
        sub[0] += std::chrono::duration<double>(c1 - c0).count();
        sub[1] += std::chrono::duration<double>(c2 - c1).count();
        sub[2] += std::chrono::duration<double>(c3 - c2).count();
        tile_work_[t] = std::chrono::duration<double>(c3 - c0).count();
      }
    }
  }  // omp parallel
  const auto t_sums = Clock::now();
  for (const auto& d : deferred_)
    for (const std::uint32_t g : d) sum_grain(g);
  double u = 0.0, pb = 0.0, pe = 0.0, pd = 0.0;
  for (const TileSums& part : tile_sums_) {
    u += part.u;
    pb += part.p_beam;
    pe += part.pe;
    pd += part.pd;
    stats_.evaluated += part.evaluated;
    stats_.multi_crossing += part.multi;
    stats_.no_chord += part.no_chord;
    stats_.shared_edge += part.sliver;
    stats_.shared_edge_fallbacks += part.fallback;
    stats_.shared_edge_rotation += part.rotation;
    stats_.max_pair_overlap = std::max(stats_.max_pair_overlap, part.max_area);
  }
  u_beam_step_ = u;
  if (def_.effects.beams && def_.effects.beam_damping) acc_energy_.dissipated += pb * ts_.dt;
  acc_energy_.contact_elastic += pe * ts_.dt;
  acc_energy_.dissipated += pd * ts_.dt;
  const auto t_end = Clock::now();
  double part_s[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < sub_seconds_.size(); ++k) part_s[k % 3] += sub_seconds_[k];
  part_s[2] += std::chrono::duration<double>(t_end - t_sums).count();
  const double wall = std::chrono::duration<double>(t_end - t_pass).count();
  const double busy = part_s[0] + part_s[1] + part_s[2];
  for (std::size_t k = 0; k < 3; ++k)
    if (force_phase_[k] != kNoPhase) phases_[force_phase_[k]].seconds += busy > 0.0 ? wall * part_s[k] / busy : wall / 3.0;
}

template <bool Damping, bool Friction>
void World::phase_plates() {
  const std::size_t m = plate_pairs_.size();
  double fel = 0.0, fdamp = 0.0, pe = 0.0, pd = 0.0, work = 0.0;
  const Vec2 v_top{0.0, -plate_speed_};
  for (std::size_t s = 0; s < m; ++s) {
    const auto [p, g] = plate_pairs_[s];
    const auto pg = polygon(g);
    const auto& pp = plate_poly_[p];
    const Vec2 centre = 0.25 * (pp[0] + pp[1] + pp[2] + pp[3]);
    const Vec2 vp = plates_[p].moving ? v_top : Vec2{0.0, 0.0};
    const ContactBody plate{centre, vp, 0.0, kInfMass};
    const ContactBody grain{{pos_[3 * g], pos_[3 * g + 1]}, {vel_[3 * g], vel_[3 * g + 1]}, vel_[3 * g + 2], mass_[g]};
    const auto o = geometry::overlap_from_edge(pp, pg, plate.R, grain.R, min_area_, 0);
    if (!o.valid) continue;
    const auto f = contact_force<Damping, Friction>(o, plate, grain, plate_contact_);
    force_[3 * g] += f.f_j.x();
    force_[3 * g + 1] += f.f_j.y();
    force_[3 * g + 2] += f.tau_j;
    pe += -f.fn_elastic * f.vn;
    pd += -(f.fn_damping * f.vn + f.ft * f.vt);
    work += f.f_j.dot(vp);
    stats_.max_plate_overlap = std::max(stats_.max_plate_overlap, o.area);
    if (plates_[p].moving) {
      // Force of the bar on the top plate, upward positive (model-brief §4.6).
      fel -= f.fn_elastic * o.normal.y();
      fdamp -= (f.f_j.y() - f.fn_elastic * o.normal.y());
    }
  }
  f_el_ = fel;
  f_damp_ = fdamp;
  acc_energy_.contact_elastic += pe * ts_.dt;
  acc_energy_.dissipated += pd * ts_.dt;
  acc_energy_.plate_work += work * ts_.dt;
}

void World::phase_global_damping() {
  const double g = def_.damping.global;
  double p = 0.0;
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    const double m = dof_mass_[k];
    force_[k] -= g * m * vel_[k];
    p += g * m * vel_[k] * vel_[k];
  }
  acc_energy_.dissipated += p * ts_.dt;
}

void World::phase_correct() {
  const std::size_t nd = 3 * n_;
#pragma omp parallel for simd schedule(static) if (nd > 3 * kParallelMin)
  for (std::size_t k = 0; k < nd; ++k) acc_[k] = force_[k] * inv_mass_[k];
  integ_->correct(acc_, pos_, vel_);
}

BeamResult World::beam_state(std::size_t b) const {
  const std::uint32_t i = bi_[b], j = bj_[b];
  return beam_force_e0<false>({pos_[3 * i], pos_[3 * i + 1]}, {pos_[3 * j], pos_[3 * j + 1]},
                              pos_[3 * i + 2], pos_[3 * j + 2], rest_[b], e0_[b]);
}

void World::phase_breaking() {
  // Breaking rule at the corrected state (seed Eq. (break)); every beam at or above 1 is
  // removed in this step and logged.
  std::size_t broke = 0;
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r) {
    if (rank_broken_[r]) continue;
    const std::uint32_t b = breakable_rank_[r];
    const BeamResult st = beam_state(b);
    const auto& be = sp_.beams[b];
    const FailureIndex fi = failure_index(st.eps, st.theta1, st.theta2, be.eps_th, be.theta_th,
                                          def_.breaking.tension_only);
    if (fi.value < 1.0) continue;
    rank_broken_[r] = 1;
    broken_[b] = 1;
    break_step_[b] = static_cast<std::int64_t>(step_ + 1);
    ++n_broken_;
    ++broke;
    model::BreakEvent ev;
    ev.step = step_ + 1;
    ev.t = t_ + ts_.dt;
    ev.beam = b;
    ev.rank = static_cast<std::uint32_t>(r);
    ev.y = be.y_weak;
    ev.eps = st.eps;
    ev.theta1 = st.theta1;
    ev.theta2 = st.theta2;
    ev.mode = fi.mode;
    ev.energy = st.energy;
    events_.push_back(ev);
    acc_energy_.released += st.energy;
  }
  if (broke == 0) return;
  if (broke > 1) ++multi_break_steps_;
  intact_.erase(std::remove_if(intact_.begin(), intact_.end(), [&](std::uint32_t b) { return broken_[b] != 0; }),
                intact_.end());
  rebuild_beam_slots();
  need_rebuild_ = true;  // the broken pairs now meet as unbonded contacts
  update_tip();
}

void World::update_tip() {
  tip_rank_ = 0;
  while (tip_rank_ < rank_broken_.size() && rank_broken_[tip_rank_]) ++tip_rank_;
}
// The kernels' variants, chosen once in the constructor (world_setup.cpp) by the scene's effects.
template void World::beams_range<true>(std::size_t, std::size_t, double&, double&);
template void World::beams_range<false>(std::size_t, std::size_t, double&, double&);
template void World::contacts_range<true, true>(std::size_t, std::size_t, TileSums&);
template void World::contacts_range<true, false>(std::size_t, std::size_t, TileSums&);
template void World::contacts_range<false, true>(std::size_t, std::size_t, TileSums&);
template void World::contacts_range<false, false>(std::size_t, std::size_t, TileSums&);
template void World::phase_plates<true, true>();
template void World::phase_plates<true, false>();
template void World::phase_plates<false, true>();
template void World::phase_plates<false, false>();

}  // namespace crackle::physics
