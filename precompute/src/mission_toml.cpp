// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// mission.toml -> MissionSpec. Schema: precompute/README.md.
#include "sarrt_host/text.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/limits.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sarrt/pack.hpp"

#if __has_include("sarrt_host/gis.hpp")
#include "sarrt_host/gis.hpp"
#define SARRT_HOST_HAVE_GIS 1
#endif

namespace sarrt_host {
namespace {

constexpr const char* kTerrainKeys[5] = {"building", "road", "water", "forest", "field"};

// Error context: the mission file and helpers that name "<file>:<line>: key".
struct Ctx {
  std::string file;

  [[noreturn]] void fail(const std::string& key, const toml::node* at, const std::string& msg) const {
    std::string where = file;
    if (at && at->source().begin.line > 0) where += ":" + std::to_string(at->source().begin.line);
    throw Error(where + ": key '" + key + "': " + msg);
  }
  [[noreturn]] void fail(const std::string& msg) const { throw Error(file + ": " + msg); }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  // Unknown keys are errors: a typo must not silently become a default.
  void check_keys(const toml::table& t, const std::string& path, std::initializer_list<const char*> allowed) const {
    for (auto&& [k, v] : t) {
      const std::string_view key = k.str();  // (a structured binding cannot be captured before C++20)
      const bool ok = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(join(path, std::string(k.str())), &v, "unknown key (allowed: " + list + ")");
      }
    }
  }

  const toml::table* table(const toml::table& t, const std::string& path, const char* key, bool required) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(join(path, key), nullptr, "missing table");
      return nullptr;
    }
    if (!n->is_table()) fail(join(path, key), n, "expected a table");
    return n->as_table();
  }

  std::optional<double> num(const toml::table& t, const std::string& path, const char* key, bool required) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(join(path, key), nullptr, "missing (expected a number)");
      return std::nullopt;
    }
    if (!n->is_number()) fail(join(path, key), n, "expected a number");
    const double x = n->is_integer() ? static_cast<double>(*n->value<std::int64_t>()) : *n->value<double>();
    if (!std::isfinite(x)) fail(join(path, key), n, "must be finite");
    return x;
  }

  double positive(const toml::table& t, const std::string& path, const char* key, std::optional<double> dflt) const {
    const auto x = num(t, path, key, !dflt.has_value());
    const double v = x ? *x : *dflt;
    if (!(v > 0.0)) fail(join(path, key), t.get(key), "must be > 0");
    return v;
  }

  std::optional<std::int64_t> integer(const toml::table& t, const std::string& path, const char* key,
                                      bool required) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(join(path, key), nullptr, "missing (expected an integer)");
      return std::nullopt;
    }
    if (!n->is_integer()) fail(join(path, key), n, "expected an integer");
    return *n->value<std::int64_t>();
  }

  std::optional<std::string> str(const toml::table& t, const std::string& path, const char* key, bool required) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(join(path, key), nullptr, "missing (expected a string)");
      return std::nullopt;
    }
    if (!n->is_string()) fail(join(path, key), n, "expected a string");
    return *n->value<std::string>();
  }

  std::optional<bool> boolean(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(join(path, key), n, "expected true or false");
    return *n->value<bool>();
  }

  double probability(const toml::table& t, const std::string& path, const char* key, double dflt) const {
    const auto x = num(t, path, key, false);
    const double v = x ? *x : dflt;
    if (!(v > 0.0 && v < 1.0)) fail(join(path, key), t.get(key), "must be in (0, 1)");
    return v;
  }
};

std::string dir_of(const std::string& path) {
  const auto k = path.find_last_of('/');
  return k == std::string::npos ? std::string() : path.substr(0, k + 1);
}

std::string resolve(const std::string& mission_path, const std::string& rel) {
  if (!rel.empty() && rel[0] == '/') return rel;
  return dir_of(mission_path) + rel;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(line);
  while (std::getline(is, cur, ',')) out.push_back(trim(cur));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double* x) {
  if (s.empty()) return false;
  try {
    size_t used = 0;
    if (!plain_decimal(s, true)) return false;  // no hex, nan, inf
    *x = std::stod(s, &used);
    return used == s.size() && std::isfinite(*x);
  } catch (const std::exception&) {
    return false;
  }
}

