// Statics of the World: the elastic equilibrium at a held plate displacement (Newton's method on
// the sparse tangent stiffness), the linear response to the plate, and the prediction of the
// next break. The quasi-static driver (quasi_static.cpp) is built from these.
//
// At rest every velocity-dependent force of the model vanishes: Kelvin–Voigt beams, normal
// contact damping, and the stateless Haff–Werner friction (F_t ∝ v_t, capped by μ F_n; no static
// friction). The equilibrium of the v0 → 0 limit therefore balances the beams, the overlap
// contacts (bonded pairs and others) and the plates' overlap forces alone (docs/model.md #24).
#include "physics/world.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <Eigen/OrderingMethods>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "physics/fast_math.hpp"
#include "physics/world_internal.hpp"

namespace crackle::physics {
namespace {
using world_detail::Clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

struct World::Tangent {
  using Mat = Eigen::SparseMatrix<double>;
  Mat K;
  Eigen::SparseLU<Mat, Eigen::COLAMDOrdering<int>> lu;
  std::vector<Eigen::Triplet<double>> trip;
  bool factorized = false;
  bool stale = false;  // gmres: the last solve took more than krylov_refresh iterations
  Eigen::Index pattern_nnz = -1;  // nnz of the last analysed pattern (re-analysed when it changes)
  Mat pattern;  // the matrix whose pattern was analysed (its column ordering is the LU's), for checkpoints
};

namespace {
void matrix_state(model::StateArchive& ar, Eigen::SparseMatrix<double>& m) {
  std::int64_t rows = m.rows(), cols = m.cols();
  ar.pod(rows);
  ar.pod(cols);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<int> r, c;
  std::vector<double> v;
  if (!ar.loading()) {
    for (int o = 0; o < m.outerSize(); ++o)
      for (Eigen::SparseMatrix<double>::InnerIterator it(m, o); it; ++it) {
        r.push_back(static_cast<int>(it.row()));
        c.push_back(static_cast<int>(it.col()));
        v.push_back(it.value());
      }
  }
  ar.vec(r);
  ar.vec(c);
  ar.vec(v);
  if (ar.loading()) {
    if (r.size() != c.size() || r.size() != v.size()) throw model::StateArchiveError("checkpoint state: a tangent matrix of unequal arrays");
    for (std::size_t k = 0; k < r.size(); ++k) t.emplace_back(r[k], c[k], v[k]);
    m.resize(rows, cols);
    m.setFromTriplets(t.begin(), t.end());  // the same compressed matrix: entries in order, no duplicates
  }
}
}  // namespace

void World::tangent_state(model::StateArchive& ar) {
  ar.tag("tangent");
  std::uint8_t have = tangent_ != nullptr;
  ar.pod(have);
  if (!have) {
    tangent_.reset();
    return;
  }
  if (!tangent_) tangent_.reset(new Tangent);
  Tangent& T = *tangent_;
  ar.pod(T.factorized);
  ar.pod(T.stale);
  std::int64_t nnz = T.pattern_nnz;
  ar.pod(nnz);
  matrix_state(ar, T.K);
  matrix_state(ar, T.pattern);
  if (ar.loading()) {
    // The LU of the saved run: its column ordering from the analysed pattern, then the same
    // factorization of the same matrix (both deterministic), so GMRES runs as it would have.
    T.pattern_nnz = nnz;
    if (T.pattern.nonZeros() > 0) T.lu.analyzePattern(T.pattern);
    if (T.factorized) {
      T.lu.factorize(T.K);
      if (T.lu.info() != Eigen::Success) throw model::StateArchiveError("checkpoint state: the saved tangent does not factorize again");
    }
  }
}

void World::TangentDeleter::operator()(Tangent* t) const { delete t; }
World::~World() = default;

void World::pose_vertices(std::uint32_t g, const double* q, std::vector<Vec2>& out) const {
  const auto local = sp_.local_vertices(g);
  double s, c;
  small_sincos(q[2], s, c);  // as phase_vertices
  out.resize(local.size());
  for (std::size_t k = 0; k < local.size(); ++k)
    out[k] = Vec2(q[0] + (c * local[k].x() - s * local[k].y()), q[1] + (s * local[k].x() + c * local[k].y()));
}

double World::beam_energy() const {
  double u = 0.0;
  for (const auto b : intact_) u += beam_state(b).energy;
  return u;
}

void World::hold_plate(double d) {
  plate_held_ = true;
  moving_from_origin_ = false;
  plate_disp_ = d;
  plate_speed_ = 0.0;
  place_plates();
}

void World::start_moving(double d, const std::vector<double>& vel) {
  hold_plate(d);
  plate_held_ = false;
  moving_from_origin_ = true;
  move_origin_d_ = d;
  t_ = d / def_.plates.speed;
  move_origin_t_ = t_;
  plate_speed_ = def_.plates.speed;
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    vel_[k] = inv_mass_[k] > 0.0 ? vel[k] : 0.0;
    integ_->set_dof(k, pos_[k], vel_[k]);
  }
}

void World::set_positions(const std::vector<double>& q) {
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    if (inv_mass_[k] > 0.0) pos_[k] = q[k];
    vel_[k] = 0.0;
    integ_->set_dof(k, pos_[k], 0.0);
  }
}

