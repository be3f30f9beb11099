// Scenarios and world truth (see world.hpp).
#include "world.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <filesystem>
#include <toml++/toml.h>

#include "sarrt/pack.hpp"
#include "sarrt_host/mission_toml.hpp"

namespace sarrt_hil {

using sarrt_host::Error;

double Dist::draw(std::mt19937_64& rng) const {
  switch (kind) {
    case kFixed: return a;
    case kNormal: return std::normal_distribution<double>(a, b)(rng);
    case kUniform: return std::uniform_real_distribution<double>(a, b)(rng);
    case kLogUniform: return std::exp(std::uniform_real_distribution<double>(std::log(a), std::log(b))(rng));
  }
  return a;
}

namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(file + ": key '" + key + "': " + what);
  }
};

double num(const toml::node& n, const Ctx& cx, const std::string& key) {
  if (auto v = n.value<double>()) return *v;
  cx.fail(key, "expected a number");
}

Dist parse_dist(const toml::node& n, const Ctx& cx, const std::string& key) {
  Dist d;
  if (n.is_number()) {
    d.a = num(n, cx, key);
    return d;
  }
  const toml::table* t = n.as_table();
  if (t == nullptr) cx.fail(key, "expected a number or { dist = ..., ... }");
  const std::string kind = (*t)["dist"].value_or(std::string("fixed"));
  auto get = [&](const char* k) {
    const toml::node* v = t->get(k);
    if (v == nullptr) cx.fail(key + "." + k, "missing");
    return num(*v, cx, key + "." + k);
  };
  if (kind == "normal") {
    d.kind = Dist::kNormal, d.a = get("mean"), d.b = get("sd");
    if (!(d.b >= 0)) cx.fail(key + ".sd", "must be >= 0");
  } else if (kind == "uniform" || kind == "loguniform") {
    d.kind = kind == "uniform" ? Dist::kUniform : Dist::kLogUniform;
    d.a = get("min"), d.b = get("max");
    if (!(d.b >= d.a) || (d.kind == Dist::kLogUniform && !(d.a > 0))) cx.fail(key, "bad range");
  } else if (kind == "fixed") {
    d.a = get("value");
  } else {
    cx.fail(key + ".dist", "unknown distribution '" + kind + "' (normal, uniform, loguniform, fixed)");
  }
  return d;
}

TruthPart parse_truth_part(const toml::table* t, const Ctx& cx, const std::string& key) {
  TruthPart p;
  if (t == nullptr) return p;
  p.present = true;
  if (const toml::node* n = t->get("intercept")) {
    p.has_intercept = true;
    p.intercept = parse_dist(*n, cx, key + ".intercept");
  }
  if (const toml::table* c = (*t)["covariates"].as_table())
    for (auto&& [k, v] : *c) p.coef.emplace_back(std::string(k.str()), parse_dist(v, cx, key + ".covariates." + std::string(k.str())));
  if (const toml::table* f = (*t)["field"].as_table()) {
    p.field.present = true;
    if (!f->get("rho_m") || !f->get("sigma")) cx.fail(key + ".field", "needs rho_m and sigma");
    p.field.rho_m = parse_dist(*f->get("rho_m"), cx, key + ".field.rho_m");
    p.field.sigma = parse_dist(*f->get("sigma"), cx, key + ".field.sigma");
  }
  for (auto&& [k, v] : *t) {
    const std::string s(k.str());
    if (s != "intercept" && s != "covariates" && s != "field") cx.fail(key + "." + s, "unknown key");
  }
  return p;
}

sarrt_host::FixedSpec parse_fixed(const toml::node& n, int role, const Ctx& cx, const std::string& key) {
  sarrt_host::FixedSpec f;
  f.role = role;
  if (auto s = n.value<std::string>()) {
    f.name = *s;
    return f;
  }
  const toml::table* t = n.as_table();
  if (t == nullptr || !(*t)["name"].is_string()) cx.fail(key, "expected a name or { name, mean, sd }");
  f.name = *(*t)["name"].value<std::string>();
  f.prior.mean = (*t)["mean"].value_or(0.0);
  f.prior.sd = (*t)["sd"].value_or(10.0);
  return f;
}