void add_covariate(const Ctx& ctx, MissionSpec& spec, const std::string& name, std::vector<double> values,
                   const std::string& source) {
  if (name.empty() || name == "intercept" || name == "i" || name == "j")
    ctx.fail(source + ": invalid covariate name '" + name + "'");
  if (name.size() >= sarrt::kPackNameLen)
    ctx.fail(source + ": covariate name '" + name + "' longer than " + std::to_string(sarrt::kPackNameLen - 1) +
             " characters");
  if (std::find(spec.cov_names.begin(), spec.cov_names.end(), name) != spec.cov_names.end())
    ctx.fail(source + ": covariate '" + name + "' defined twice");
  spec.cov_names.push_back(name);
  spec.cov.push_back(std::move(values));
}

// CSV: header "i,j,<name>,...", one row per cell (each exactly once).
void read_csv(const Ctx& ctx, const std::string& path, MissionSpec& spec) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path))
    ctx.fail("key 'covariates.csv': cannot open '" + path + "'" + (in ? " (a directory)" : ""));
  const InputLimits lim = input_limits();
  const int N = spec.nx * spec.ny;  // <= kMaxCells: checked before the covariates are read
  std::string line;
  int lineno = 0;
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  std::vector<char> seen(static_cast<size_t>(N), 0);
  int rows = 0;
  auto bad = [&](const std::string& msg) { throw Error(path + ":" + std::to_string(lineno) + ": " + msg); };
  while (read_line_bounded(in, line, path, lineno + 1, lim)) {  // streamed: one line of bounded size at a time
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto f = split_csv(t);
    if (names.empty()) {
      if (f.size() < 3 || f[0] != "i" || f[1] != "j") bad("header must be 'i,j,<covariate>,...'");
      names.assign(f.begin() + 2, f.end());
      for (const auto& nm : names)
        if (nm.empty()) bad("empty column name in the header");
      cols.assign(names.size(), std::vector<double>(static_cast<size_t>(N), 0.0));
      continue;
    }
    if (f.size() != names.size() + 2)
      bad(std::to_string(f.size()) + " fields, the header has " + std::to_string(names.size() + 2));
    double di = 0, dj = 0;
    if (!parse_double(f[0], &di) || !parse_double(f[1], &dj) || di != std::floor(di) || dj != std::floor(dj))
      bad("i and j must be integers");
    // Range before the conversion (a double beyond int is undefined behaviour; found by fuzz_covariate_csv).
    if (di < 0 || di >= spec.nx || dj < 0 || dj >= spec.ny)
      bad("cell (" + f[0] + ", " + f[1] + ") outside the " + std::to_string(spec.nx) + " x " +
          std::to_string(spec.ny) + " lattice");
    const int i = static_cast<int>(di), j = static_cast<int>(dj);
    if (i < 0 || i >= spec.nx || j < 0 || j >= spec.ny)
      bad("cell (" + f[0] + ", " + f[1] + ") outside the " + std::to_string(spec.nx) + " x " +
          std::to_string(spec.ny) + " lattice");
    const int c = j * spec.nx + i;
    if (seen[static_cast<size_t>(c)]) bad("cell (" + f[0] + ", " + f[1] + ") given twice");
    seen[static_cast<size_t>(c)] = 1;
    ++rows;
    for (size_t k = 0; k < names.size(); ++k)
      if (!parse_double(f[k + 2], &cols[k][static_cast<size_t>(c)]))
        bad("column '" + names[k] + "': '" + f[k + 2] + "' is not a finite number");
  }
  if (names.empty()) throw Error(path + ": empty CSV (no header)");
  if (rows != N)
    throw Error(path + ": " + std::to_string(rows) + " cell rows, expected nx*ny = " + std::to_string(N) +
                " (one per cell)");
  for (size_t k = 0; k < names.size(); ++k) add_covariate(ctx, spec, names[k], std::move(cols[k]), path);
}