void World::book_load_advance(double d0, double f0, double d1, double f1, double u_beam0) {
  const double w = 0.5 * (f0 + f1) * (d1 - d0);
  acc_energy_.plate_work += w;
  acc_energy_.contact_elastic += w - (beam_energy() - u_beam0);
}

std::size_t World::pinned_dof() const {
  // The grain nearest to the middle of the loading plate's face: its x is held in the solves.
  // Without friction at rest the bar could slide along the plates (a zero mode of the tangent);
  // the pin carries the net horizontal force of the plates instead, which the symmetric set-up
  // keeps near zero (reported as pin_reaction in summary.json).
  if (sp_.plates.empty()) return static_cast<std::size_t>(-1);
  Vec2 at{0.0, 0.0};
  for (const auto& p : sp_.plates)
    if (p.moving) at = p.centre - Vec2(0.0, 0.5 * p.side);
  std::size_t best = 0;
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < n_; ++g) {
    const double d = (sp_.grains[g].centroid - at).squaredNorm();
    if (d < dmin) {
      dmin = d;
      best = g;
    }
  }
  return 3 * best;
}

double World::static_residual() {
  std::fill(vel_.begin(), vel_.end(), 0.0);
  plate_speed_ = 0.0;
  const auto& fx = def_.effects;
  if (fx.contacts || fx.bonded_contacts || fx.plates) {
    phase_vertices();
    phase_neighbors();
  }
  if (sum_forces_)
    phase_forces();
  else
    std::fill(force_.begin(), force_.end(), 0.0);
  if (fx.plates) phase_plates<false, false>();  // at rest damping and friction vanish
  if (!loads_.empty()) phase_loads();           // constant loads (tests): no work at rest
  const double lp = sp_.cell_size;
  const double scale = def_.material.beam_modulus * sp_.thickness * lp;
  double r = 0.0;
  for (std::size_t g = 0; g < n_; ++g) {
    if (free_dof(3 * g)) r = std::max({r, std::abs(force_[3 * g]), std::abs(force_[3 * g + 1])});
    if (free_dof(3 * g + 2)) r = std::max(r, std::abs(force_[3 * g + 2]) / lp);
  }
  return r / scale;
}