void parse_model_part(const toml::table* t, int role, bool allow_intercept, const Ctx& cx, const std::string& key,
                      ModelPart* out, sarrt_host::PcPrior* pc) {
  if (t == nullptr) return;
  if (allow_intercept) {
    sarrt_host::FixedSpec ic;
    ic.name = "intercept";
    ic.intercept = true;
    ic.role = 0;
    if (const toml::table* it = (*t)["intercept"].as_table()) {
      ic.prior.mean = (*it)["mean"].value_or(0.0);
      ic.prior.sd = (*it)["sd"].value_or(10.0);
    }
    out->fixed.push_back(ic);
  }
  if (const toml::array* a = (*t)["covariates"].as_array())
    for (const toml::node& n : *a) out->fixed.push_back(parse_fixed(n, role, cx, key + ".covariates"));
  out->field = false;
  if (pc != nullptr) {
    if (const toml::table* f = (*t)["field"].as_table()) {
      out->field = true;
      pc->rho0 = (*f)["rho0_m"].value_or(pc->rho0);
      pc->p_rho = (*f)["p_rho"].value_or(pc->p_rho);
      pc->sigma0 = (*f)["sigma0"].value_or(pc->sigma0);
      pc->p_sigma = (*f)["p_sigma"].value_or(pc->p_sigma);
    }
  }
}

}  // namespace

Scenario load_scenario(const std::string& path) {
  Ctx cx{path};
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ": " + std::string(e.description()));
  }
  Scenario s;
  s.path = path;
  s.name = t["name"].value_or(std::string("?"));
  s.title = t["title"].value_or(std::string());
  const std::string map = t["map"].value_or(std::string());
  if (map.empty()) cx.fail("map", "missing (the map mission file)");
  s.map_mission = std::filesystem::weakly_canonical(std::filesystem::path(path).parent_path() / map).string();
  s.persons_only = t["persons_only"].value_or(false);
  s.replicates = t["replicates"].value_or(15);
  if (const toml::array* a = t["sites"].as_array())
    for (const toml::node& n : *a) {
      const toml::table* st = n.as_table();
      if (st == nullptr) cx.fail("sites", "expected tables");
      s.sites.push_back({(*st)["name"].value_or(std::string("site")), (*st)["x_m"].value_or(0.0),
                         (*st)["y_m"].value_or(0.0), (*st)["width_m"].value_or(200.0)});
    }
  const toml::table* tr = t["truth"].as_table();
  if (tr == nullptr) cx.fail("truth", "missing");
  if (!tr->get("total_persons")) cx.fail("truth.total_persons", "missing");
  s.total_persons = parse_dist(*tr->get("total_persons"), cx, "truth.total_persons");
  s.population = parse_truth_part((*tr)["population"].as_table(), cx, "truth.population");
  s.detection = parse_truth_part((*tr)["detection"].as_table(), cx, "truth.detection");
  s.injury = parse_truth_part((*tr)["injury"].as_table(), cx, "truth.injury");
  if (!s.population.present) cx.fail("truth.population", "missing");
  if (s.detection.has_intercept) cx.fail("truth.detection.intercept", "detection has no intercept (MODEL.md 2)");
  if (!s.persons_only && !s.injury.present) cx.fail("truth.injury", "missing (or set persons_only = true)");
  const toml::table* mo = t["model"].as_table();
  if (mo == nullptr) cx.fail("model", "missing");
  parse_model_part((*mo)["population"].as_table(), 1, true, cx, "model.population", &s.m_population,
                   &s.m_pc_population);
  parse_model_part((*mo)["detection"].as_table(), 2, false, cx, "model.detection", &s.m_detection, nullptr);
  s.m_injury_present = !s.persons_only && (*mo)["injury"].is_table();
  parse_model_part((*mo)["injury"].as_table(), 3, true, cx, "model.injury", &s.m_injury, &s.m_pc_injury);
  return s;
}

