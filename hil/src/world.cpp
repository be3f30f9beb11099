// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Scenarios and world truth (see world.hpp).
#include "world.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "sarrt/pack.hpp"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/mission_toml.hpp"

namespace sarrt_hil {

using sarrt_host::Error;

double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double standard_normal(Rng& rng) {
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0, v = 2.0 * uniform01(rng) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

std::int64_t poisson(Rng& rng, double mean) {
  std::int64_t n = 0;
  while (mean > 0.0) {
    const double m = std::min(mean, 256.0);
    mean -= m;
    // Inversion: the smallest k with U < F(k), F the Poisson(m) CDF.
    const double u = uniform01(rng);
    double p = std::exp(-m), cdf = p;
    std::int64_t k = 0;
    while (u >= cdf && k < 100000) {
      ++k;
      p *= m / static_cast<double>(k);
      cdf += p;
      if (p == 0.0 && static_cast<double>(k) > m) break;  // rounding: the CDF stopped short of 1
    }
    n += k;
  }
  return n;
}

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

std::uint64_t world_seed_of(const std::string& name, int replicate, std::uint64_t world_seed, int attempt) {
  std::uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a-64
  for (unsigned char ch : name) h = (h ^ ch) * 0x100000001B3ull;
  h = splitmix64(h);
  h = splitmix64(h ^ world_seed);
  h = splitmix64(h ^ static_cast<std::uint64_t>(replicate));
  return splitmix64(h ^ static_cast<std::uint64_t>(attempt));
}

double Dist::draw(Rng& rng) const {
  switch (kind) {
    case kFixed: return a;
    case kNormal: return a + b * standard_normal(rng);
    case kUniform: return a + (b - a) * uniform01(rng);
    case kLogUniform: return std::exp(std::log(a) + (std::log(b) - std::log(a)) * uniform01(rng));
  }
  return a;
}

double Dist::lowest() const { return kind == kNormal ? a - 6 * b : a; }
double Dist::highest() const { return kind == kNormal ? a + 6 * b : kind == kFixed ? a : b; }

namespace {

// Error context: "<file>:<line>: key '<path>': <what>", unknown keys refused
// (as mission.toml, precompute/src/mission_toml.cpp).
struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const toml::node* at, const std::string& what) const {
    std::string where = file;
    if (at != nullptr && at->source().begin.line > 0) where += ":" + std::to_string(at->source().begin.line);
    throw Error(where + ": key '" + key + "': " + what);
  }
  void keys(const toml::table& t, const std::string& path, std::initializer_list<const char*> allowed) const {
    for (auto&& [k, v] : t) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || k.str() == a;
      if (ok) continue;
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()), &v,
           "unknown key (allowed: " + list + ")");
    }
  }
  const toml::table* table(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(path + key, n, "expected a table");
    return n->as_table();
  }
  std::string str(const toml::table& t, const std::string& path, const char* key, const std::string& dflt) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return dflt;
    if (!n->is_string()) fail(path + key, n, "expected a string");
    return *n->value<std::string>();
  }
};

double num(const toml::node& n, const Ctx& cx, const std::string& key) {
  if (!n.is_number()) cx.fail(key, &n, "expected a number");
  const double x = n.is_integer() ? static_cast<double>(*n.value<std::int64_t>()) : *n.value<double>();
  if (!std::isfinite(x)) cx.fail(key, &n, "must be finite");
  return x;
}

double num_at(const toml::table& t, const Ctx& cx, const std::string& path, const char* key,
              std::optional<double> dflt) {
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (!dflt) cx.fail(path + key, &t, "missing (expected a number)");
    return *dflt;
  }
  return num(*n, cx, path + key);
}