void World::assemble_tangent() {
  if (!tangent_) tangent_.reset(new Tangent);
  Tangent& T = *tangent_;
  const auto t0 = Clock::now();
  T.trip.clear();
  const double lp = sp_.cell_size;
  // Central differences of the force laws. The step balances truncation (h²) against the
  // round-off of coordinates O(L) (1e-16 L / h): 1e-6 l_p gives ~1e-8 relative error in K,
  // plenty for Newton (the residual is the exact force).
  const double h = 1e-6 * lp;
  auto add_block = [&](const std::uint32_t* dof, int m, const double* k) {
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < m; ++c)
        if (k[r * m + c] != 0.0) T.trip.emplace_back(static_cast<int>(dof[r]), static_cast<int>(dof[c]), k[r * m + c]);
  };
  // K = -∂F/∂q of an item whose forces on its m dofs are f(q).
  auto fd_block = [&](int m, double* q, double* k, auto&& f) {
    double fp[6], fm[6];
    for (int c = 0; c < m; ++c) {
      const double q0 = q[c];
      const double hc = c % 3 == 2 ? h / lp : h;  // angles: h / l_p
      q[c] = q0 + hc;
      f(q, fp);
      q[c] = q0 - hc;
      f(q, fm);
      q[c] = q0;
      for (int r = 0; r < m; ++r) k[r * m + c] = -(fp[r] - fm[r]) / (2.0 * hc);
    }
  };
  // Beams.
  for (const std::uint32_t b : intact_) {
    const std::uint32_t i = bi_[b], j = bj_[b];
    double q[6] = {pos_[3 * i], pos_[3 * i + 1], pos_[3 * i + 2], pos_[3 * j], pos_[3 * j + 1], pos_[3 * j + 2]};
    double k[36];
    fd_block(6, q, k, [&](const double* x, double* out) {
      const BeamResult r = beam_force_e0<false>({x[0], x[1]}, {x[3], x[4]}, x[2], x[5], rest_[b], e0_[b]);
      out[0] = r.f_i.x(); out[1] = r.f_i.y(); out[2] = r.m_i;
      out[3] = r.f_j.x(); out[4] = r.f_j.y(); out[5] = r.m_j;
    });
    const std::uint32_t dof[6] = {3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2};
    add_block(dof, 6, k);
  }
  // Grain–grain overlap contacts of the neighbour list (the general clipper: the same overlap
  // as the certified path to round-off), or, for the bonded pairs of contact.bonded_overlap =
  // "shared_edge", the model the forces use (its fallbacks the clipper, as in the step).
  std::vector<Vec2> Pi, Pj;
  for (const Pair& pr : pairs_) {
    const std::uint32_t i = pr.i, j = pr.j;
    double q[6] = {pos_[3 * i], pos_[3 * i + 1], pos_[3 * i + 2], pos_[3 * j], pos_[3 * j + 1], pos_[3 * j + 2]};
    bool touched = false;
    const SharedEdgeRest* sliver = shared_edge_ ? sliver_rest(pr) : nullptr;
    auto force = [&](const double* x, double* out) {
      pose_vertices(i, x, Pi);
      pose_vertices(j, x + 3, Pj);
      const Vec2 Ri{x[0], x[1]}, Rj{x[3], x[4]};
      geometry::Overlap o;
      bool exact = true;
      if (sliver != nullptr) {
        const Sliver sl = shared_edge_overlap(Pi[pr.chain.a[1]], Pi[pr.chain.a[2]], Pj[pr.chain.b[1]], Pj[pr.chain.b[2]],
                                              x[2] - x[5], *sliver, min_area_);
        exact = sl.status == SliverStatus::fallback;
        o = sl.overlap;
      }
      if (exact) o = geometry::overlap_from_edge(Pi, Pj, Ri, Rj, min_area_, pr.first_edge());
      std::fill(out, out + 6, 0.0);
      if (!o.valid) return;
      touched = true;
      const ContactForce f = contact_force<false, false>(o, {Ri, {0, 0}, 0, mass_[i]}, {Rj, {0, 0}, 0, mass_[j]}, grain_contact_);
      out[0] = -f.f_j.x(); out[1] = -f.f_j.y(); out[2] = f.tau_i;
      out[3] = f.f_j.x(); out[4] = f.f_j.y(); out[5] = f.tau_j;
    };
    // Pairs whose outlines are apart by more than the FD step cannot touch within it.
    pose_vertices(i, q, Pi);
    pose_vertices(j, q + 3, Pj);
    if (pr.cert.i0 < 0 && geometry::separation_gap(Pi, Pj) > 4.0 * h) continue;
    double k[36];
    fd_block(6, q, k, force);
    if (!touched) continue;
    const std::uint32_t dof[6] = {3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2};
    add_block(dof, 6, k);
  }
  // Plates (fixed, held bodies): a 3 × 3 block on the grain.
  for (const auto& [p, g] : plate_pairs_) {
    const auto& pp = plate_poly_[p];
    const Vec2 centre = 0.25 * (pp[0] + pp[1] + pp[2] + pp[3]);
    double q[3] = {pos_[3 * g], pos_[3 * g + 1], pos_[3 * g + 2]};
    bool touched = false;
    double k[9];
    fd_block(3, q, k, [&](const double* x, double* out) {
      pose_vertices(g, x, Pj);
      const Vec2 Rg{x[0], x[1]};
      const auto o = geometry::overlap_from_edge(pp, Pj, centre, Rg, min_area_, 0);
      std::fill(out, out + 3, 0.0);
      if (!o.valid) return;
      touched = true;
      const auto f = contact_force<false, false>(o, {centre, {0, 0}, 0, kInf}, {Rg, {0, 0}, 0, mass_[g]}, plate_contact_);
      out[0] = f.f_j.x(); out[1] = f.f_j.y(); out[2] = f.tau_j;
    });
    if (!touched) continue;
    const std::uint32_t dof[3] = {3 * g, 3 * g + 1, 3 * g + 2};
    add_block(dof, 3, k);
  }
  // The tangent is not symmetric: the overlap law (F = E t A / l_c along the chord's normal) is
  // not a potential force, and a symmetrized tangent stalls Newton's method once cracks open
  // (measured: linear convergence to ~1e-5 and no descent below), so it is factorized by sparse
  // LU. Held dofs (fix_grain, the pinned x) become identity rows; a tiny diagonal shift keeps soft
  // modes of the frictionless equilibrium factorizable.
  const auto nd = static_cast<Eigen::Index>(3 * n_);
  Tangent::Mat K(nd, nd);
  K.setFromTriplets(T.trip.begin(), T.trip.end());
  const Tangent::Mat& Ks = K;
  double dmax = 0.0;
  for (Eigen::Index d = 0; d < nd; ++d) dmax = std::max(dmax, std::abs(Ks.coeff(d, d)));
  T.trip.clear();
  for (int o = 0; o < Ks.outerSize(); ++o)
    for (Tangent::Mat::InnerIterator it(Ks, o); it; ++it) {
      const auto r = static_cast<std::size_t>(it.row()), c = static_cast<std::size_t>(it.col());
      if (!free_dof(r) || !free_dof(c)) continue;
      T.trip.emplace_back(static_cast<int>(r), static_cast<int>(c), it.value());
    }
  const double shift = 1e-12 * std::max(dmax, 1e-300);
  for (Eigen::Index d = 0; d < nd; ++d)
    T.trip.emplace_back(static_cast<int>(d), static_cast<int>(d), !free_dof(static_cast<std::size_t>(d)) ? 1.0 : shift);
  T.K.resize(nd, nd);
  T.K.setFromTriplets(T.trip.begin(), T.trip.end());
  static_stats_.assemble_seconds += seconds_since(t0);
  const auto t1 = Clock::now();
  if (T.K.nonZeros() != T.pattern_nnz) {
    T.lu.analyzePattern(T.K);
    T.pattern_nnz = T.K.nonZeros();
    T.pattern = T.K;
  }
  T.lu.factorize(T.K);
  T.factorized = T.lu.info() == Eigen::Success;
  ++static_stats_.factorizations;
  static_stats_.factor_seconds += seconds_since(t1);
}

