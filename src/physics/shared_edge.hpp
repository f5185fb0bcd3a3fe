// The shared-edge overlap model of bonded neighbours (contact.bonded_overlap = "shared_edge",
// docs/model.md #36): the overlap of two grains that still share their rest Voronoi edge, as a
// closed form in the relative motion at that edge instead of polygon clipping.
//
// While the bond holds, the overlap of P_i and P_j is a thin sliver between their two copies of
// the shared edge: the strip 0 ≤ y ≤ h(s) in the frame of P_i's edge (s along it, y into P_i),
// with h(s) = y_j(s) the linear height of P_j's edge line, cut at each end by the lines of the
// two adjacent edges there (one of each grain). Its area and first moments are integrals of
// linear functions: the trapezoid (or triangle) over 0 ≤ s ≤ w, plus at each end the integral of
// the piecewise linear cut s = max/min(c_i(y), c_j(y)) over the end's thickness. The one
// approximation is that the strip is taken level within each end region (a third-order error);
// the normal is perpendicular to the chord between one boundary crossing at each end of the
// sliver, the ones the exact model's chord takes. See shared_edge_kernel.inc for the formulas.
//
// The model does not apply, and the exact clipping decides (a fallback, counted in summary.json),
// when |φ_i − φ_j| > κ (the certificate's bound, geometry::shared_edge_certificate; κ ≤ ½ sin α
// for every adjacent edge, at angle α to the shared edge, so the cut lines keep their sides), when
// an end of the sliver reaches more than a quarter of the sliver's length past or short of the
// edge's end point, or when the sliver is thicker than h_max (half the smallest distance of the
// chains' outer vertices from the shared-edge line at rest, so that no other vertex can enter).
#pragma once

#include "geometry/convex.hpp"
#include "physics/beam_batch.hpp"
#include "physics/contact_law.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace crackle::physics {

using geometry::Vec2;

/// The rest constants of one certified pair in the frame of P_i's shared edge (origin A1 at
/// rest, s along A1 → A2, y into P_i).
struct SharedEdgeRest {
  double w = 0.0, inv_w = 0.0;  ///< length of P_i's shared edge
  double ki1 = 0.0, ki2 = 0.0;  ///< ds/dy of P_i's adjacent edges A0 → A1 and A2 → A3
  double dj1s = 0.0, dj1y = 0.0, dj2s = 0.0, dj2y = 0.0;  ///< P_j's adjacent edges B2 → B3, B0 → B1
  double f0s = 0.0, f0y = 0.0, inv_f0sq = 0.0;  ///< P_j's shared edge B2 → B1 and 1/|f0|²
  double h_max = 0.0;   ///< thickest sliver the model takes [l_p]
  double kappa = -1.0;  ///< relative rotation bound (the certificate's κ); < 0: no model
  [[nodiscard]] bool valid() const { return kappa >= 0.0; }
};

/// The constants of a pair from the rest polygons (any common frame, φ = 0), its certificate and
/// chains (geometry::chain_index). valid() is false when the rest shapes do not allow the model
/// (no certificate, or an outer chain vertex not strictly off the shared-edge line).
SharedEdgeRest shared_edge_rest(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const geometry::SharedEdgeCert& cert,
                                const geometry::ChainIndex& c);

enum class SliverStatus : std::uint8_t { none, contact, fallback };

struct Sliver {
  geometry::Overlap overlap;  ///< valid for status contact (n_crossings = 2)
  SliverStatus status = SliverStatus::none;
  bool rotation = false;      ///< for a fallback: |Δ| > κ (else the extent or thickness bound)
};

/// The shared-edge overlap of P_i and P_j from the current world positions of the shared-edge
/// ends (A1 = P_i[i0], A2 = P_i[i0 + 1], B1 = P_j[j0], B2 = P_j[j0 + 1]) and Δ = φ_i − φ_j. Below
/// min_area no contact. The scalar form of the kernel (the same operations as the vector lanes).
Sliver shared_edge_overlap(const Vec2& A1, const Vec2& A2, const Vec2& B1, const Vec2& B2, double delta_phi,
                           const SharedEdgeRest& rest, double min_area);


