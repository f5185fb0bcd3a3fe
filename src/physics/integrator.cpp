#include "physics/integrator.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace crackle::physics {
namespace {

constexpr int kValues = 6;
// Below this many degrees of freedom the loops run on one thread (a fork/join costs more).
constexpr std::size_t kParallelDofs = 3 * 512;

class Gear final : public Integrator {
 public:
  Gear(double dt, double c0, const std::vector<double>& pos, const std::vector<double>& vel)
      : dt_(dt), c_{c0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0} {
    for (auto& r : r_) r.assign(pos.size(), 0.0);
    r_[0] = pos;
    for (std::size_t k = 0; k < vel.size(); ++k) r_[1][k] = vel[k] * dt_;
  }

  void predict(std::vector<double>& pos, std::vector<double>& vel) override {
    // r_j^P = Σ_{k≥j} C(k,j) r_k, evaluated in place in ascending j (r_k, k > j, still old);
    // the state where forces are evaluated is written in the same pass.
    double* r0 = r_[0].data();
    double* r1 = r_[1].data();
    double* r2 = r_[2].data();
    double* r3 = r_[3].data();
    double* r4 = r_[4].data();
    const double* r5 = r_[5].data();
    double* q = pos.data();
    double* qd = vel.data();
    const double inv = 1.0 / dt_;
    const std::size_t n = r_[0].size();
#pragma omp parallel for simd schedule(static) if (n > kParallelDofs)
    for (std::size_t k = 0; k < n; ++k) {
      r0[k] += r1[k] + r2[k] + r3[k] + r4[k] + r5[k];
      r1[k] += 2.0 * r2[k] + 3.0 * r3[k] + 4.0 * r4[k] + 5.0 * r5[k];
      r2[k] += 3.0 * r3[k] + 6.0 * r4[k] + 10.0 * r5[k];
      r3[k] += 4.0 * r4[k] + 10.0 * r5[k];
      r4[k] += 5.0 * r5[k];
      q[k] = r0[k];
      qd[k] = r1[k] * inv;
    }
  }

  void correct(const std::vector<double>& acc, std::vector<double>& pos,
               std::vector<double>& vel) override {
    const double h2 = 0.5 * dt_ * dt_;
    const double c0 = c_[0], c1 = c_[1], c2 = c_[2], c3 = c_[3], c4 = c_[4], c5 = c_[5];
    double* r0 = r_[0].data();
    double* r1 = r_[1].data();
    double* r2 = r_[2].data();
    double* r3 = r_[3].data();
    double* r4 = r_[4].data();
    double* r5 = r_[5].data();
    const double* a = acc.data();
    double* q = pos.data();
    double* qd = vel.data();
    const double inv = 1.0 / dt_;
    const std::size_t n = r_[0].size();
#pragma omp parallel for simd schedule(static) if (n > kParallelDofs)
    for (std::size_t k = 0; k < n; ++k) {
      const double delta = a[k] * h2 - r2[k];
      r0[k] += c0 * delta;
      r1[k] += c1 * delta;
      r2[k] += c2 * delta;
      r3[k] += c3 * delta;
      r4[k] += c4 * delta;
      r5[k] += c5 * delta;
      q[k] = r0[k];
      qd[k] = r1[k] * inv;
    }
  }

  void set_dof(std::size_t k, double q, double qdot, double qddot) override {
    r_[0][k] = q;
    r_[1][k] = qdot * dt_;
    r_[2][k] = 0.5 * qddot * dt_ * dt_;
    for (int j = 3; j < kValues; ++j) r_[j][k] = 0.0;
  }

  void state(model::StateArchive& ar) override {
    ar.tag("gear5");
    for (auto& r : r_) ar.vec(r);
  }

 private:
  double dt_;
  std::array<double, kValues> c_;
  std::array<std::vector<double>, kValues> r_;
};

class Verlet final : public Integrator {
 public:
  Verlet(double dt, const std::vector<double>& pos, const std::vector<double>& vel)
      : dt_(dt), x_(pos), v_(vel), a_(pos.size(), 0.0) {}

  void predict(std::vector<double>& pos, std::vector<double>& vel) override {
    const std::size_t n = x_.size();
    double* x = x_.data();
    double* v = v_.data();
    const double* a = a_.data();
    double* q = pos.data();
    double* qd = vel.data();
    const double dt = dt_;
#pragma omp parallel for simd schedule(static) if (n > kParallelDofs)
    for (std::size_t k = 0; k < n; ++k) {
      v[k] += 0.5 * dt * a[k];  // half kick with a(t)
      x[k] += dt * v[k];        // drift
      qd[k] = v[k] + 0.5 * dt * a[k];  // estimate of v(t + Δt) for damping forces
      q[k] = x[k];
    }
  }