void World::tangent_times(const Eigen::VectorXd& v, const std::vector<double>& f0, Eigen::VectorXd& out) {
  // K v = -∂F/∂q · v by a forward difference of the force laws along v, scaled so that no grain
  // moves by more than 1e-6 l_p: the same step as the assembled tangent's, ~1e-6 relative error
  // in K v (truncation) and ~1e-8 (round-off of coordinates O(L)). Held dofs are identity rows,
  // as in the assembled tangent. The state (positions, forces, the step's beam energy) is restored.
  const double lp = sp_.cell_size;
  double vmax = 0.0;
  for (std::size_t g = 0; g < n_; ++g) {
    const auto k = static_cast<Eigen::Index>(3 * g);
    vmax = std::max({vmax, std::abs(v[k]), std::abs(v[k + 1]), std::abs(v[k + 2]) * radius_[g]});
  }
  out.resize(v.size());
  if (!(vmax > 0.0)) {
    out.setZero();
    return;
  }
  const double h = 1e-6 * lp / vmax;
  const std::vector<double> q0 = pos_;
  const double u0 = u_beam_step_, fel0 = f_el_, fdamp0 = f_damp_;
  for (std::size_t k = 0; k < 3 * n_; ++k)
    if (free_dof(k)) pos_[k] += h * v[static_cast<Eigen::Index>(k)];
  static_residual();
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    out[e] = free_dof(k) ? -(force_[k] - f0[k]) / h : v[e];
  }
  pos_ = q0;
  force_ = f0;
  u_beam_step_ = u0;
  f_el_ = fel0;
  f_damp_ = fdamp0;
}

