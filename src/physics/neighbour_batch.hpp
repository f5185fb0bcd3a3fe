// Contacts of tessellation neighbours near their rest shapes, four pairs per AVX2 instruction or
// eight per AVX-512 instruction: the overlap, its chord normal and the contact force law in one
// pass. Both widths compile one source (neighbour_kernel.inc) and give the same bits.
//
// The kernel first makes the certificate tests of geometry::neighbour_overlap (lanes where it does
// not hold come back as kGeneric, for the general clipper). Under the certificate the overlap O = P_i ∩ P_j is the
// intersection of the two three-edge chains around the shared edge, so ∂O is the part of P_i's
// three chain edges inside P_j's three half-planes (one segment per edge, by Cyrus–Beck clipping;
// a segment end cut by a line of P_j is a boundary crossing), closed from the second crossing back
// to the first along P_j's chain through those of P_j's shared-edge ends that lie inside P_i. Its
// area and first moments are the contour sums over these edges (Green's theorem); no polygon is
// built, and nothing branches on the data. The same quantities as the clipper to round-off (the
// test compares with neighbour_overlap and with CGAL's exact area). The force is
// contact_force_scaled's, lane by lane. A lane whose P_i chain crosses ∂P_j other than zero or two
// times, or whose chord is degenerate, is handed back (status kHandBack) to the scalar path, whose
// rules cover those cases.
#pragma once

#include "physics/contact_law.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace crackle::physics {

struct NeighbourLanes {
  static constexpr std::size_t W = 64;
  static constexpr double kNone = 0.0, kContact = 1.0, kHandBack = 2.0, kGeneric = 3.0;
  // Inputs, in the world frame (the kernel takes them relative to P_i's shared-edge vertex a[1]):
  // P_i's chain a[0 … 3], P_j's chain b[0 … 3] (geometry::ChainIndex), the centres, velocities
  // and angular velocities of i and j, and the pair's damping scale sqrt(m_eff E t).
  alignas(64) double ax[4][W], ay[4][W], bx[4][W], by[4][W];
  alignas(64) double rix[W], riy[W], rjx[W], rjy[W];
  alignas(64) double vix[W], viy[W], wi[W], vjx[W], vjy[W], wj[W], damp[W];
  // The certificate (geometry::SharedEdgeCert) and the relative rotation φ_i - φ_j.
  alignas(64) double kappa[W], margin_i[W], margin_j[W], dphi[W];
  // Outputs: status (kNone, kContact, kHandBack: neighbour_overlap decides, kGeneric: the
  // certificate does not hold now), and for kContact the force on j, the torques, the elastic and
  // dissipated powers (as World::contacts_range sums them) and the overlap area; zeros otherwise.
  alignas(64) double status[W], fjx[W], fjy[W], tau_i[W], tau_j[W], p_el[W], p_dis[W], area[W];
  std::uint32_t pair[W];
  std::size_t n = 0;

  /// Writes pair `id` of certified neighbours to lane n: the chains `c` (geometry::chain_index) of
  /// their polygons Pi, Pj (world vertices), the certificate, the poses x = (X, Y, φ) and velocities
  /// v = (vx, vy, ω) of i and j, the damping scale. The lane is kept (n += 1; the lanes are full at
  /// n == W) unless separated_under_certificate holds, decided from the coordinates just copied;
  /// returns whether it was kept. No branch on that: about half the pairs go either way.
  bool put(const Vec2* Pi, const Vec2* Pj, geometry::ChainIndex c, const geometry::SharedEdgeCert& cert,
           const double* xi, const double* xj, const double* vi, const double* vj, double damp_scale,
           std::uint32_t id);
};