ScenarioSetup setup_scenario(const Scenario& sc, const sarrt_host::MissionSpec* map_cache) {
  ScenarioSetup s;
  s.sc = sc;
  s.map = map_cache != nullptr ? *map_cache : sarrt_host::parse_mission_file(sc.map_mission);
  const int N = s.map.nx * s.map.ny;
  const double hx = s.map.width_m / s.map.nx, hy = s.map.height_m / s.map.ny;
  for (const Scenario::Site& site : sc.sites) {
    std::vector<double> b(static_cast<size_t>(N));
    for (int c = 0; c < N; ++c) {
      const double x = (c % s.map.nx + 0.5) * hx - site.x_m, y = (c / s.map.nx + 0.5) * hy - site.y_m;
      b[static_cast<size_t>(c)] = std::exp(-(x * x + y * y) / (2 * site.width_m * site.width_m));
    }
    s.map.cov_names.push_back(site.name);
    s.map.cov.push_back(std::move(b));
  }
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    for (size_t k = 0; k < s.map.cov_names.size(); ++k)
      if (s.map.cov_names[k] == name) return s.map.cov[k];
    std::string known;
    for (const auto& n : s.map.cov_names) known += " " + n;
    throw Error(sc.path + ": unknown covariate '" + name + "' (known:" + known + ")");
  };
  for (const TruthPart* p : {&sc.population, &sc.detection, &sc.injury})
    for (const auto& [name, d] : p->coef) (void)column(name);

  // The model: the map's lattice and terrain, only the covariates it uses.
  sarrt_host::MissionSpec& m = s.model;
  m = s.map;
  m.name = "hil-" + sc.name;
  m.cov_names.clear();
  m.cov.clear();
  auto use = [&](const std::string& name) {
    for (const auto& n : m.cov_names)
      if (n == name) return;
    m.cov_names.push_back(name);
    m.cov.push_back(column(name));
  };
  m.population = sarrt_host::PartSpec{};
  m.population.fixed = sc.m_population.fixed;
  for (const auto& f : sc.m_detection.fixed) m.population.fixed.push_back(f);
  m.population.pc = sc.m_pc_population;
  m.injury = sarrt_host::PartSpec{};
  m.injury.present = sc.m_injury_present;
  if (sc.m_injury_present) {
    m.injury.fixed = sc.m_injury.fixed;
    m.injury.pc = sc.m_pc_injury;
  }
  for (const auto& f : m.population.fixed)
    if (!f.intercept) use(f.name);
  if (m.injury.present)
    for (const auto& f : m.injury.fixed)
      if (!f.intercept) use(f.name);
  if (!sc.m_population.field || (sc.m_injury_present && !sc.m_injury.field))
    throw Error(sc.path + ": the runtime's parts always carry a field (MODEL.md 2): give model.*.field");
  s.pack = sarrt_host::build_pack(m);
  sarrt::PackScratch* scratch = new sarrt::PackScratch;
  sarrt::PackView view{};
  const sarrt::Status st = sarrt::validate_pack(s.pack.data(), s.pack.size, *scratch, &view);
  delete scratch;
  if (st != sarrt::Status::kOk) throw Error(sc.path + ": built pack does not validate");
  s.explore_time.assign(view.explore_time, view.explore_time + N);
  return s;
}

namespace {

// Q(theta) = tau² a K K, K = kappa² I + L (MODEL.md 3), as an Eigen sparse matrix.
Eigen::SparseMatrix<double> build_q(int nx, int ny, double hx, double hy, double rho, double sigma) {
  const int N = nx * ny;
  const double kappa = std::sqrt(8.0) / rho;
  const double tau = 1.0 / (sigma * kappa * std::sqrt(4.0 * M_PI));
  std::vector<Eigen::Triplet<double>> tk;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      double diag = kappa * kappa;
      auto nb = [&](int ii, int jj, double w) {
        if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) return;
        tk.emplace_back(c, jj * nx + ii, -w);
        diag += w;
      };
      nb(i - 1, j, 1 / (hx * hx));
      nb(i + 1, j, 1 / (hx * hx));
      nb(i, j - 1, 1 / (hy * hy));
      nb(i, j + 1, 1 / (hy * hy));
      tk.emplace_back(c, c, diag);
    }
  Eigen::SparseMatrix<double> K(N, N);
  K.setFromTriplets(tk.begin(), tk.end());
  Eigen::SparseMatrix<double> Q = (K * K) * (tau * tau * hx * hy);
  return Q;
}

}  // namespace

std::vector<double> dense_q(int nx, int ny, double hx, double hy, double rho, double sigma) {
  const Eigen::MatrixXd Q(build_q(nx, ny, hx, hy, rho, sigma));
  std::vector<double> out(static_cast<size_t>(Q.size()));
  for (int r = 0; r < Q.rows(); ++r)
    for (int c = 0; c < Q.cols(); ++c) out[static_cast<size_t>(r * Q.cols() + c)] = Q(r, c);
  return out;
}

std::vector<std::vector<double>> sample_gmrf(int nx, int ny, double hx, double hy, double rho, double sigma, int k,
                                             std::mt19937_64& rng) {
  const Eigen::SparseMatrix<double> Q = build_q(nx, ny, hx, hy, rho, sigma);
  // P Q P' = L L'  =>  x = P' L'^-1 z has covariance Q^-1.
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt(Q);
  if (llt.info() != Eigen::Success) throw Error("sample_gmrf: Q not positive definite");
  const int N = nx * ny;
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::vector<double>> out;
  for (int s = 0; s < k; ++s) {
    Eigen::VectorXd z(N);
    for (int c = 0; c < N; ++c) z[c] = g(rng);
    const Eigen::VectorXd y = llt.matrixU().solve(z);
    const Eigen::VectorXd x = llt.permutationPinv() * y;
    out.emplace_back(x.data(), x.data() + N);
  }
  return out;
}