void read_region(const Ctx& ctx, const toml::table& root, bool have_map, MissionSpec& spec) {
  const toml::table* r = ctx.table(root, "", "region", !have_map);
  if (!r) return;
  ctx.check_keys(*r, "region", {"nx", "ny", "width_m", "height_m", "origin_x", "origin_y", "epsg", "start", "speed_mps"});
  // With a [map], the lattice may come from the map (gis.hpp fills zeros).
  const auto nx = ctx.integer(*r, "region", "nx", !have_map), ny = ctx.integer(*r, "region", "ny", !have_map);
  if (nx && (*nx < 1 || *nx > 65535)) ctx.fail("region.nx", r->get("nx"), "must be in [1, 65535]");
  if (ny && (*ny < 1 || *ny > 65535)) ctx.fail("region.ny", r->get("ny"), "must be in [1, 65535]");
  spec.nx = nx ? static_cast<int>(*nx) : 0;
  spec.ny = ny ? static_cast<int>(*ny) : 0;
  if (have_map) {
    if (r->get("width_m")) spec.width_m = ctx.positive(*r, "region", "width_m", std::nullopt);
    if (r->get("height_m")) spec.height_m = ctx.positive(*r, "region", "height_m", std::nullopt);
  } else {
    spec.width_m = ctx.positive(*r, "region", "width_m", std::nullopt);
    spec.height_m = ctx.positive(*r, "region", "height_m", std::nullopt);
  }
  spec.origin_x = ctx.num(*r, "region", "origin_x", false).value_or(0.0);
  spec.origin_y = ctx.num(*r, "region", "origin_y", false).value_or(0.0);
  const auto epsg = ctx.integer(*r, "region", "epsg", false).value_or(0);
  if (epsg < 0) ctx.fail("region.epsg", r->get("epsg"), "must be >= 0");
  spec.epsg = static_cast<int>(epsg);
  spec.speed_mps = ctx.positive(*r, "region", "speed_mps", 10.0);
}

// Start cell [i, j], checked once the lattice is known.
void read_start(const Ctx& ctx, const toml::table& root, MissionSpec& spec) {
  const toml::table* r = root.get_as<toml::table>("region");
  const toml::node* n = r ? r->get("start") : nullptr;
  spec.start_cell = 0;
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
    ctx.fail("region.start", n, "expected [i, j] (two integers)");
  const auto i = *(*a)[0].value<std::int64_t>(), j = *(*a)[1].value<std::int64_t>();
  if (i < 0 || i >= spec.nx || j < 0 || j >= spec.ny)
    ctx.fail("region.start", n, "cell outside the " + std::to_string(spec.nx) + " x " + std::to_string(spec.ny) + " lattice");
  spec.start_cell = static_cast<int>(j * spec.nx + i);
}

void read_covariates(const Ctx& ctx, const toml::table& root, MissionSpec& spec) {
  const toml::table* c = ctx.table(root, "", "covariates", false);
  if (!c) return;
  ctx.check_keys(*c, "covariates", {"csv", "bump"});
  if (const auto csv = ctx.str(*c, "covariates", "csv", false)) read_csv(ctx, resolve(ctx.file, *csv), spec);
  const toml::node* b = c->get("bump");
  if (!b) return;
  const toml::array* arr = b->as_array();
  if (!arr) ctx.fail("covariates.bump", b, "expected an array of tables ([[covariates.bump]])");
  const double hx = spec.width_m / spec.nx, hy = spec.height_m / spec.ny;
  for (size_t k = 0; k < arr->size(); ++k) {
    const std::string path = "covariates.bump[" + std::to_string(k) + "]";
    const toml::table* t = (*arr)[k].as_table();
    if (!t) ctx.fail(path, &(*arr)[k], "expected a table");
    ctx.check_keys(*t, path, {"name", "x_m", "y_m", "width_m"});
    const std::string name = *ctx.str(*t, path, "name", true);
    const double x0 = *ctx.num(*t, path, "x_m", true), y0 = *ctx.num(*t, path, "y_m", true);
    const double w = ctx.positive(*t, path, "width_m", std::nullopt);
    std::vector<double> v(static_cast<size_t>(spec.nx * spec.ny));
    for (int j = 0; j < spec.ny; ++j)
      for (int i = 0; i < spec.nx; ++i) {
        const double dx = (i + 0.5) * hx - x0, dy = (j + 0.5) * hy - y0;
        v[static_cast<size_t>(j * spec.nx + i)] = std::exp(-(dx * dx + dy * dy) / (2.0 * w * w));
      }
    add_covariate(ctx, spec, name, std::move(v), "key '" + path + ".name'");
  }
}

int find_cov(const MissionSpec& spec, const std::string& name) {
  const auto it = std::find(spec.cov_names.begin(), spec.cov_names.end(), name);
  return it == spec.cov_names.end() ? -1 : static_cast<int>(it - spec.cov_names.begin());
}