Dist parse_dist(const toml::node& n, const Ctx& cx, const std::string& key) {
  Dist d;
  if (n.is_number()) {
    d.a = num(n, cx, key);
    return d;
  }
  const toml::table* t = n.as_table();
  if (t == nullptr) cx.fail(key, &n, "expected a number or { dist = ..., ... }");
  const std::string kind = cx.str(*t, key + ".", "dist", "fixed");
  if (kind == "normal") {
    cx.keys(*t, key, {"dist", "mean", "sd"});
    d.kind = Dist::kNormal, d.a = num_at(*t, cx, key + ".", "mean", std::nullopt);
    d.b = num_at(*t, cx, key + ".", "sd", std::nullopt);
    if (!(d.b >= 0)) cx.fail(key + ".sd", t->get("sd"), "must be >= 0");
  } else if (kind == "uniform" || kind == "loguniform") {
    cx.keys(*t, key, {"dist", "min", "max"});
    d.kind = kind == "uniform" ? Dist::kUniform : Dist::kLogUniform;
    d.a = num_at(*t, cx, key + ".", "min", std::nullopt), d.b = num_at(*t, cx, key + ".", "max", std::nullopt);
    if (!(d.b >= d.a)) cx.fail(key, t, "max must be >= min");
    if (d.kind == Dist::kLogUniform && !(d.a > 0)) cx.fail(key + ".min", t->get("min"), "loguniform needs min > 0");
  } else if (kind == "fixed") {
    cx.keys(*t, key, {"dist", "value"});
    d.a = num_at(*t, cx, key + ".", "value", std::nullopt);
  } else {
    cx.fail(key + ".dist", t->get("dist"), "unknown distribution '" + kind + "' (normal, uniform, loguniform, fixed)");
  }
  return d;
}

// A distribution whose whole support (normal: +-6 sd) lies in (lo, hi].
Dist positive_dist(const toml::node& n, const Ctx& cx, const std::string& key, double hi, const char* what) {
  const Dist d = parse_dist(n, cx, key);
  if (!(d.lowest() > 0.0)) cx.fail(key, &n, std::string(what) + " must be > 0 over the whole distribution");
  if (!(d.highest() <= hi)) {
    char lim[64];
    std::snprintf(lim, sizeof lim, "%g", hi);
    cx.fail(key, &n, std::string(what) + " must be at most " + lim + " over the whole distribution");
  }
  return d;
}

TruthPart parse_truth_part(const toml::table* t, const Ctx& cx, const std::string& key, bool allow_intercept,
                           bool allow_field) {
  TruthPart p;
  if (t == nullptr) return p;
  p.present = true;
  if (allow_intercept && allow_field)
    cx.keys(*t, key, {"intercept", "covariates", "field"});
  else
    cx.keys(*t, key, {"covariates"});  // detection: no intercept, no field (docs/model.md 2)
  if (const toml::node* n = t->get("intercept")) {
    p.has_intercept = true;
    p.intercept = parse_dist(*n, cx, key + ".intercept");
  }
  if (const toml::table* c = cx.table(*t, key + ".", "covariates"))
    for (auto&& [k, v] : *c)
      p.coef.emplace_back(std::string(k.str()), parse_dist(v, cx, key + ".covariates." + std::string(k.str())));
  if (const toml::table* f = cx.table(*t, key + ".", "field")) {
    p.field.present = true;
    cx.keys(*f, key + ".field", {"rho_m", "sigma"});
    if (!f->get("rho_m") || !f->get("sigma")) cx.fail(key + ".field", f, "needs rho_m and sigma");
    p.field.rho_m = positive_dist(*f->get("rho_m"), cx, key + ".field.rho_m", 1e7, "the range (m)");
    p.field.sigma = positive_dist(*f->get("sigma"), cx, key + ".field.sigma", 20.0, "the marginal sd");
  }
  return p;
}

sarrt_host::CoefPrior parse_prior(const toml::table& t, const Ctx& cx, const std::string& key) {
  sarrt_host::CoefPrior pr;
  pr.mean = num_at(t, cx, key + ".", "mean", 0.0);
  pr.sd = num_at(t, cx, key + ".", "sd", 10.0);
  if (!(pr.sd > 0.0)) cx.fail(key + ".sd", t.get("sd"), "must be > 0");
  return pr;
}

sarrt_host::FixedSpec parse_fixed(const toml::node& n, int role, const Ctx& cx, const std::string& key) {
  sarrt_host::FixedSpec f;
  f.role = role;
  if (auto s = n.value<std::string>()) {
    f.name = *s;
    return f;
  }
  const toml::table* t = n.as_table();
  if (t == nullptr || !(*t)["name"].is_string()) cx.fail(key, &n, "expected a name or { name, mean, sd }");
  cx.keys(*t, key, {"name", "mean", "sd"});
  f.name = *(*t)["name"].value<std::string>();
  f.prior = parse_prior(*t, cx, key);
  return f;
}

