// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// dense_laplace.cpp: see dense_laplace.hpp.
#include "dense_laplace.hpp"

#include <algorithm>
#include <cmath>

namespace sarrt_test {

Eigen::MatrixXd dense_laplacian(int nx, int ny, double hx, double hy) {
  const int N = nx * ny;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N, N);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      auto link = [&](int c2, double w) {
        L(c, c2) -= w;
        L(c, c) += w;
      };
      if (i > 0) link(c - 1, 1.0 / (hx * hx));
      if (i + 1 < nx) link(c + 1, 1.0 / (hx * hx));
      if (j > 0) link(c - nx, 1.0 / (hy * hy));
      if (j + 1 < ny) link(c + nx, 1.0 / (hy * hy));
    }
  }
  return L;
}

Eigen::MatrixXd dense_q(const DenseProblem& pb, double log_rho, double log_sigma) {
  const double rho = std::exp(log_rho), sigma = std::exp(log_sigma);
  const double kappa = std::sqrt(8.0) / rho;
  const double tau = 1.0 / (sigma * kappa * std::sqrt(4.0 * M_PI));
  const int N = pb.nx * pb.ny;
  const Eigen::MatrixXd K =
      kappa * kappa * Eigen::MatrixXd::Identity(N, N) + dense_laplacian(pb.nx, pb.ny, pb.hx, pb.hy);
  return tau * tau * pb.hx * pb.hy * K * K;
}

double dense_log_prior(const DenseProblem& pb, double log_rho, double log_sigma) {
  if (!pb.pc_on) return 0.0;
  const double rho = std::exp(log_rho), sigma = std::exp(log_sigma);
  const double l1 = -std::log(pb.p_rho) * pb.rho0, l2 = -std::log(pb.p_sigma) / pb.sigma0;
  // density in (rho, sigma) times the Jacobian rho * sigma
  return std::log(l1) - 2.0 * std::log(rho) - l1 / rho + std::log(l2) - l2 * sigma + std::log(rho) +
         std::log(sigma);
}

namespace {
struct LikTerms {
  double ll = 0.0;
  Eigen::VectorXd d1, w;  // per visited cell
};

LikTerms lik(const DenseProblem& pb, const Eigen::VectorXd& eta_v) {
  LikTerms t;
  const int m = static_cast<int>(pb.cells.size());
  t.d1.resize(m);
  t.w.resize(m);
  for (int v = 0; v < m; ++v) {
    const double eta = eta_v(v), y = pb.y[static_cast<size_t>(v)], e = pb.e[static_cast<size_t>(v)];
    if (pb.likelihood == 0) {
      const double mu = e * std::exp(eta);
      t.ll += (y > 0 ? y * std::log(mu) : 0.0) - mu - std::lgamma(y + 1.0);
      t.d1(v) = y - mu;
      t.w(v) = mu;
    } else {
      const double p = 1.0 / (1.0 + std::exp(-eta));
      t.ll += std::lgamma(e + 1.0) - std::lgamma(y + 1.0) - std::lgamma(e - y + 1.0) +
              (y > 0 ? y * std::log(p) : 0.0) + (e - y > 0 ? (e - y) * std::log1p(-p) : 0.0);
      t.d1(v) = y - e * p;
      t.w(v) = e * p * (1.0 - p);
    }
  }
  return t;
}
}  // namespace

DenseResult dense_laplace(const DenseProblem& pb, double log_rho, double log_sigma) {
  DenseResult r;
  const int N = pb.nx * pb.ny, p = static_cast<int>(pb.X.cols()), n = N + p;
  const int m = static_cast<int>(pb.cells.size());
  Eigen::MatrixXd Qz = Eigen::MatrixXd::Zero(n, n);
  Qz.topLeftCorner(N, N) = dense_q(pb, log_rho, log_sigma);
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < p; ++k) {
    Qz(N + k, N + k) = 1.0 / (pb.beta_sd(k) * pb.beta_sd(k));
    mu(N + k) = pb.beta_mean(k);
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, n);  // all cells
  A.leftCols(N).setIdentity();
  A.rightCols(p) = pb.X;
  Eigen::MatrixXd Av(m, n);  // visited rows
  for (int v = 0; v < m; ++v) Av.row(v) = A.row(pb.cells[static_cast<size_t>(v)]);

  auto f = [&](const Eigen::VectorXd& z, LikTerms* out) {
    LikTerms t = lik(pb, Av * z);
    const double val = t.ll - 0.5 * (z - mu).dot(Qz * (z - mu));
    if (out) *out = t;
    return val;
  };
  Eigen::VectorXd z = mu;
  LikTerms t;
  double fz = f(z, &t);
  Eigen::MatrixXd P;
  for (int it = 0; it < 200; ++it) {
    P = Qz + Av.transpose() * t.w.asDiagonal() * Av;
    const Eigen::VectorXd g = Av.transpose() * t.d1 - Qz * (z - mu);
    const Eigen::VectorXd dz = P.llt().solve(g);
    // Newton decrement (posterior-SD units): a test rounding in f cannot
    // defeat; below 0.05 the full step is taken without comparing f values
    // (near the mode their differences are below rounding).
    const double lam = std::sqrt(std::max(0.0, g.dot(dz)));
    if (dz.cwiseAbs().maxCoeff() < 1e-13 || lam < 1e-12) {
      z += dz;
      fz = f(z, &t);
      break;
    }
    double step = 1.0;
    bool ok = false;
    for (int h = 0; h < 60; ++h) {
      LikTerms tt;
      const Eigen::VectorXd zt = z + step * dz;
      const double ft = f(zt, &tt);
      if (ft >= fz || (h == 0 && lam < 0.05 && std::isfinite(ft))) {
        z = zt;
        fz = ft;
        t = tt;
        ok = true;
        break;
      }
      step *= 0.5;
    }
    ++r.newton_iterations;
    if (!ok) break;
  }
  P = Qz + Av.transpose() * t.w.asDiagonal() * Av;
  Eigen::LLT<Eigen::MatrixXd> lp(P), lq(Qz);
  if (lp.info() != Eigen::Success || lq.info() != Eigen::Success) return r;
  auto logdet = [](const Eigen::LLT<Eigen::MatrixXd>& l) {
    return 2.0 * l.matrixL().toDenseMatrix().diagonal().array().log().sum();
  };
  r.z = z;
  r.log_ml = fz + 0.5 * logdet(lq) - 0.5 * logdet(lp);
  r.log_prior = dense_log_prior(pb, log_rho, log_sigma);
  r.cov = lp.solve(Eigen::MatrixXd::Identity(n, n));
  r.sd = r.cov.diagonal().cwiseSqrt();
  r.eta_mean = A * z;
  r.eta_var = (A * r.cov * A.transpose()).diagonal();
  r.ok = true;
  return r;
}

double dense_objective(const DenseProblem& pb, double log_rho, double log_sigma) {
  const DenseResult r = dense_laplace(pb, log_rho, log_sigma);
  return r.log_ml + r.log_prior;
}

Eigen::MatrixXd dense_design(const DenseProblem& pb) {
  const int N = pb.nx * pb.ny, p = static_cast<int>(pb.X.cols());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N + p);
  A.leftCols(N).setIdentity();
  A.rightCols(p) = pb.X;
  return A;
}

}  // namespace sarrt_test