void read_terrain(const Ctx& ctx, const toml::table& root, MissionSpec& spec) {
  const toml::table* t = ctx.table(root, "", "terrain", false);
  if (t) ctx.check_keys(*t, "terrain", {"building", "road", "water", "forest", "field", "explore_minutes"});
  const bool from_map = !spec.terrain[0].empty();
  bool explicit_cols = false;
  for (const char* k : kTerrainKeys)
    if (t && t->get(k)) explicit_cols = true;
  if (explicit_cols || !from_map) {
    const size_t N = static_cast<size_t>(spec.nx * spec.ny);
    std::array<std::vector<double>, 5> terr;
    bool any = false;
    for (int k = 0; k < 5; ++k) {
      std::string col = kTerrainKeys[k];
      const bool given = t && t->get(kTerrainKeys[k]);
      if (given) col = *ctx.str(*t, "terrain", kTerrainKeys[k], true);
      const int idx = find_cov(spec, col);
      if (idx < 0 && given)
        ctx.fail(std::string("terrain.") + kTerrainKeys[k], t->get(kTerrainKeys[k]), "unknown covariate '" + col + "'");
      terr[static_cast<size_t>(k)] = idx >= 0 ? spec.cov[static_cast<size_t>(idx)] : std::vector<double>(N, 0.0);
      if (idx >= 0) {
        any = true;
        for (double x : terr[static_cast<size_t>(k)])
          if (x < 0.0 || x > 1.0 + 1e-9)
            ctx.fail(std::string("terrain.") + kTerrainKeys[k], t ? t->get(kTerrainKeys[k]) : nullptr,
                     "covariate '" + col + "' is not a fraction in [0, 1]");
      }
    }
    // No terrain column at all: every cell is open field (docs/model.md 6).
    if (any) spec.terrain = std::move(terr);
  }
  const toml::table* e = t ? ctx.table(*t, "terrain", "explore_minutes", false) : nullptr;
  if (e) {
    ctx.check_keys(*e, "terrain.explore_minutes", {"building", "road", "water", "forest", "field"});
    for (int k = 0; k < 5; ++k)
      spec.explore_min[static_cast<size_t>(k)] =
          ctx.positive(*e, "terrain.explore_minutes", kTerrainKeys[k], spec.explore_min[static_cast<size_t>(k)]);
  }
}

// A coefficient: "name" or { name = "...", mean = m, sd = s }.
FixedSpec read_coef(const Ctx& ctx, const toml::node& n, const std::string& path, const MissionSpec& spec, int role) {
  FixedSpec f;
  f.role = role;
  if (n.is_string()) {
    f.name = *n.value<std::string>();
  } else if (const toml::table* t = n.as_table()) {
    ctx.check_keys(*t, path, {"name", "mean", "sd"});
    f.name = *ctx.str(*t, path, "name", true);
    f.prior.mean = ctx.num(*t, path, "mean", false).value_or(0.0);
    f.prior.sd = ctx.positive(*t, path, "sd", 10.0);
    f.prior_mean_given = t->get("mean") != nullptr;
    f.prior_sd_given = t->get("sd") != nullptr;
  } else {
    ctx.fail(path, &n, "expected a covariate name or { name = ..., mean = ..., sd = ... }");
  }
  if (find_cov(spec, f.name) < 0) {
    std::string known;
    for (const auto& c : spec.cov_names) known += (known.empty() ? "" : ", ") + c;
    ctx.fail(path, &n, "unknown covariate '" + f.name + "' (known: " + (known.empty() ? "none" : known) + ")");
  }
  return f;
}

void read_coefs(const Ctx& ctx, const toml::table& t, const std::string& path, const MissionSpec& spec, int role,
                std::vector<FixedSpec>& out) {
  const toml::node* n = t.get("covariates");
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a) ctx.fail(Ctx::join(path, "covariates"), n, "expected an array");
  for (size_t k = 0; k < a->size(); ++k) {
    const std::string p = Ctx::join(path, "covariates") + "[" + std::to_string(k) + "]";
    FixedSpec f = read_coef(ctx, (*a)[k], p, spec, role);
    for (const FixedSpec& g : out)
      if (!g.intercept && g.name == f.name) {
        const bool cross = (g.role == static_cast<int>(sarrt::FixedRole::kDetection)) !=
                           (role == static_cast<int>(sarrt::FixedRole::kDetection));
        ctx.fail(p, &(*a)[k],
                 cross ? "covariate '" + f.name + "' is in both population and detection (not identifiable, docs/model.md 2)"
                       : "covariate '" + f.name + "' listed twice");
      }
    out.push_back(std::move(f));
  }
}