void parse_model_part(const toml::table* t, int role, bool allow_intercept, const Ctx& cx, const std::string& key,
                      ModelPart* out, sarrt_host::PcPrior* pc) {
  if (t == nullptr) return;
  if (pc != nullptr)
    cx.keys(*t, key, {"intercept", "covariates", "field"});
  else
    cx.keys(*t, key, {"covariates"});
  if (allow_intercept) {
    sarrt_host::FixedSpec ic;
    ic.name = "intercept";
    ic.intercept = true;
    ic.role = 0;
    if (const toml::table* it = cx.table(*t, key + ".", "intercept")) {
      cx.keys(*it, key + ".intercept", {"mean", "sd"});
      ic.prior = parse_prior(*it, cx, key + ".intercept");
    }
    out->fixed.push_back(ic);
  }
  if (const toml::node* cn = t->get("covariates")) {
    const toml::array* a = cn->as_array();
    if (a == nullptr) cx.fail(key + ".covariates", cn, "expected an array of names or { name, mean, sd }");
    for (size_t k = 0; k < a->size(); ++k)
      out->fixed.push_back(parse_fixed(*a->get(k), role, cx, key + ".covariates[" + std::to_string(k) + "]"));
  }
  out->field = false;
  if (pc != nullptr) {
    if (const toml::table* f = cx.table(*t, key + ".", "field")) {
      out->field = true;
      const std::string fk = key + ".field";
      cx.keys(*f, fk, {"rho0_m", "p_rho", "sigma0", "p_sigma"});
      pc->rho0 = num_at(*f, cx, fk + ".", "rho0_m", pc->rho0);
      pc->p_rho = num_at(*f, cx, fk + ".", "p_rho", pc->p_rho);
      pc->sigma0 = num_at(*f, cx, fk + ".", "sigma0", pc->sigma0);
      pc->p_sigma = num_at(*f, cx, fk + ".", "p_sigma", pc->p_sigma);
      if (!(pc->rho0 > 0)) cx.fail(fk + ".rho0_m", f->get("rho0_m"), "must be > 0");
      if (!(pc->sigma0 > 0)) cx.fail(fk + ".sigma0", f->get("sigma0"), "must be > 0");
      if (!(pc->p_rho > 0 && pc->p_rho < 1)) cx.fail(fk + ".p_rho", f->get("p_rho"), "must be in (0, 1)");
      if (!(pc->p_sigma > 0 && pc->p_sigma < 1)) cx.fail(fk + ".p_sigma", f->get("p_sigma"), "must be in (0, 1)");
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
    std::string where = path;
    if (e.source().begin.line > 0) where += ":" + std::to_string(e.source().begin.line);
    throw Error(where + ": " + std::string(e.description()));
  }
  cx.keys(t, "", {"name", "title", "map", "persons_only", "replicates", "sites", "truth", "model"});
  Scenario s;
  s.path = path;
  s.name = cx.str(t, "", "name", std::filesystem::path(path).stem().string());
  if (s.name.empty() || s.name.size() > 11)
    cx.fail("name", t.get("name"),
            "'" + s.name + "' has " + std::to_string(s.name.size()) +
                " characters; a scenario name has 1 to 11 (the model pack's mission name is 'hil-<name>', at most 15)");
  s.title = cx.str(t, "", "title", std::string());
  const std::string map = cx.str(t, "", "map", std::string());
  if (map.empty()) cx.fail("map", t.get("map"), "missing (the map mission file, relative to this file)");
  s.map_mission = std::filesystem::weakly_canonical(std::filesystem::path(path).parent_path() / map).string();
  if (const toml::node* n = t.get("persons_only")) {
    if (!n->is_boolean()) cx.fail("persons_only", n, "expected true or false");
    s.persons_only = *n->value<bool>();
  }
  if (const toml::node* n = t.get("replicates")) {
    if (!n->is_integer()) cx.fail("replicates", n, "expected an integer");
    const std::int64_t r = *n->value<std::int64_t>();
    if (r < 1 || r > 100000) cx.fail("replicates", n, "must be in 1..100000");
    s.replicates = static_cast<int>(r);
  }
  if (const toml::node* sn = t.get("sites")) {
    const toml::array* a = sn->as_array();
    if (a == nullptr) cx.fail("sites", sn, "expected an array of tables ([[sites]])");
    for (size_t k = 0; k < a->size(); ++k) {
      const std::string key = "sites[" + std::to_string(k) + "]";
      const toml::table* st = a->get(k)->as_table();
      if (st == nullptr) cx.fail(key, a->get(k), "expected a table");
      cx.keys(*st, key, {"name", "x_m", "y_m", "width_m"});
      Scenario::Site site{cx.str(*st, key + ".", "name", ""), num_at(*st, cx, key + ".", "x_m", std::nullopt),
                          num_at(*st, cx, key + ".", "y_m", std::nullopt),
                          num_at(*st, cx, key + ".", "width_m", 200.0),
                          static_cast<int>(st->source().begin.line)};
      if (site.name.empty()) cx.fail(key + ".name", st, "missing (the covariate name of the site's bump)");
      if (!(site.width_m > 0)) cx.fail(key + ".width_m", st->get("width_m"), "must be > 0");
      for (const Scenario::Site& o : s.sites)
        if (o.name == site.name) cx.fail(key + ".name", st->get("name"), "duplicate site '" + site.name + "'");
      s.sites.push_back(site);
    }
  }
  const toml::table* tr = cx.table(t, "", "truth");
  if (tr == nullptr) cx.fail("truth", nullptr, "missing table");
  cx.keys(*tr, "truth", {"total_persons", "population", "detection", "injury"});
  if (!tr->get("total_persons")) cx.fail("truth.total_persons", tr, "missing");
  s.total_persons = positive_dist(*tr->get("total_persons"), cx, "truth.total_persons", kMaxTotalPersons,
                                  "the expected number of persons");
  s.population = parse_truth_part(cx.table(*tr, "truth.", "population"), cx, "truth.population", true, true);
  s.detection = parse_truth_part(cx.table(*tr, "truth.", "detection"), cx, "truth.detection", false, false);
  s.injury = parse_truth_part(cx.table(*tr, "truth.", "injury"), cx, "truth.injury", true, true);
  if (!s.population.present) cx.fail("truth.population", tr, "missing");
  if (!s.persons_only && !s.injury.present) cx.fail("truth.injury", tr, "missing (or set persons_only = true)");
  if (s.persons_only && s.injury.present) cx.fail("truth.injury", tr->get("injury"), "given with persons_only = true");
  const toml::table* mo = cx.table(t, "", "model");
  if (mo == nullptr) cx.fail("model", nullptr, "missing table");
  cx.keys(*mo, "model", {"population", "detection", "injury"});
  parse_model_part(cx.table(*mo, "model.", "population"), 1, true, cx, "model.population", &s.m_population,
                   &s.m_pc_population);
  parse_model_part(cx.table(*mo, "model.", "detection"), 2, false, cx, "model.detection", &s.m_detection, nullptr);
  if (s.persons_only && mo->get("injury")) cx.fail("model.injury", mo->get("injury"), "given with persons_only = true");
  s.m_injury_present = !s.persons_only && (*mo)["injury"].is_table();
  parse_model_part(cx.table(*mo, "model.", "injury"), 3, true, cx, "model.injury", &s.m_injury, &s.m_pc_injury);
  return s;
}

ScenarioSetup setup_scenario(const Scenario& sc, const sarrt_host::MissionSpec* map_cache) {
  ScenarioSetup s;
  s.sc = sc;
  s.map = map_cache != nullptr ? *map_cache : sarrt_host::parse_mission_file(sc.map_mission);
  const int N = s.map.nx * s.map.ny;
  const double hx = s.map.width_m / s.map.nx, hy = s.map.height_m / s.map.ny;
  for (const Scenario::Site& site : sc.sites) {
    if (!(site.x_m >= 0 && site.x_m <= s.map.width_m && site.y_m >= 0 && site.y_m <= s.map.height_m)) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "site '%s' at (%g, %g) m is outside the map (0..%g east, 0..%g north of its SW corner)",
                    site.name.c_str(), site.x_m, site.y_m, s.map.width_m, s.map.height_m);
      throw Error(sc.path + ":" + std::to_string(site.line) + ": key 'sites." + site.name + "': " + msg);
    }
    for (const std::string& n : s.map.cov_names)
      if (n == site.name)
        throw Error(sc.path + ":" + std::to_string(site.line) + ": key 'sites." + site.name +
                    "': the map already has a covariate of this name");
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
    throw Error(sc.path + ": the runtime's parts always carry a field (docs/model.md 2): give model.*.field");
  s.pack = sarrt_host::build_pack(m);
  sarrt::PackScratch* scratch = new sarrt::PackScratch;
  sarrt::PackView view{};
  const sarrt::Status st = sarrt::validate_pack(s.pack.data(), s.pack.size, *scratch, &view);
  delete scratch;
  if (st != sarrt::Status::kOk) throw Error(sc.path + ": built pack does not validate");
  s.explore_time.assign(view.explore_time, view.explore_time + N);
  return s;
}