bool World::gmres(const Eigen::VectorXd& b, const std::vector<double>& f0, Eigen::VectorXd& x) {
  // Right-preconditioned GMRES (Saad & Schultz 1986) from x = 0, modified Gram–Schmidt and Givens
  // rotations: K M⁻¹ u = b, x = M⁻¹ u, with M the last LU-factorized tangent. A tangent that
  // changed by a few broken beams or contacts differs from M by a low-rank term, so GMRES needs
  // about that rank of iterations more than the one of an exact M.
  const auto t0 = Clock::now();
  const auto m = static_cast<int>(def_.quasi_static.krylov_max);
  const double beta = b.norm();
  x = Eigen::VectorXd::Zero(b.size());
  if (!(beta > 0.0)) return true;
  const double goal = def_.quasi_static.krylov_tol * beta;
  std::vector<Eigen::VectorXd> V;
  V.reserve(static_cast<std::size_t>(m) + 1);
  V.push_back(b / beta);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs = Eigen::VectorXd::Zero(m), sn = Eigen::VectorXd::Zero(m), g = Eigen::VectorXd::Zero(m + 1);
  g[0] = beta;
  Eigen::VectorXd z, w;
  int k = 0;
  bool done = false;
  const std::uint64_t it0 = static_stats_.krylov_iterations;
  for (int j = 0; j < m && !done; ++j) {
    z = tangent_->lu.solve(V[static_cast<std::size_t>(j)]);
    tangent_times(z, f0, w);
    ++static_stats_.krylov_iterations;
    for (int i = 0; i <= j; ++i) {
      H(i, j) = w.dot(V[static_cast<std::size_t>(i)]);
      w -= H(i, j) * V[static_cast<std::size_t>(i)];
    }
    H(j + 1, j) = w.norm();
    if (!std::isfinite(H(j + 1, j))) break;
    for (int i = 0; i < j; ++i) {
      const double a = H(i, j), c = H(i + 1, j);
      H(i, j) = cs[i] * a + sn[i] * c;
      H(i + 1, j) = -sn[i] * a + cs[i] * c;
    }
    const double den = std::hypot(H(j, j), H(j + 1, j));
    if (!(den > 0.0)) break;
    const double hj1 = H(j + 1, j);
    cs[j] = H(j, j) / den;
    sn[j] = hj1 / den;
    H(j, j) = den;
    H(j + 1, j) = 0.0;
    g[j + 1] = -sn[j] * g[j];
    g[j] = cs[j] * g[j];
    k = j + 1;
    done = std::abs(g[j + 1]) <= goal || !(hj1 > 0.0);  // converged, or the Krylov space is invariant
    if (!done) V.push_back(w / hj1);
  }
  bool ok = done;
  if (k > 0) {
    const Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
    Eigen::VectorXd u = Eigen::VectorXd::Zero(b.size());
    for (int i = 0; i < k; ++i) u += y[i] * V[static_cast<std::size_t>(i)];
    x = tangent_->lu.solve(u);
    ok = ok && x.allFinite();
  }
  tangent_->stale = static_stats_.krylov_iterations - it0 > static_cast<std::uint64_t>(def_.quasi_static.krylov_refresh);
  static_stats_.krylov_seconds += seconds_since(t0);
  return ok;
}

bool World::solve_tangent(const Eigen::VectorXd& b, const std::vector<double>& f0, Eigen::VectorXd& x, bool exact) {
  auto factorize_here = [&] {
    const std::vector<double> f = force_;
    static_residual();  // neighbour lists and plate pairs of this state (the forces are f0 again)
    force_ = f;
    assemble_tangent();
    return tangent_->factorized;
  };
  if (exact || def_.quasi_static.linear_solver == "lu") {
    if (!factorize_here()) return false;
    x = tangent_->lu.solve(b);
    return true;
  }
  if (!tangent_ || !tangent_->factorized || tangent_->stale) {
    if (!factorize_here()) return false;
  }
  if (gmres(b, f0, x)) return true;
  // The preconditioner is stale (many beams broke or contacts changed since it was factorized):
  // factorize the tangent here and solve again; its LU solve alone is the "lu" solver's step.
  ++static_stats_.stale_factorizations;
  if (!factorize_here()) return false;
  if (gmres(b, f0, x)) return true;
  x = tangent_->lu.solve(b);
  return x.allFinite();
}