// intercept = true | false | { mean = m, sd = s }; default true, N(0, 10^2).
void read_intercept(const Ctx& ctx, const toml::table& t, const std::string& path, std::vector<FixedSpec>& out) {
  const toml::node* n = t.get("intercept");
  FixedSpec f;
  f.name = "intercept";
  f.intercept = true;
  f.role = static_cast<int>(sarrt::FixedRole::kIntercept);
  if (n) {
    if (n->is_boolean()) {
      if (!*n->value<bool>()) return;
    } else if (const toml::table* it = n->as_table()) {
      const std::string p = Ctx::join(path, "intercept");
      ctx.check_keys(*it, p, {"mean", "sd"});
      f.prior.mean = ctx.num(*it, p, "mean", false).value_or(0.0);
      f.prior.sd = ctx.positive(*it, p, "sd", 10.0);
      f.prior_mean_given = it->get("mean") != nullptr;
      f.prior_sd_given = it->get("sd") != nullptr;
    } else {
      ctx.fail(Ctx::join(path, "intercept"), n, "expected true, false or { mean = ..., sd = ... }");
    }
  }
  out.push_back(f);
}

// [<part>.field]: PC prior (docs/model.md 3) and initial theta.
void read_field(const Ctx& ctx, const toml::table& t, const std::string& path, const MissionSpec& spec, PartSpec& ps) {
  const double hx = spec.width_m / spec.nx, hy = spec.height_m / spec.ny;
  ps.pc.rho0 = 3.0 * std::max(hx, hy);
  const toml::table* f = ctx.table(t, path, "field", false);
  if (!f) return;
  const std::string p = path + ".field";
  ctx.check_keys(*f, p, {"pc_prior", "rho0_m", "p_rho", "sigma0", "p_sigma", "rho_init_m", "sigma_init"});
  ps.pc.enabled = ctx.boolean(*f, p, "pc_prior").value_or(true);
  ps.pc.rho0 = ctx.positive(*f, p, "rho0_m", ps.pc.rho0);
  ps.pc.p_rho = ctx.probability(*f, p, "p_rho", 0.05);
  ps.pc.sigma0 = ctx.positive(*f, p, "sigma0", 2.0);
  ps.pc.p_sigma = ctx.probability(*f, p, "p_sigma", 0.05);
  if (f->get("rho_init_m")) ps.log_rho_init = std::log(ctx.positive(*f, p, "rho_init_m", std::nullopt));
  if (f->get("sigma_init")) ps.log_sigma_init = std::log(ctx.positive(*f, p, "sigma_init", std::nullopt));
}

void read_model(const Ctx& ctx, const toml::table& root, MissionSpec& spec) {
  const toml::table* pop = ctx.table(root, "", "population", true);
  ctx.check_keys(*pop, "population", {"intercept", "covariates", "field"});
  spec.population = PartSpec{};
  read_intercept(ctx, *pop, "population", spec.population.fixed);
  read_coefs(ctx, *pop, "population", spec, static_cast<int>(sarrt::FixedRole::kPopulation), spec.population.fixed);
  read_field(ctx, *pop, "population", spec, spec.population);
  if (const toml::table* det = ctx.table(root, "", "detection", false)) {
    ctx.check_keys(*det, "detection", {"covariates"});
    read_coefs(ctx, *det, "detection", spec, static_cast<int>(sarrt::FixedRole::kDetection), spec.population.fixed);
  }
  spec.injury = PartSpec{};
  const toml::table* inj = ctx.table(root, "", "injury", false);
  spec.injury.present = inj != nullptr && ctx.boolean(*inj, "injury", "enabled").value_or(true);
  if (!inj) return;
  ctx.check_keys(*inj, "injury", {"enabled", "intercept", "covariates", "field"});
  read_intercept(ctx, *inj, "injury", spec.injury.fixed);
  read_coefs(ctx, *inj, "injury", spec, static_cast<int>(sarrt::FixedRole::kInjury), spec.injury.fixed);
  read_field(ctx, *inj, "injury", spec, spec.injury);
  if (!spec.injury.present) spec.injury.fixed.clear();
}