/// The bonded pairs that the shared-edge model evaluates, one array per quantity, in ascending
/// pair slot: the slot (the pair's place in the World's pair list, whose push it writes), the
/// grains' offsets 3 i, 3 j in the pose and velocity arrays, the offsets 2 v of A1, A2 (P_i) and
/// B1, B2 (P_j) in the world vertex array (x, y per vertex), the damping scale and the rest
/// constants (SharedEdgeRest). (Offsets, not indices: the gathers need no multiplication.)
///
/// The arrays live in two buffers (pack()), each array starting 64 bytes further into a 4 KiB page
/// than the one before: the kernel streams all 21 at once, and arrays of their own allocation
/// start at the same page offset (malloc maps large blocks page-aligned), so that their lines
/// compete for the same sets of the L1 cache; measured, the batch's rate then varied by 2× from
/// run to run.
struct SliverBatch {
  static constexpr std::size_t kU = 7, kD = 14;  // arrays of indices, of doubles
  // Indices: slot, i3, j3, va1, va2, vb1, vb2. Doubles: damp, w, inv_w, ki1, ki2, dj1s, dj1y, dj2s,
  // dj2y, f0s, f0y, inv_f0sq, h_max, kappa.
  const std::uint32_t *slot = nullptr, *i3 = nullptr, *j3 = nullptr, *va1 = nullptr, *va2 = nullptr,
                      *vb1 = nullptr, *vb2 = nullptr;
  const double *damp = nullptr, *w = nullptr, *inv_w = nullptr, *ki1 = nullptr, *ki2 = nullptr, *dj1s = nullptr,
               *dj1y = nullptr, *dj2s = nullptr, *dj2y = nullptr, *f0s = nullptr, *f0y = nullptr, *inv_f0sq = nullptr,
               *h_max = nullptr, *kappa = nullptr;
  void clear();
  /// Pair `slot` of grains i, j, vertex indices v = (A1, A2, B1, B2).
  void add(std::uint32_t slot, std::uint32_t i, std::uint32_t j, const std::uint32_t v[4], double damp,
           const SharedEdgeRest& r);
  /// After the last add: lays the arrays out and sets the pointers above.
  void pack();
  [[nodiscard]] std::size_t size() const { return n_; }

  /// The folded form (folded_batch_*): entry e's beam, its place bslot[e] in the beams' pushes and
  /// its constants (BeamLanes' arrays at that place; bk = BeamLanes::k). Set by fold() after pack(), for every entry.
  const std::uint32_t* bslot = nullptr;
  const double *l0 = nullptr, *EA = nullptr, *bk = nullptr, *half_EA_l0 = nullptr, *EA_l0 = nullptr, *e0x = nullptr,
               *e0y = nullptr;
  /// beam[e]: the place of entry e's beam in `lanes`.
  void fold(const std::vector<std::uint32_t>& beam, const BeamLanes& lanes);
  void unfold() { bslot = nullptr; }
  [[nodiscard]] bool folded() const { return bslot != nullptr; }

 private:
  std::size_t n_ = 0;
  std::vector<std::uint32_t> u_[kU], ubuf_;
  std::vector<double> d_[kD], dbuf_;
  std::vector<std::uint32_t> fbuf_u_;
  std::vector<double> fbuf_d_;
};

/// Status of an entry after a batch: no contact, contact (push written), or a fallback (push
/// zero; the exact clipping decides) by the rotation bound or by the extent and thickness bounds.
enum SliverCode : std::uint8_t { kSliverNone = 0, kSliverContact = 1, kSliverFallback = 2, kSliverRotation = 3 };

/// What a batch reads and writes: grain positions and velocities (3 per grain), the world
/// vertices (x, y per vertex), the pushes by pair slot, a status per entry, and sums in entry
/// order (elastic and dissipated powers, contacts, largest area).
struct SliverRun {
  const double* pos = nullptr;
  const double* vel = nullptr;
  const double* verts = nullptr;
  Push* push = nullptr;
  std::uint8_t* status = nullptr;
  double pe = 0.0, pd = 0.0, max_area = 0.0;
  std::uint64_t contacts = 0;
  // The folded form only: the beams (for the lanes that take beam_force_e0), their pushes by beam
  // place, the Kelvin–Voigt time, and the beams' energy and power sums in entry order.
  const BeamSlot* beams = nullptr;
  Push* beam_push = nullptr;
  double eta = 0.0;
  double u = 0.0, pb = 0.0;
};

/// Entries begin … end - 1. The three forms perform the same operations lane by lane
/// (shared_edge_kernel.inc), so they give the same bits; the vector forms only when have_avx2()
/// resp. have_avx512().
template <bool Damping, bool Friction>
void sliver_batch_scalar(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run);
template <bool Damping, bool Friction>
void sliver_batch_avx2(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run);
template <bool Damping, bool Friction>
void sliver_batch_avx512(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run);

/// The folded form (SliverBatch::fold): the beams of entries begin … end - 1 and their slivers,
/// one push each to run.beam_push (beam + sliver); the pair pushes are not written. Statuses and
/// sums as the forms above, plus the beams' energies (run.u) and Kelvin–Voigt powers (run.pb).
/// The three forms give the same bits.
template <bool Damping, bool Friction, bool KV>
void folded_batch_scalar(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run);
template <bool Damping, bool Friction, bool KV>
void folded_batch_avx2(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                       double min_area, SliverRun& run);
template <bool Damping, bool Friction, bool KV>
void folded_batch_avx512(const SliverBatch& b, std::size_t begin, std::size_t end, const ContactParams& p,
                         double min_area, SliverRun& run);

}  // namespace crackle::physics
