// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// mcmc_oracle.cpp: see mcmc_oracle.hpp.
#include "mcmc_oracle.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace sarrt_test {

namespace {

constexpr double kTwoPi = 6.283185307179586477;

double log_lik(const DenseProblem& pb, const Eigen::VectorXd& eta_v) {
  double ll = 0.0;
  for (int v = 0; v < eta_v.size(); ++v) {
    const double eta = eta_v(v), y = pb.y[static_cast<size_t>(v)], e = pb.e[static_cast<size_t>(v)];
    if (pb.likelihood == 0) {
      ll += y * eta - e * std::exp(eta);
    } else {
      const double l1pe = eta > 0 ? eta + std::log1p(std::exp(-eta)) : std::log1p(std::exp(eta));
      ll += y * eta - e * l1pe;
    }
  }
  return ll;
}

}  // namespace

McmcResult mcmc_latent(const DenseProblem& pb, double log_rho, double log_sigma, const McmcOptions& opt) {
  McmcResult r;
  const DenseResult la = dense_laplace(pb, log_rho, log_sigma);
  if (!la.ok) return r;
  const int N = pb.nx * pb.ny, p = static_cast<int>(pb.X.cols()), n = N + p;
  const int m = static_cast<int>(pb.cells.size());
  // Sparse Qz and the design rows.
  const Eigen::MatrixXd Qd = dense_q(pb, log_rho, log_sigma);
  std::vector<Eigen::Triplet<double>> tq;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
      if (Qd(i, j) != 0.0) tq.emplace_back(i, j, Qd(i, j));
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < p; ++k) {
    tq.emplace_back(N + k, N + k, 1.0 / (pb.beta_sd(k) * pb.beta_sd(k)));
    mu(N + k) = pb.beta_mean(k);
  }
  Eigen::SparseMatrix<double> Qz(n, n);
  Qz.setFromTriplets(tq.begin(), tq.end());
  std::vector<Eigen::Triplet<double>> ta;
  for (int v = 0; v < m; ++v) {
    const int c = pb.cells[static_cast<size_t>(v)];
    ta.emplace_back(v, c, 1.0);
    for (int k = 0; k < p; ++k) ta.emplace_back(v, N + k, pb.X(c, k));
  }
  Eigen::SparseMatrix<double> Av(m, n);
  Av.setFromTriplets(ta.begin(), ta.end());
  // W at the mode (the reference's precision P = Qz + Av' W Av).
  const Eigen::VectorXd eta0 = Av * la.z;
  Eigen::VectorXd w(m);
  for (int v = 0; v < m; ++v) {
    const double e = pb.e[static_cast<size_t>(v)];
    if (pb.likelihood == 0) {
      w(v) = e * std::exp(eta0(v));
    } else {
      const double q = 1.0 / (1.0 + std::exp(-eta0(v)));
      w(v) = e * q * (1.0 - q);
    }
  }
  const Eigen::SparseMatrix<double> P = Qz + Eigen::SparseMatrix<double>(Av.transpose() * w.asDiagonal() * Av);
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(P);
  if (llt.info() != Eigen::Success) return r;
  const Eigen::VectorXd zs = la.z;
  auto log_target = [&](const Eigen::VectorXd& z) {
    const Eigen::VectorXd d = z - mu, x = z - zs;
    const Eigen::VectorXd ax = Av * x;
    const double xpx = x.dot(Qz * x) + ax.dot(w.asDiagonal() * ax);
    return log_lik(pb, Av * z) - 0.5 * d.dot(Qz * d) + 0.5 * xpx;
  };
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  Eigen::VectorXd u(n), x = Eigen::VectorXd::Zero(n), nu(n), xt(n);
  double lt = log_target(zs + x);
  long evals = 0;
  const int B = opt.batches, per = opt.samples / B;
  const int S = per * B;
  // Per-cell accumulators: sums over all kept samples and per batch.
  Eigen::ArrayXd s1 = Eigen::ArrayXd::Zero(N), s2 = s1, s3 = s1, se1 = s1, sl1 = s1;
  Eigen::ArrayXd zs1 = Eigen::ArrayXd::Zero(n), zs2 = zs1;
  Eigen::ArrayXXd bm_eta = Eigen::ArrayXXd::Zero(N, B), bm_exp = bm_eta, bm_log = bm_eta;
  // Third moments about the Laplace mean (shifted later).
  const Eigen::VectorXd eta_ref = la.eta_mean;
  Eigen::MatrixXd keep;
  if (opt.quantiles) keep.resize(S, N);
  for (int it = -opt.burn_in; it < S; ++it) {
    for (int i = 0; i < n; ++i) u(i) = nd(rng);
    nu = llt.permutationPinv() * Eigen::VectorXd(llt.matrixU().solve(u));
    const double log_y = lt + std::log(ud(rng));
    double th = kTwoPi * ud(rng);
    double lo = th - kTwoPi, hi = th;
    for (int guard = 0; guard < 200; ++guard) {
      xt = x * std::cos(th) + nu * std::sin(th);
      const double l = log_target(zs + xt);
      ++evals;
      if (l > log_y) {
        x = xt;
        lt = l;
        break;
      }
      if (th < 0.0) lo = th; else hi = th;
      th = lo + (hi - lo) * ud(rng);
    }
    if (it < 0) continue;
    const Eigen::VectorXd z = zs + x;
    const int b = it / per;
    zs1 += z.array();
    zs2 += z.array().square();
    for (int c = 0; c < N; ++c) {
      double e = z(c);
      for (int k = 0; k < p; ++k) e += pb.X(c, k) * z(N + k);
      const double d = e - eta_ref(c);
      s1(c) += d;
      s2(c) += d * d;
      s3(c) += d * d * d;
      const double ex = std::exp(e), lg = 1.0 / (1.0 + std::exp(-e));
      se1(c) += ex;
      sl1(c) += lg;
      bm_eta(c, b) += e;
      bm_exp(c, b) += ex;
      bm_log(c, b) += lg;
      if (opt.quantiles) keep(it, c) = e;
    }
  }
  const double Sd = S;
  r.z_mean = (zs1 / Sd).matrix();
  r.z_sd = (zs2 / Sd - (zs1 / Sd).square()).max(0.0).sqrt().matrix();
  const Eigen::ArrayXd m1 = s1 / Sd, m2 = s2 / Sd, m3 = s3 / Sd;
  r.eta_mean = (eta_ref.array() + m1).matrix();
  const Eigen::ArrayXd var = (m2 - m1.square()).max(0.0);
  r.eta_sd = var.sqrt().matrix();
  r.eta_skew = (m3 - 3.0 * m1 * m2 + 2.0 * m1.cube()).matrix();
  r.exp_mean = (se1 / Sd).matrix();
  r.logistic_mean = (sl1 / Sd).matrix();
  auto batch_se = [&](const Eigen::ArrayXXd& bm) {
    Eigen::VectorXd se(N);
    for (int c = 0; c < N; ++c) {
      const Eigen::ArrayXd v = bm.row(c).transpose() / per;
      const double mean = v.mean();
      se(c) = std::sqrt((v - mean).square().sum() / (B - 1) / B);
    }
    return se;
  };
  if (opt.quantiles) {
    r.eta_q05.resize(N);
    r.eta_q95.resize(N);
    std::vector<double> col(static_cast<size_t>(S));
    for (int c = 0; c < N; ++c) {
      for (int i = 0; i < S; ++i) col[static_cast<size_t>(i)] = keep(i, c);
      std::sort(col.begin(), col.end());
      r.eta_q05(c) = col[static_cast<size_t>(0.05 * (S - 1))];
      r.eta_q95(c) = col[static_cast<size_t>(0.95 * (S - 1))];
    }
  }
  r.eta_mean_se = batch_se(bm_eta);
  r.exp_mean_se = batch_se(bm_exp);
  r.logistic_mean_se = batch_se(bm_log);
  r.max_se_over_sd = 0.0;
  r.min_ess = 1e300;
  r.max_rel_se_exp = 0.0;
  for (int c = 0; c < N; ++c) {
    r.max_se_over_sd = std::max(r.max_se_over_sd, r.eta_mean_se(c) / r.eta_sd(c));
    r.min_ess = std::min(r.min_ess, var(c) / (r.eta_mean_se(c) * r.eta_mean_se(c)));
    r.max_rel_se_exp = std::max(r.max_rel_se_exp, r.exp_mean_se(c) / r.exp_mean(c));
  }
  r.evals_per_sample = static_cast<double>(evals) / (S + opt.burn_in);
  r.ok = true;
  return r;
}

}  // namespace sarrt_test