World draw_world(const ScenarioSetup& s, std::uint64_t seed) {
  const sarrt_host::MissionSpec& map = s.map;
  World w;
  w.nx = map.nx, w.ny = map.ny;
  w.hx = map.width_m / map.nx, w.hy = map.height_m / map.ny;
  w.area_km2 = w.hx * w.hy * 1e-6;
  w.persons_only = s.sc.persons_only;
  const int N = w.nx * w.ny;
  std::mt19937_64 rng(seed);
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    for (size_t k = 0; k < map.cov_names.size(); ++k)
      if (map.cov_names[k] == name) return map.cov[k];
    throw Error("draw_world: unknown covariate " + name);
  };
  // Linear predictor of a truth part (without intercept for population: calibrated below).
  auto predictor = [&](const TruthPart& p, const char* tag, std::vector<double>* field) {
    std::vector<double> eta(static_cast<size_t>(N), 0.0);
    if (!p.present) return eta;
    if (p.has_intercept) {
      const double a = p.intercept.draw(rng);
      w.params.emplace_back(std::string(tag) + ".intercept", a);
      for (double& e : eta) e += a;
    }
    for (const auto& [name, d] : p.coef) {
      const double b = d.draw(rng);
      w.params.emplace_back(std::string(tag) + "." + name, b);
      const std::vector<double>& x = column(name);
      for (int c = 0; c < N; ++c) eta[static_cast<size_t>(c)] += b * x[static_cast<size_t>(c)];
    }
    if (p.field.present) {
      const double rho = p.field.rho_m.draw(rng), sigma = p.field.sigma.draw(rng);
      w.params.emplace_back(std::string(tag) + ".rho_m", rho);
      w.params.emplace_back(std::string(tag) + ".sigma", sigma);
      *field = sample_gmrf(w.nx, w.ny, w.hx, w.hy, rho, sigma, 1, rng)[0];
      for (int c = 0; c < N; ++c) eta[static_cast<size_t>(c)] += (*field)[static_cast<size_t>(c)];
    }
    return eta;
  };
  w.xi_pop.assign(static_cast<size_t>(N), 0.0);
  w.xi_inj.assign(static_cast<size_t>(N), 0.0);
  std::vector<double> lp = predictor(s.sc.population, "population", &w.xi_pop);
  std::vector<double> ld = predictor(s.sc.detection, "detection", &w.xi_pop /*unused: no field*/);
  std::vector<double> lq = predictor(s.sc.injury, "injury", &w.xi_inj);
  // Population intercept from the drawn expected total: sum_c A_c lambda_c = total.
  const double total = s.sc.total_persons.draw(rng);
  w.params.emplace_back("total_persons", total);
  double sum = 0.0;
  for (int c = 0; c < N; ++c) sum += w.area_km2 * std::exp(lp[static_cast<size_t>(c)]);
  const double alpha = std::log(total / sum);
  w.params.emplace_back("population.intercept", alpha);
  w.lambda.resize(static_cast<size_t>(N));
  w.r.resize(static_cast<size_t>(N));
  w.q.resize(static_cast<size_t>(N));
  w.persons.assign(static_cast<size_t>(N), 0);
  w.detectable = w.detectable_injured = w.injured = w.persons;
  w.expected_target.resize(static_cast<size_t>(N));
  for (int c = 0; c < N; ++c) {
    const size_t u = static_cast<size_t>(c);
    w.lambda[u] = std::exp(alpha + lp[u]);
    w.r[u] = std::min(1.0, std::exp(ld[u]));
    w.q[u] = w.persons_only ? 1.0 : 1.0 / (1.0 + std::exp(-lq[u]));
    // Persons one by one: each detectable with prob r, injured with prob q.
    const int n = std::poisson_distribution<int>(w.area_km2 * w.lambda[u])(rng);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int k = 0; k < n; ++k) {
      const bool det = U(rng) < w.r[u];
      const bool inj = U(rng) < w.q[u];
      w.persons[u] += 1;
      w.detectable[u] += det;
      w.injured[u] += inj;
      w.detectable_injured[u] += det && inj;
    }
    w.expected_target[u] = w.area_km2 * w.lambda[u] * w.r[u] * w.q[u];
    w.total_target += w.target(c);
  }
  return w;
}

}  // namespace sarrt_hil