  void correct(const std::vector<double>& acc, std::vector<double>& pos,
               std::vector<double>& vel) override {
    const std::size_t n = x_.size();
    const double* x = x_.data();
    double* v = v_.data();
    double* a = a_.data();
    const double* an = acc.data();
    double* q = pos.data();
    double* qd = vel.data();
    const double dt = dt_;
#pragma omp parallel for simd schedule(static) if (n > kParallelDofs)
    for (std::size_t k = 0; k < n; ++k) {
      a[k] = an[k];
      v[k] += 0.5 * dt * a[k];
      q[k] = x[k];
      qd[k] = v[k];
    }
  }

  void set_dof(std::size_t k, double q, double qdot, double qddot) override {
    x_[k] = q;
    v_[k] = qdot;
    a_[k] = qddot;
  }

  void state(model::StateArchive& ar) override {
    ar.tag("verlet");
    ar.vec(x_);
    ar.vec(v_);
    ar.vec(a_);
  }

 private:
  double dt_;
  std::vector<double> x_, v_, a_;
};

/// One-step amplification matrix of the Gear scheme on q̈ = -ω² q - 2ζω q̇ with h = ω Δt
/// (forces at the predicted position and velocity, as in World).
Eigen::MatrixXd gear_matrix(double h, double c0, double zeta) {
  const double c[kValues] = {c0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0};
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(kValues, kValues);
  for (int j = 0; j < kValues; ++j)
    for (int k = j; k < kValues; ++k) P(j, k) = std::tgamma(k + 1) / (std::tgamma(j + 1) * std::tgamma(k - j + 1));
  // a Δt²/2 = -(h²/2) r0 - ζ h r1 (r1 = Δt q̇); Δ = a Δt²/2 - r2^P.
  Eigen::RowVectorXd d = Eigen::RowVectorXd::Zero(kValues);
  d(0) = -0.5 * h * h;
  d(1) = -zeta * h;
  d(2) = -1.0;
  Eigen::VectorXd cv(kValues);
  for (int j = 0; j < kValues; ++j) cv(j) = c[j];
  return (Eigen::MatrixXd::Identity(kValues, kValues) + cv * d) * P;
}

/// Velocity Verlet as implemented (damping force at the velocity estimate v + a Δt), on
/// q̈ = -ω² q - 2ζω q̇. State s = (q, p = Δt q̇, b = Δt² q̈); the map is linear, so its matrix
/// is the image of the unit vectors.
Eigen::MatrixXd verlet_matrix(double h, double zeta) {
  Eigen::MatrixXd A(3, 3);
  for (int c = 0; c < 3; ++c) {
    double q = c == 0, p = c == 1, b = c == 2;
    const double ph = p + 0.5 * b;
    q += ph;
    const double pest = ph + 0.5 * b;
    b = -h * h * q - 2.0 * zeta * h * pest;
    p = ph + 0.5 * b;
    A(0, c) = q;
    A(1, c) = p;
    A(2, c) = b;
  }
  return A;
}

double spectral_radius(const Eigen::MatrixXd& A) {
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

double amplification_radius(const std::string& scheme, double gear_c0, double zeta, double h) {
  return scheme == "verlet" ? spectral_radius(verlet_matrix(h, zeta))
                            : spectral_radius(gear_matrix(h, gear_c0, zeta));
}

double stability_limit_h(const std::string& scheme, double gear_c0, double zeta) {
  auto radius = [&](double h) { return amplification_radius(scheme, gear_c0, zeta, h); };
  // Stable: the amplitude grows by less than a factor e over 10⁷ steps (ρ ≤ 1 + 1e-7). The
  // 6-value Gear scheme with c0 = 3/20 has a marginal root ρ ≈ 1 + 1e-8 over a wide band of
  // h; a stricter test would report that band as unstable although it never shows in a run.
  auto stable = [&](double h) { return radius(h) <= 1.0 + 1e-7; };
  // Scan upwards for the first unstable h, then bisect (the stable set starts at 0).
  double lo = 1e-3, hi = lo;
  while (stable(hi) && hi < 10.0) {
    lo = hi;
    hi *= 1.1;
  }
  if (hi >= 10.0) throw std::runtime_error("stability_limit_h: no limit found");
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::unique_ptr<Integrator> make_gear(double dt, double c0, const std::vector<double>& pos,
                                      const std::vector<double>& vel) {
  return std::make_unique<Gear>(dt, c0, pos, vel);
}

std::unique_ptr<Integrator> make_verlet(double dt, const std::vector<double>& pos,
                                        const std::vector<double>& vel) {
  return std::make_unique<Verlet>(dt, pos, vel);
}

}  // namespace crackle::physics