void World::newton(StaticReport& rep, double& r, int& it) {
  const auto& qs = def_.quasi_static;
  rep.converged = false;
  rep.stalled = false;
  r = static_residual();
  std::vector<double> f_old = force_, q_old, dq(3 * n_);
  double u_old = u_beam_step_;
  auto norm2 = [&](const std::vector<double>& f) {
    double s = 0.0;
    for (std::size_t k = 0; k < 3 * n_; ++k)
      if (free_dof(k)) s += f[k] * f[k];
    return std::sqrt(s);
  };
  double n_old = norm2(f_old);
  const int it0 = it;
  for (; it - it0 < qs.max_newton && r > qs.force_tol; ++it) {
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(3 * n_)), x;
    for (std::size_t k = 0; k < 3 * n_; ++k) rhs[static_cast<Eigen::Index>(k)] = free_dof(k) ? f_old[k] : 0.0;
    // A gmres step that does not descend is taken again with the factorized tangent (the "lu"
    // solver's step): at a seam of the overlap law the matrix-free forward difference follows one
    // side's derivative, the assembled central difference their mean, which descends more often.
    bool exact = false;
  retry:
    if (!solve_tangent(rhs, f_old, x, exact)) {
      rep.message = "the tangent stiffness could not be factorized";
      break;
    }
    double move = 0.0;
    for (std::size_t g = 0; g < n_; ++g) {
      const double dx = x[static_cast<Eigen::Index>(3 * g)], dy = x[static_cast<Eigen::Index>(3 * g + 1)];
      move = std::max(move, std::sqrt(dx * dx + dy * dy) + std::abs(x[static_cast<Eigen::Index>(3 * g + 2)]) * radius_[g]);
    }
    if (!std::isfinite(move)) {
      rep.message = "the Newton step is not finite (singular tangent stiffness)";
      break;
    }
    double alpha = move > qs.max_step ? qs.max_step / move : 1.0;
    for (std::size_t k = 0; k < 3 * n_; ++k) dq[k] = x[static_cast<Eigen::Index>(k)];
    q_old = pos_;
    // Backtracking on the residual's 2-norm: contacts that open or close within the step make
    // the full Newton step overshoot; halve it until the residual falls (at most 12 times).
    double n_new = 0.0;
    bool descent = true;
    for (int ls = 0;; ++ls) {
      for (std::size_t k = 0; k < 3 * n_; ++k)
        if (free_dof(k)) pos_[k] = q_old[k] + alpha * dq[k];
      r = static_residual();
      n_new = norm2(force_);
      if (n_new < n_old) break;
      if (ls == 12) {
        descent = false;
        break;
      }
      alpha *= 0.5;
      ++static_stats_.line_search_cuts;
    }
    if (!descent && !exact && def_.quasi_static.linear_solver == "gmres") {
      ++static_stats_.lu_fallbacks;
      pos_ = q_old;
      static_residual();  // the state, lists and forces of q_old again
      exact = true;
      goto retry;
    }
    // Energy of the relaxation: the work of the net force along the step (trapezoid) is what
    // the solver takes out; the elastic energy falls by the work of the elastic forces.
    double w = 0.0, w_ext = 0.0;
    for (std::size_t k = 0; k < 3 * n_; ++k) w += 0.5 * (f_old[k] + force_[k]) * (pos_[k] - q_old[k]);
    for (const auto& [g, f] : loads_)
      for (int c = 0; c < 3; ++c) w_ext += f[static_cast<std::size_t>(c)] * (pos_[3 * g + c] - q_old[3 * g + c]);
    // (solve_equilibrium takes this back for a load advance.)
    acc_energy_.dissipated += w;
    static_stats_.relaxation_dissipated += w;
    acc_energy_.external_work += w_ext;
    acc_energy_.contact_elastic += -(w - w_ext) - (u_beam_step_ - u_old);
    u_old = u_beam_step_;
    f_old = force_;
    n_old = n_new;
    if (!descent) {
      ++it;
      // A stalled solve is an equilibrium to the precision that matters when its residual is
      // small, or when the full Newton step (K⁻¹ F, the estimated distance to the equilibrium)
      // would change no weak-line beam's failure index by more than a tenth of break_tol.
      if (r <= qs.stall_tol || failure_change(dq) <= 0.1 * qs.break_tol) {
        ++static_stats_.stalled;
        rep.stalled = true;
      } else {
        rep.message = fmt::format("Newton's method stalled at residual {:.3g} > quasi_static.stall_tol = {:.3g} (no descent along the Newton step)",
                                  r, qs.stall_tol);
      }
      break;
    }
  }
  rep.converged = (r <= qs.force_tol || rep.stalled) && std::isfinite(r);
}