void write_map_json(const std::string& path, const ScenarioSetup& s) {
  const sarrt_host::MissionSpec& m = s.map;
  nlohmann::json j;
  j["scenario"] = s.sc.name;
  j["title"] = s.sc.title;
  j["mission"] = m.name;
  j["mission_file"] = s.sc.map_mission;
  j["nx"] = m.nx, j["ny"] = m.ny;
  j["width_m"] = m.width_m, j["height_m"] = m.height_m;
  j["hx"] = m.width_m / m.nx, j["hy"] = m.height_m / m.ny;
  j["origin_x"] = m.origin_x, j["origin_y"] = m.origin_y;
  j["epsg"] = m.epsg;
  j["map_source"] = m.map_source;
  j["attribution"] = m.map_source == "osm" ? "\u00a9 OpenStreetMap contributors" : "";
  j["sites"] = nlohmann::json::array();
  for (const Scenario::Site& site : s.sc.sites) {
    bool in_model = false;
    for (const std::string& n : s.model.cov_names) in_model = in_model || n == site.name;
    j["sites"].push_back({{"name", site.name}, {"x_m", site.x_m}, {"y_m", site.y_m}, {"width_m", site.width_m},
                          {"in_model", in_model}});
  }
  const char* tn[5] = {"building", "road", "water", "forest", "field"};
  for (int k = 0; k < 5; ++k) j["terrain"][tn[k]] = m.terrain[static_cast<size_t>(k)];
  sarrt_host::write_file_atomic(path, j.dump() + "\n");
}