/// separated_under_certificate on the four shared-edge vertices a1, a2 (of P_i) and b1, b2 (of P_j).
inline bool separated_shared_edges(const Vec2& A1, const Vec2& A2, const Vec2& B1, const Vec2& B2,
                                   const geometry::SharedEdgeCert& cert, double delta_phi) {
  const double ox = A1.x(), oy = A1.y();
  const double a1x = ox - ox, a1y = oy - oy;
  const double a2x = A2.x() - ox, a2y = A2.y() - oy;
  const double b1x = B1.x() - ox, b1y = B1.y() - oy;
  const double b2x = B2.x() - ox, b2y = B2.y() - oy;
  const double fx = b2x - b1x, fy = b2y - b1y;
  const double d11 = fx * (a1y - b1y) - fy * (a1x - b1x);  // side(b1, f, a1)
  const double d12 = fx * (a2y - b1y) - fy * (a2x - b1x);  // side(b1, f, a2)
  // & rather than &&: all four tests, and no branch.
  return (d11 <= 0.0) & (d12 <= 0.0) & (std::abs(delta_phi) <= cert.kappa) & (d11 < cert.margin_i);
}

/// True when the kernel would give this pair status kNone because P_j's shared-edge line
/// separates the two cells (both ends of P_i's shared edge on its closed outer side) and the
/// certificate holds: no force, so the pair need not enter the lanes. The kernel's own
/// operations on the kernel's own inputs (coordinates relative to a[1]), so the same decision to
/// the bit; a pair it does not settle (overlap, or the certificate fails) goes to the lanes.
inline bool separated_under_certificate(std::span<const Vec2> Pi, std::span<const Vec2> Pj,
                                        const geometry::ChainIndex& c, const geometry::SharedEdgeCert& cert,
                                        double delta_phi) {
  return separated_shared_edges(Pi[c.a[1]], Pi[c.a[2]], Pj[c.b[1]], Pj[c.b[2]], cert, delta_phi);
}

inline bool NeighbourLanes::put(const Vec2* Pi, const Vec2* Pj, geometry::ChainIndex c,
                                const geometry::SharedEdgeCert& cert, const double* xi, const double* xj,
                                const double* vi, const double* vj, double damp_scale, std::uint32_t id) {
  const std::size_t l = n;
  // Everything is read into locals before the first store: a store into the lanes could alias
  // every double read here, so a read after it would be redone.
  Vec2 a[4], b[4];
  for (std::size_t k = 0; k < 4; ++k) {
    a[k] = Pi[c.a[k]];
    b[k] = Pj[c.b[k]];
  }
  const double Xi = xi[0], Yi = xi[1], Xj = xj[0], Yj = xj[1], delta_phi = xi[2] - xj[2];
  const double vxi = vi[0], vyi = vi[1], wi_ = vi[2], vxj = vj[0], vyj = vj[1], wj_ = vj[2];
  const double kap = cert.kappa, mi = cert.margin_i, mj = cert.margin_j;
  const bool keep = !separated_shared_edges(a[1], a[2], b[1], b[2], cert, delta_phi);
  for (std::size_t k = 0; k < 4; ++k) {
    ax[k][l] = a[k].x();
    ay[k][l] = a[k].y();
    bx[k][l] = b[k].x();
    by[k][l] = b[k].y();
  }
  rix[l] = Xi;
  riy[l] = Yi;
  rjx[l] = Xj;
  rjy[l] = Yj;
  vix[l] = vxi;
  viy[l] = vyi;
  wi[l] = wi_;
  vjx[l] = vxj;
  vjy[l] = vyj;
  wj[l] = wj_;
  damp[l] = damp_scale;
  kappa[l] = kap;
  margin_i[l] = mi;
  margin_j[l] = mj;
  dphi[l] = delta_phi;
  pair[l] = id;
  n += keep;
  return keep;
}

/// Lanes 0 … L.n - 1 (the lanes past n up to a multiple of the width are zeroed and ignored).
/// Call only when have_avx2(), resp. have_avx512() (beam_batch.hpp).
template <bool Damping, bool Friction>
void neighbour_contacts_avx2(NeighbourLanes& L, const ContactParams& p, double min_area);
template <bool Damping, bool Friction>
void neighbour_contacts_avx512(NeighbourLanes& L, const ContactParams& p, double min_area);

}  // namespace crackle::physics