void World::damped_relaxation(std::int64_t steps, double gamma) {
  // The step's own phases with the plate held, a drag -γ m v on every dof, no breaking, and the
  // clock standing still. The drag's dissipation is the solver's (relaxation_dissipated).
  for (std::size_t k = 0; k < 3 * n_; ++k) integ_->set_dof(k, pos_[k], vel_[k]);
  for (std::int64_t s = 0; s < steps; ++s) {
    for (auto& ph : phases_) {
      if (ph.name == "breaking") continue;
      if (ph.name == "correct") {
        double p = 0.0;
        for (std::size_t k = 0; k < 3 * n_; ++k) {
          force_[k] -= gamma * dof_mass_[k] * vel_[k];
          p += gamma * dof_mass_[k] * vel_[k] * vel_[k];
        }
        acc_energy_.dissipated += p * ts_.dt;
        static_stats_.relaxation_dissipated += p * ts_.dt;
      }
      if (ph.run == nullptr) continue;
      (this->*ph.run)();
    }
  }
}

StaticReport World::solve_equilibrium(bool relaxation) {
  const auto t0 = Clock::now();
  StaticReport rep;
  const auto& qs = def_.quasi_static;
  // The kinetic energy left is removed by the relaxation.
  double kin = 0.0;
  for (std::size_t q = 0; q < 3 * n_; ++q) kin += 0.5 * vel_[q] * vel_[q] * dof_mass_[q];
  if (relaxation) {
    acc_energy_.dissipated += kin;
    static_stats_.relaxation_dissipated += kin;
  }
  const EnergyReport energy_before = acc_energy_;
  const double relaxed_before = static_stats_.relaxation_dissipated;
  double r = 0.0;
  int it = 0;
  // A load advance that fails is retried by the driver with half the advance, so its solves take
  // one damped round at most; a relaxation after an avalanche has no such way out and takes up to
  // relax_rounds, each twice as long as the one before.
  const std::int64_t rounds = relaxation ? qs.relax_rounds : std::min<std::int64_t>(qs.relax_rounds, 1);
  for (std::int64_t round = 0;; ++round) {
    rep.message.clear();
    newton(rep, r, it);
    if (rep.converged || round >= rounds || !std::isfinite(r)) break;
    // Newton stalled far from the equilibrium: the overlap force is not smooth where a contact's
    // crossing topology changes (a grain's corner passing a plate's or a neighbour's corner),
    // and a state sitting on such a seam has no Newton step that descends. Damped dynamics with
    // the existing force kernels moves it off the seam; then Newton goes on.
    // Each round twice as long as the one before: a state far from its equilibrium (a post-peak
    // bar whose halves still ring) needs more than one short round, one on a seam needs little.
    ++static_stats_.damped_relaxations;
    damped_relaxation(qs.relax_steps << std::min<std::int64_t>(round, 20), qs.relax_drag);
  }
  if (!relaxation) {  // a load advance is booked by book_load_advance
    acc_energy_ = energy_before;
    static_stats_.relaxation_dissipated = relaxed_before;
  }
  if (!std::isfinite(r) && rep.message.empty()) rep.message = "the residual force is not finite";
  if (!rep.converged && rep.message.empty())
    rep.message = fmt::format("no equilibrium after {} Newton iterations (residual {:.3g} > quasi_static.force_tol = {:.3g})",
                              it, r, qs.force_tol);
  rep.iterations = it;
  rep.residual = r;
  // The force array holds the residual of the accepted state: on the pinned x, the pin's reaction.
  if (rep.converged && pin_dof_ < 3 * n_)
    static_stats_.max_pin_reaction = std::max(static_stats_.max_pin_reaction, std::abs(force_[pin_dof_]));
  for (std::size_t k = 0; k < 3 * n_; ++k) integ_->set_dof(k, pos_[k], 0.0);
  rep.seconds = seconds_since(t0);
  ++static_stats_.solves;
  static_stats_.iterations += static_cast<std::uint64_t>(it);
  static_stats_.seconds += rep.seconds;
  return rep;
}