namespace {

// Q(theta) = tau² a K K, K = kappa² I + L (docs/model.md 3), as an Eigen sparse matrix.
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
                                             Rng& rng) {
  const Eigen::SparseMatrix<double> Q = build_q(nx, ny, hx, hy, rho, sigma);
  // P Q P' = L L'  =>  x = P' L'^-1 z has covariance Q^-1.
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt(Q);
  if (llt.info() != Eigen::Success) throw Error("sample_gmrf: Q not positive definite");
  const int N = nx * ny;
  std::vector<std::vector<double>> out;
  for (int s = 0; s < k; ++s) {
    Eigen::VectorXd z(N);
    for (int c = 0; c < N; ++c) z[c] = standard_normal(rng);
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
  Rng rng(seed);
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
    const double mean = w.area_km2 * w.lambda[u];
    if (!(mean <= kMaxTotalPersons))
      throw Error(s.sc.path + ": a cell's expected persons " + std::to_string(mean) + " exceed the limit");
    const int n = static_cast<int>(poisson(rng, mean));
    for (int k = 0; k < n; ++k) {
      const bool det = uniform01(rng) < w.r[u];
      const bool inj = uniform01(rng) < w.q[u];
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

World replicate_world(const ScenarioSetup& s, int replicate, std::uint64_t world_seed) {
  for (int attempt = 0;; ++attempt) {
    World w = draw_world(s, world_seed_of(s.sc.name, replicate, world_seed, attempt));
    if (w.total_target >= 10 || attempt >= 50) return w;
  }
}

}  // namespace sarrt_hil