// [checks]: prior predictive checks (sarrt_host/prior_check.hpp).
void read_range(const Ctx& ctx, const toml::table& c, const char* key, double& lo, double& hi) {
  const toml::node* n = c.get(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
    ctx.fail(Ctx::join("checks", key), n, "expected [min, max] (two numbers)");
  const auto v = [](const toml::node& x) {
    return x.is_integer() ? static_cast<double>(*x.value<std::int64_t>()) : *x.value<double>();
  };
  lo = v((*a)[0]);
  hi = v((*a)[1]);
  if (!(lo >= 0.0) || !(hi > lo) || !std::isfinite(hi)) ctx.fail(Ctx::join("checks", key), n, "need 0 <= min < max");
}

void read_checks(const Ctx& ctx, const toml::table& root, MissionSpec& spec) {
  const toml::table* c = ctx.table(root, "", "checks", false);
  if (!c) return;
  ctx.check_keys(*c, "checks", {"enabled", "samples", "seed", "persons", "targets", "max_cell_share",
                                   "max_belief_ratio"});
  PriorChecks& k = spec.checks;
  k.enabled = ctx.boolean(*c, "checks", "enabled").value_or(true);
  const double samples = ctx.positive(*c, "checks", "samples", 1000.0);
  if (samples != std::floor(samples) || samples < 10 || samples > 1e6)
    ctx.fail("checks.samples", c->get("samples"), "must be an integer in [10, 1e6]");
  k.samples = static_cast<int>(samples);
  const double seed = ctx.num(*c, "checks", "seed", false).value_or(1.0);
  if (seed != std::floor(seed) || seed < 0 || seed > 9.0e15) ctx.fail("checks.seed", c->get("seed"), "must be an integer >= 0");
  k.seed = static_cast<std::uint64_t>(seed);
  read_range(ctx, *c, "persons", k.persons_min, k.persons_max);
  read_range(ctx, *c, "targets", k.targets_min, k.targets_max);
  k.max_share = ctx.positive(*c, "checks", "max_cell_share", k.max_share);
  if (k.max_share > 1.0) ctx.fail("checks.max_cell_share", c->get("max_cell_share"), "must be in (0, 1]");
  k.max_belief_ratio = ctx.positive(*c, "checks", "max_belief_ratio", k.max_belief_ratio);
  if (k.max_belief_ratio < 1.0) ctx.fail("checks.max_belief_ratio", c->get("max_belief_ratio"), "must be >= 1");
}

MissionSpec parse_table(const toml::table& root, const std::string& path) {
  const Ctx ctx{path};
  ctx.check_keys(root, "", {"name", "ordering", "region", "map", "covariates", "terrain", "population", "detection", "injury",
                            "checks"});
  MissionSpec spec;
  spec.name = ctx.str(root, "", "name", false).value_or("mission");
  if (spec.name.empty() || spec.name.size() > 15) ctx.fail("name", root.get("name"),
             "'" + printable(spec.name) + "' has " + std::to_string(spec.name.size()) +
                 " characters; a mission name has 1 to 15 (the pack's MissionInfo.name, docs/pack-format.md)");
  spec.ordering = ctx.str(root, "", "ordering", false).value_or("best");
  if (spec.ordering != "amd" && spec.ordering != "metis" && spec.ordering != "best")
    ctx.fail("ordering", root.get("ordering"), "must be \"amd\", \"metis\" or \"best\"");
  const toml::table* map = ctx.table(root, "", "map", false);
  read_region(ctx, root, map != nullptr, spec);
  if (map) {
#ifdef SARRT_HOST_HAVE_GIS
    load_map_covariates(*map, path, spec);
#else
    ctx.fail("map", map, "[map] not supported in this build");
#endif
  }
  if (spec.nx < 1 || spec.ny < 1) ctx.fail("region.nx", nullptr, "lattice size not given (region.nx, region.ny)");
  if (!(spec.width_m > 0.0) || !(spec.height_m > 0.0))
    ctx.fail("region.width_m", nullptr, "region size not given (region.width_m, region.height_m)");
  const long N = static_cast<long>(spec.nx) * spec.ny;
  if (N > sarrt::kMaxCells)
    ctx.fail("region.nx", nullptr, std::to_string(spec.nx) + " x " + std::to_string(spec.ny) + " = " +
                                     std::to_string(N) + " cells exceed kMaxCells = " + std::to_string(sarrt::kMaxCells));
  read_start(ctx, root, spec);
  read_covariates(ctx, root, spec);
  read_terrain(ctx, root, spec);
  read_model(ctx, root, spec);
  read_checks(ctx, root, spec);
  return spec;
}

}  // namespace

MissionSpec parse_mission_string(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                std::string(e.description()));
  }
  return parse_table(root, path);
}

MissionSpec parse_mission_file(const std::string& path) {
  // Bounded before toml++ sees it (the whole text is parsed at once).
  return parse_mission_string(read_file_bounded(path, "mission file", input_limits()), path);
}

}  // namespace sarrt_host