std::vector<double> World::load_response() {
  std::vector<double> dq(3 * n_, 0.0);
  if (!def_.effects.plates) return dq;
  static_residual();  // neighbour lists and plate pairs for this state
  const std::vector<double> f0 = force_;
  // ∂F/∂δ: the top plate's overlap forces on the grains, by central differences in δ.
  const double h = 1e-6 * sp_.cell_size;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * n_));
  std::vector<Vec2> Pg;
  for (const auto& [p, g] : plate_pairs_) {
    if (!plates_[p].moving) continue;
    pose_vertices(g, &pos_[3 * g], Pg);
    const Vec2 Rg{pos_[3 * g], pos_[3 * g + 1]};
    double f[2][3] = {{0, 0, 0}, {0, 0, 0}};
    for (int side = 0; side < 2; ++side) {
      model::Plate moved = plates_[p];
      moved.centre.y() -= plate_disp_ + (side == 0 ? h : -h);
      const auto pp = moved.corners();
      const Vec2 centre = moved.centre;
      const auto o = geometry::overlap_from_edge(pp, Pg, centre, Rg, min_area_, 0);
      if (!o.valid) continue;
      const auto fc = contact_force<false, false>(o, {centre, {0, 0}, 0, kInf}, {Rg, {0, 0}, 0, mass_[g]}, plate_contact_);
      f[side][0] = fc.f_j.x();
      f[side][1] = fc.f_j.y();
      f[side][2] = fc.tau_j;
    }
    for (int c = 0; c < 3; ++c)
      if (free_dof(3 * g + c)) rhs[static_cast<Eigen::Index>(3 * g + c)] += (f[0][c] - f[1][c]) / (2.0 * h);
  }
  Eigen::VectorXd x;
  if (!solve_tangent(rhs, f0, x)) return dq;
  for (std::size_t k = 0; k < 3 * n_; ++k) dq[k] = std::isfinite(x[static_cast<Eigen::Index>(k)]) ? x[static_cast<Eigen::Index>(k)] : 0.0;
  return dq;
}

FailureMax World::max_failure() const {
  FailureMax m;
  m.rank = breakable_rank_.size();
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r) {
    if (rank_broken_[r]) continue;
    const std::uint32_t b = breakable_rank_[r];
    const BeamResult st = beam_state(b);
    const auto& be = sp_.beams[b];
    const double f = failure_index(st.eps, st.theta1, st.theta2, be.eps_th, be.theta_th, def_.breaking.tension_only).value;
    if (m.rank == breakable_rank_.size() || f > m.value) {
      m.value = f;
      m.rank = r;
    }
  }
  return m;
}

double World::failure_along(std::size_t r, const std::vector<double>& dq, double s) const {
  const std::uint32_t b = breakable_rank_[r], i = bi_[b], j = bj_[b];
  const auto& be = sp_.beams[b];
  const BeamResult st = beam_force_e0<false>({pos_[3 * i] + s * dq[3 * i], pos_[3 * i + 1] + s * dq[3 * i + 1]},
                                             {pos_[3 * j] + s * dq[3 * j], pos_[3 * j + 1] + s * dq[3 * j + 1]},
                                             pos_[3 * i + 2] + s * dq[3 * i + 2], pos_[3 * j + 2] + s * dq[3 * j + 2],
                                             rest_[b], e0_[b]);
  return failure_index(st.eps, st.theta1, st.theta2, be.eps_th, be.theta_th, def_.breaking.tension_only).value;
}

double World::failure_change(const std::vector<double>& dq) const {
  double worst = 0.0;
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r)
    if (!rank_broken_[r]) worst = std::max(worst, std::abs(failure_along(r, dq, 1.0) - failure_along(r, dq, 0.0)));
  return worst;
}

double World::predict_break(const std::vector<double>& dq, double s_max, double target) const {
  double best = kInf;
  for (std::size_t r = 0; r < breakable_rank_.size(); ++r) {
    if (rank_broken_[r]) continue;
    auto f = [&](double s) { return failure_along(r, dq, s); };
    if (f(0.0) >= target) return 0.0;
    const double hi_s = std::min(s_max, best);
    if (f(hi_s) < target) continue;  // convex along the path: no crossing before hi_s
    double lo = 0.0, hi = hi_s;
    for (int k = 0; k < 60 && hi - lo > 1e-14 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) >= target ? hi : lo) = mid;
    }
    best = hi;
  }
  return best;
}

}  // namespace crackle::physics
