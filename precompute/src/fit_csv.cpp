// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fit_csv.cpp: cells.csv -> pack -> sarrt::laplace_fit -> JSON (see fit_csv.hpp).
#include "sarrt_host/fit_csv.hpp"
#include "sarrt_host/text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <unordered_map>

#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/marginals.hpp"
#include "sarrt/pack.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_host {
namespace {

// validate_pack (rt/src/pack.cpp) refuses covariates, prior means and prior
// SDs beyond +-1e3; say so here, naming the value, instead of "corrupt pack".
constexpr double kPackMaxAbs = 1.0e3;

// ---------------------------------------------------------------- CSV

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

// Splits one line on commas; a field may be double-quoted ("" inside is a
// quote). Returns false on an unterminated quote.
bool split_line(const std::string& line, std::vector<std::string>* out) {
  out->clear();
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char ch = line[k];
    if (quoted) {
      if (ch == '"') {
        if (k + 1 < line.size() && line[k + 1] == '"') {
          cur += '"';
          ++k;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (ch == ',') {
      out->push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else if (!(was_quoted && (ch == ' ' || ch == '\t' || ch == '\r'))) {
      cur += ch;
    }
  }
  if (quoted) return false;
  out->push_back(was_quoted ? cur : trim(cur));
  return true;
}

bool is_empty_field(const std::string& f) { return f.empty() || f == "NA"; }

struct Row {
  const std::string& source;
  int line;
  const std::vector<std::string>& f;
  const std::vector<std::string>& names;

  [[noreturn]] void fail(int col, const std::string& what) const {
    std::string msg = source + ":" + std::to_string(line) + ": ";
    if (col >= 0) msg += "column '" + names[static_cast<std::size_t>(col)] + "': ";
    throw Error(msg + what);
  }
  bool empty(int col) const { return is_empty_field(f[static_cast<std::size_t>(col)]); }
  double number(int col) const {
    const std::string& s = f[static_cast<std::size_t>(col)];
    if (is_empty_field(s)) fail(col, "empty value");
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') fail(col, "'" + printable(s) + "' is not a number");
    if (!std::isfinite(v)) fail(col, "'" + s + "' is not finite");
    if (!plain_decimal(s, true)) fail(col, "'" + s + "' is not a number in plain decimal (no hex)");
    return v;
  }
  double integer(int col) const {
    const double v = number(col);
    if (std::floor(v) != v) fail(col, "'" + f[static_cast<std::size_t>(col)] + "' is not an integer");
    return v;
  }
};

}  // namespace

int FitTable::n_visited() const {
  int k = 0;
  for (auto v : visited) k += v;
  return k;
}

FitTable parse_fit_csv(const std::string& text, const std::string& source, const FitCsvNeeds& needs) {
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  std::vector<std::string> names, f;
  int header_line = 0;
  const InputLimits lim = input_limits();
  while (read_line_bounded(in, raw, source, line + 1, lim)) {
    ++line;
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    if (!split_line(t, &names)) throw Error(source + ":" + std::to_string(line) + ": unterminated quote");
    header_line = line;
    break;
  }
  if (header_line == 0) throw Error(source + ": empty CSV (no header line)");
  std::unordered_map<std::string, int> col;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k].empty())
      throw Error(source + ":" + std::to_string(header_line) + ": header field " + std::to_string(k + 1) +
                  " is empty");
    if (!col.emplace(names[k], static_cast<int>(k)).second)
      throw Error(source + ":" + std::to_string(header_line) + ": duplicate column '" + names[k] + "'");
  }
  auto need_col = [&](const std::string& nm) {
    auto it = col.find(nm);
    if (it == col.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      known = printable(known, 200);  // a binary file's "header" must not reach the terminal raw
      throw Error(source + ":" + std::to_string(header_line) + ": missing column '" + nm + "' (header has: " +
                  known + ")");
    }
    return it->second;
  };
  const int ci = need_col("i"), cj = need_col("j"), cv = need_col("visited"), cn = need_col("n"),
            cm = need_col("m"), ce = need_col("E");
  std::vector<int> ccov;
  for (const auto& nm : needs.covariates) {
    if (nm == "i" || nm == "j" || nm == "visited" || nm == "n" || nm == "m" || nm == "E")
      throw Error("covariate '" + nm + "': a reserved column cannot be a covariate");
    ccov.push_back(need_col(nm));
  }

  struct Parsed {
    long i, j;
    int line;
    bool visited, has_m;
    double n, m, E;
    std::vector<double> cov;
  };
  std::vector<Parsed> rows;
  std::unordered_map<long long, int> seen;  // cell key -> line
  long max_i = -1, max_j = -1;
  while (read_line_bounded(in, raw, source, line + 1, lim)) {
    ++line;
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    if (!split_line(t, &f)) throw Error(source + ":" + std::to_string(line) + ": unterminated quote");
    const Row r{source, line, f, names};
    if (f.size() != names.size())
      r.fail(-1, std::to_string(f.size()) + " fields, the header has " + std::to_string(names.size()));
    Parsed p{};
    p.line = line;
    const double di = r.integer(ci), dj = r.integer(cj);
    if (di < 0 || di > 65535) r.fail(ci, "must be in [0, 65535]");
    if (dj < 0 || dj > 65535) r.fail(cj, "must be in [0, 65535]");
    p.i = static_cast<long>(di);
    p.j = static_cast<long>(dj);
    const double vis = r.integer(cv);
    if (vis != 0 && vis != 1) r.fail(cv, "must be 0 or 1");
    p.visited = vis == 1;
    if (p.visited) {
      if (r.empty(cn)) r.fail(cn, "empty in a visited cell (visited = 1 needs n)");
      p.n = r.integer(cn);
      if (p.n < 0) r.fail(cn, "n < 0");
      if (p.n > sarrt::kMaxCount) r.fail(cn, "n > 1e6");
      p.has_m = !r.empty(cm);
      if (p.has_m) {
        p.m = r.integer(cm);
        if (p.m < 0) r.fail(cm, "m < 0");
        if (p.m > p.n) r.fail(cm, "m > n (m = " + f[static_cast<std::size_t>(cm)] + ", n = " +
                                      f[static_cast<std::size_t>(cn)] + ")");
      } else if (needs.need_m) {
        r.fail(cm, "empty in a visited cell (the injury part needs m)");
      }
      if (!r.empty(ce) || needs.need_E) {
        if (r.empty(ce)) r.fail(ce, "empty in a visited cell (the population part needs E)");
        p.E = r.number(ce);
        if (p.E < 0) r.fail(ce, "E < 0");
        if (p.E == 0 && p.n > 0 && needs.need_E) r.fail(ce, "E = 0 with n > 0 (impossible under Poisson)");
      }
    } else {
      if (!r.empty(cn)) r.fail(cn, "n given for an unvisited cell (visited = 0)");
      if (!r.empty(cm)) r.fail(cm, "m given for an unvisited cell (visited = 0)");
    }
    for (int c : ccov) p.cov.push_back(r.number(c));
    const long long key = (static_cast<long long>(p.j) << 20) | p.i;
    const auto ins = seen.emplace(key, line);
    if (!ins.second)
      r.fail(-1, "duplicate cell (i = " + std::to_string(p.i) + ", j = " + std::to_string(p.j) +
                     "), first on line " + std::to_string(ins.first->second));
    max_i = std::max(max_i, p.i);
    max_j = std::max(max_j, p.j);
    // The lattice (max i + 1 x max j + 1) against the capacity as the rows come, not after.
    if (static_cast<long long>(max_i + 1) * (max_j + 1) > sarrt::kMaxCells)
      check_lattice_capacity(max_i + 1, max_j + 1, source + ":" + std::to_string(line));
    rows.push_back(std::move(p));
  }
  if (rows.empty()) throw Error(source + ": no data rows after the header");
  const long nx = max_i + 1, ny = max_j + 1;
  if (static_cast<long long>(nx) * ny != static_cast<long long>(rows.size())) {
    // Fewer rows than cells (duplicates are refused above): name the first missing one.
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i)
        if (seen.find((static_cast<long long>(j) << 20) | i) == seen.end())
          throw Error(source + ": missing cell (i = " + std::to_string(i) + ", j = " + std::to_string(j) +
                      "): the lattice is " + std::to_string(nx) + " x " + std::to_string(ny) +
                      " (max i + 1 x max j + 1) but there are " + std::to_string(rows.size()) + " rows");
  }
  FitTable t;
  t.source = source;
  t.nx = static_cast<int>(nx);
  t.ny = static_cast<int>(ny);
  const std::size_t N = static_cast<std::size_t>(nx * ny);
  t.cov_names = needs.covariates;
  t.cov.assign(ccov.size(), std::vector<double>(N, 0.0));
  t.visited.assign(N, 0);
  t.has_m.assign(N, 0);
  t.n.assign(N, 0.0);
  t.m.assign(N, 0.0);
  t.E.assign(N, 0.0);
  t.line.assign(N, 0);
  for (const auto& p : rows) {
    const std::size_t c = static_cast<std::size_t>(p.i + nx * p.j);
    t.visited[c] = p.visited ? 1 : 0;
    t.has_m[c] = p.has_m ? 1 : 0;
    t.n[c] = p.n;
    t.m[c] = p.m;
    t.E[c] = p.E;
    t.line[c] = p.line;
    for (std::size_t k = 0; k < ccov.size(); ++k) t.cov[k][c] = p.cov[k];
  }
  return t;
}

FitTable read_fit_csv(const std::string& path, const FitCsvNeeds& needs) {
  const std::string text = read_file_bounded(path, "CSV file", input_limits());
  // A text CSV has no control bytes other than tab, CR and LF.
  int line = 1;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const unsigned char ch = static_cast<unsigned char>(text[k]);
    if (ch == '\n') ++line;
    if ((ch < 0x20 && ch != '\t' && ch != '\r' && ch != '\n') || ch == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "0x%02X", ch);
      throw Error(path + ":" + std::to_string(line) + ": not a text CSV (control byte " + b + " at offset " +
                  std::to_string(k) + ")");
    }
  }
  return parse_fit_csv(text, path, needs);
}

// ---------------------------------------------------------------- options

namespace {
bool fits_population(const FitOptions& o) { return o.part != FitPart::kInjury; }
bool fits_injury(const FitOptions& o) { return o.part != FitPart::kPopulation; }
}  // namespace

FitCsvNeeds fit_needs(const FitOptions& opt) {
  FitCsvNeeds n;
  auto add = [&](const std::vector<std::string>& v) {
    for (const auto& s : v)
      if (std::find(n.covariates.begin(), n.covariates.end(), s) == n.covariates.end()) n.covariates.push_back(s);
  };
  if (fits_population(opt)) {
    add(opt.population);
    add(opt.detection);
  }
  if (fits_injury(opt)) add(opt.injury);
  n.need_m = fits_injury(opt);
  n.need_E = fits_population(opt);
  return n;
}

std::pair<std::string, CoefPrior> parse_prior_option(const std::string& s) {
  const auto eq = s.find('=');
  const auto comma = s.find(',', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || eq == 0 || comma == std::string::npos)
    throw Error("--prior '" + s + "': expected NAME=MEAN,SD (e.g. building=2,1 or injury.intercept=-2,3)");
  auto num = [&](const std::string& v, const char* what) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x))
      throw Error("--prior '" + s + "': " + what + " '" + v + "' is not a finite number");
    return x;
  };
  CoefPrior p;
  p.mean = num(trim(s.substr(eq + 1, comma - eq - 1)), "mean");
  p.sd = num(trim(s.substr(comma + 1)), "sd");
  if (!(p.sd > 0)) throw Error("--prior '" + s + "': sd must be > 0");
  if (p.sd > kPackMaxAbs || std::fabs(p.mean) > kPackMaxAbs)
    throw Error("--prior '" + s + "': mean and sd must be within +-1e3 (the mission pack's limit)");
  return {trim(s.substr(0, eq)), p};
}

MissionSpec fit_mission_spec(const FitTable& t, const FitOptions& opt) {
  if (!(opt.hx > 0) || !(opt.hy > 0) || !std::isfinite(opt.hx) || !std::isfinite(opt.hy))
    throw Error("--hx and --hy must be finite and > 0");
  for (std::size_t k = 0; k < t.cov.size(); ++k)
    for (std::size_t c = 0; c < t.cov[k].size(); ++c)
      if (!(std::fabs(t.cov[k][c]) <= kPackMaxAbs))
        throw Error(t.source + ":" + std::to_string(t.line[c]) + ": column '" + t.cov_names[k] + "': " +
                    std::to_string(t.cov[k][c]) +
                    " is outside [-1e3, 1e3], the mission pack's limit for covariates: rescale or standardize it");
  for (const auto& kv : opt.priors)
    if (!(kv.second.sd > 0) || kv.second.sd > kPackMaxAbs || !(std::fabs(kv.second.mean) <= kPackMaxAbs))
      throw Error("--prior '" + kv.first + "': need 0 < sd <= 1e3 and |mean| <= 1e3 (the mission pack's limit)");
  MissionSpec s;
  s.name = "sar-fit";
  s.nx = t.nx;
  s.ny = t.ny;
  s.width_m = opt.hx * t.nx;
  s.height_m = opt.hy * t.ny;
  s.ordering = opt.ordering;
  s.cov_names = t.cov_names;
  s.cov = t.cov;
  const std::size_t N = static_cast<std::size_t>(t.nx) * static_cast<std::size_t>(t.ny);
  for (auto& tr : s.terrain) tr.assign(N, 0.0);
  s.terrain[4].assign(N, 1.0);  // explore times are irrelevant to a fit

  std::set<std::string> used_priors;
  auto prior_of = [&](const std::string& part, const std::string& name) {
    CoefPrior p;  // N(0, 10²)
    for (const std::string& key : {name, part + "." + name}) {  // qualified wins
      auto it = opt.priors.find(key);
      if (it != opt.priors.end()) {
        p = it->second;
        used_priors.insert(key);
      }
    }
    return p;
  };
  auto fixed = [&](const std::string& part, const std::string& name, sarrt::FixedRole role) {
    FixedSpec f;
    f.name = name;
    f.intercept = role == sarrt::FixedRole::kIntercept;
    f.role = static_cast<int>(role);
    f.prior = prior_of(part, name);
    return f;
  };
  const double rho0 = opt.rho0 > 0 ? opt.rho0 : 3.0 * std::max(opt.hx, opt.hy);
  auto field = [&](PartSpec& ps) {
    ps.pc.enabled = opt.pc_prior;
    ps.pc.rho0 = rho0;
    ps.pc.p_rho = opt.p_rho;
    ps.pc.sigma0 = opt.sigma0;
    ps.pc.p_sigma = opt.p_sigma;
    if (!(opt.sigma_init > 0) || !(opt.rho_init >= 0)) throw Error("--rho-init / --sigma-init must be > 0");
    ps.log_rho_init = std::log(opt.rho_init > 0 ? opt.rho_init : 2.0 * rho0);
    ps.log_sigma_init = std::log(opt.sigma_init);
    if (ps.log_rho_init == 0.0) ps.log_rho_init = 1e-300;  // 0 means "default" to build_pack
  };
  using R = sarrt::FixedRole;
  // Part 0 must exist in a pack; when only the injury part is fitted it is a
  // placeholder (intercept only) whose covariates the CSV need not have.
  s.population.fixed.push_back(fixed("population", "intercept", R::kIntercept));
  if (fits_population(opt)) {
    for (const auto& c : opt.population) s.population.fixed.push_back(fixed("population", c, R::kPopulation));
    for (const auto& c : opt.detection) s.population.fixed.push_back(fixed("population", c, R::kDetection));
  }
  field(s.population);
  s.injury.present = fits_injury(opt);
  if (s.injury.present) {
    s.injury.fixed.push_back(fixed("injury", "intercept", R::kIntercept));
    for (const auto& c : opt.injury) s.injury.fixed.push_back(fixed("injury", c, R::kInjury));
    field(s.injury);
  }
  for (const auto& kv : opt.priors) {
    if (used_priors.count(kv.first)) continue;
    // A prior of a part not fitted in this run is fine if it names one of its coefficients.
    const auto dot = kv.first.find('.');
    const std::string part = dot == std::string::npos ? "" : kv.first.substr(0, dot);
    const std::string nm = dot == std::string::npos ? kv.first : kv.first.substr(dot + 1);
    auto in = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), nm) != v.end(); };
    const bool pop = nm == "intercept" || in(opt.population) || in(opt.detection);
    const bool inj = nm == "intercept" || in(opt.injury);
    const bool known = part.empty() ? (pop || inj) : part == "population" ? pop : part == "injury" ? inj : false;
    if (!known)
      throw Error("--prior '" + kv.first + "': no such coefficient (use NAME or population.NAME / injury.NAME, "
                  "NAME a covariate of that part or 'intercept')");
  }
  return s;
}

// ---------------------------------------------------------------- fit

namespace {

const char* role_name(int r) {
  switch (r) {
    case 0: return "intercept";
    case 1: return "population";
    case 2: return "detection";
    default: return "injury";
  }
}

FitPartResult fit_part(const FitTable& t, const MissionSpec& spec, const sarrt::PackView& view,
                       const sarrt::GmrfTable& tab, int part, const FitOptions& opt) {
  const std::string pname = part == 0 ? "population" : "injury";
  auto fail = [&](const std::string& what, sarrt::Status st) {
    throw Error(pname + " part: " + what + ": " + sarrt::status_name(st));
  };
  sarrt::LaplaceModel model{};
  sarrt::Status st = sarrt::laplace_model_init(view, part, tab, &model);
  if (st != sarrt::Status::kOk) fail("laplace_model_init", st);
  auto data = std::make_unique<sarrt::PartDataBuffer>();
  st = sarrt::part_data_clear(data.get(), part, model.n_cells);
  if (st != sarrt::Status::kOk) fail("part_data_clear", st);
  const int N = model.n_cells;
  for (int c = 0; c < N; ++c) {
    if (!t.visited[static_cast<std::size_t>(c)]) continue;
    const double n = t.n[static_cast<std::size_t>(c)];
    // Poisson: y = n with exposure E as given; binomial: y = m out of n trials.
    st = part == 0 ? sarrt::part_data_add(data.get(), c, n, t.E[static_cast<std::size_t>(c)])
                   : sarrt::part_data_add(data.get(), c, t.m[static_cast<std::size_t>(c)], n);
    if (st != sarrt::Status::kOk)
      throw Error(t.source + ":" + std::to_string(t.line[static_cast<std::size_t>(c)]) + ": " + pname +
                  " observation refused by rt: " + sarrt::status_name(st));
  }
  sarrt::LaplaceOptions lo = sarrt::laplace_fit_options(model);
  if (opt.max_eb_steps > 0) lo.max_eb_steps = opt.max_eb_steps;
  if (opt.eb_grad_tol > 0) lo.eb_grad_tol = opt.eb_grad_tol;
  auto scratch = std::make_unique<sarrt::LaplaceScratchBuffer>();
  auto post = std::make_unique<sarrt::PartPosterior>();
  std::vector<double> latent_sd(static_cast<std::size_t>(sarrt::kMaxLatent));
  post->latent_sd = latent_sd.data();  // the field SDs (the device keeps none)
  sarrt::laplace_posterior_clear(model, post.get());
  sarrt::LaplaceReport rep{};
  const auto t0 = std::chrono::steady_clock::now();
  st = sarrt::laplace_fit(model, *data, lo, *scratch, post.get(), &rep);
  const auto t1 = std::chrono::steady_clock::now();
  if (st != sarrt::Status::kOk) fail("laplace_fit failed", st);

  FitPartResult r;
  r.name = pname;
  r.likelihood = part == 0 ? "poisson" : "binomial";
  r.outcome = rep.outcome == sarrt::Outcome::kConverged ? "converged" : "iteration_cap";
  const PartSpec& ps = part == 0 ? spec.population : spec.injury;
  r.pc_prior = ps.pc.enabled;
  r.rho0 = ps.pc.rho0;
  r.p_rho = ps.pc.p_rho;
  r.sigma0 = ps.pc.sigma0;
  r.p_sigma = ps.pc.p_sigma;
  r.theta[0] = post->theta[0];
  r.theta[1] = post->theta[1];
  r.rho = post->rho;
  r.sigma = post->sigma;
  r.kappa = post->kappa;
  r.tau = post->tau;
  r.log_ml = post->log_ml;
  r.log_prior = post->log_prior;
  r.grad[0] = post->grad[0];
  r.grad[1] = post->grad[1];
  for (int k = 0; k < 3; ++k) r.hess[k] = post->hess[k];
  for (std::size_t k = 0; k < ps.fixed.size(); ++k) {
    const FixedSpec& f = ps.fixed[k];
    FitFixed ff;
    ff.name = f.name;
    ff.role = role_name(f.role);
    ff.prior = f.prior;
    if (!f.intercept)
      ff.cov = static_cast<int>(std::find(t.cov_names.begin(), t.cov_names.end(), f.name) - t.cov_names.begin());
    ff.mode = post->z[static_cast<std::size_t>(N) + k];
    ff.sd = post->sd_fixed[k];
    r.fixed.push_back(ff);
  }
  r.field_mode.assign(post->z, post->z + N);
  r.field_sd.assign(post->latent_sd, post->latent_sd + N);
  r.eta_mean.assign(post->eta_mean, post->eta_mean + N);
  r.eta_sd.resize(static_cast<std::size_t>(N));
  for (int c = 0; c < N; ++c) r.eta_sd[static_cast<std::size_t>(c)] = std::sqrt(post->eta_var[c]);
  if (opt.simplified_laplace || opt.int_ccd) {
    // Beside the plain Laplace marginals (the EB path does not depend on
    // the correction): the corrected means at the EB theta, then theta
    // integrated around the EB mode.
    sarrt::LaplaceOptions lc = lo;
    lc.simplified_laplace = opt.simplified_laplace;
    auto mode = std::make_unique<sarrt::PartPosterior>(*post);
    if (opt.simplified_laplace) {
      st = sarrt::laplace_at_theta(model, *data, post->theta, lc, *scratch, mode.get(), nullptr);
      if (st != sarrt::Status::kOk) fail("laplace_at_theta (simplified Laplace) failed", st);
      r.eta_mean_sla.assign(mode->eta_mean, mode->eta_mean + N);
      r.eta_kappa3_sla.resize(static_cast<std::size_t>(N));
      st = sarrt::laplace_third_cumulants(model, *data, lc, *scratch, *mode, sarrt::CumulantMethod::kSelectedInverse,
                                          r.eta_kappa3_sla.data());
      if (st != sarrt::Status::kOk) fail("laplace_third_cumulants failed", st);
      r.eta_q05_sla.resize(static_cast<std::size_t>(N));
      r.eta_q95_sla.resize(static_cast<std::size_t>(N));
      for (int c = 0; c < N; ++c) {
        const auto k = static_cast<std::size_t>(c);
        sarrt::SkewNormal sn{};
        st = sarrt::skewnormal_fit(mode->eta_mean[c], mode->eta_var[c], r.eta_kappa3_sla[k], &sn);
        if (st != sarrt::Status::kOk) fail("skewnormal_fit failed", st);
        r.eta_q05_sla[k] = sarrt::skewnormal_quantile(sn, 0.05);
        r.eta_q95_sla[k] = sarrt::skewnormal_quantile(sn, 0.95);
      }
    }
    if (opt.int_ccd) {
      if (!mode->hess_valid)
        throw Error(pname + ": theta integration needs the EB Hessian (EB did not converge; see --max-eb-steps)");
      auto work = std::make_unique<sarrt::PartPosterior>(*mode);
      r.eta_mean_ccd.resize(static_cast<std::size_t>(N));
      r.eta_sd_ccd.resize(static_cast<std::size_t>(N));
      sarrt::ThetaIntegration ti{};
      sarrt::LaplaceReport ir{};
      st = sarrt::laplace_integrate_theta(model, *data, lc, sarrt::Budget{1000000, 0}, nullptr, *scratch, *mode,
                                          work.get(), r.eta_mean_ccd.data(), r.eta_sd_ccd.data(), &ti, &ir);
      if (st != sarrt::Status::kOk) fail("laplace_integrate_theta failed", st);
      for (auto& v : r.eta_sd_ccd) v = std::sqrt(v);
      for (int k = 0; k < ti.points; ++k)
        r.ccd.push_back({{ti.theta[k][0], ti.theta[k][1]}, ti.F[k], ti.weight[k]});
      r.ccd_factorizations = ir.factorizations;
      r.ccd_selinvs = ir.selinvs;
    }
  }
  r.newton_iterations = rep.newton_iterations;
  r.eb_steps = rep.eb_steps;
  r.eb_accepted = rep.eb_accepted;
  r.factorizations = rep.factorizations;
  r.selinvs = rep.selinvs;
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.n_visited = data->n_visited;
  return r;
}

}  // namespace

FitResult fit_lattice(const FitTable& t, const FitOptions& opt) {
  const MissionSpec spec = fit_mission_spec(t, opt);
  const auto t0 = std::chrono::steady_clock::now();
  PackReport prep;
  const PackBytes bytes = build_pack(spec, &prep);
  const auto t1 = std::chrono::steady_clock::now();
  auto pscratch = std::make_unique<sarrt::PackScratch>();
  auto view = std::make_unique<sarrt::PackView>();
  sarrt::Status st = sarrt::validate_pack(bytes.data(), bytes.size, *pscratch, view.get());
  if (st != sarrt::Status::kOk) throw Error(std::string("validate_pack: ") + sarrt::status_name(st));
  auto tab = std::make_unique<sarrt::GmrfTableBuffer>();
  st = sarrt::gmrf_init(*view, tab.get());
  if (st != sarrt::Status::kOk) throw Error(std::string("gmrf_init: ") + sarrt::status_name(st));
  FitResult r;
  r.nx = t.nx;
  r.ny = t.ny;
  r.hx = opt.hx;
  r.hy = opt.hy;
  r.n_visited = t.n_visited();
  r.nnz_l[0] = prep.nnz_l[0];
  r.nnz_l[1] = prep.nnz_l[1];
  r.pack_seconds = std::chrono::duration<double>(t1 - t0).count();
  if (fits_population(opt)) r.parts.push_back(fit_part(t, spec, *view, *tab, 0, opt));
  if (fits_injury(opt)) r.parts.push_back(fit_part(t, spec, *view, *tab, 1, opt));
  return r;
}

// ---------------------------------------------------------------- JSON

nlohmann::ordered_json fit_result_json(const FitResult& r) {
  using json = nlohmann::ordered_json;
  json j;
  j["tool"] = "sar-fit";
  j["format"] = 1;
  j["lattice"] = {{"nx", r.nx},       {"ny", r.ny},   {"hx", r.hx}, {"hy", r.hy}, {"cells", r.nx * r.ny},
                  {"visited", r.n_visited}, {"cell_index", "c = i + nx*j"}};
  j["pack_seconds"] = r.pack_seconds;
  json parts = json::object();
  for (const auto& p : r.parts) {
    json jp;
    jp["likelihood"] = p.likelihood;
    jp["outcome"] = p.outcome;
    jp["visited"] = p.n_visited;
    jp["theta"] = {{"log_rho", p.theta[0]}, {"log_sigma", p.theta[1]}, {"rho", p.rho},
                   {"sigma", p.sigma},      {"kappa", p.kappa},        {"tau", p.tau}};
    jp["log_ml"] = p.log_ml;
    jp["log_prior"] = p.log_prior;
    jp["objective"] = p.log_ml + p.log_prior;
    jp["gradient"] = {p.grad[0], p.grad[1]};
    jp["eb_hessian"] = {{p.hess[0], p.hess[1]}, {p.hess[1], p.hess[2]}};
    if (p.pc_prior)
      jp["pc_prior"] = {{"rho0", p.rho0}, {"p_rho", p.p_rho}, {"sigma0", p.sigma0}, {"p_sigma", p.p_sigma}};
    else
      jp["pc_prior"] = nullptr;
    json fx = json::array();
    for (const auto& f : p.fixed)
      fx.push_back({{"name", f.name},
                    {"role", f.role},
                    {"prior_mean", f.prior.mean},
                    {"prior_sd", f.prior.sd},
                    {"mode", f.mode},
                    {"sd", f.sd}});
    jp["fixed"] = fx;
    jp["field"] = {{"mode", p.field_mode}, {"sd", p.field_sd}};
    jp["eta"] = {{"mean", p.eta_mean}, {"sd", p.eta_sd}};
    if (!p.eta_mean_sla.empty())
      jp["eta_simplified_laplace"] = {{"mean", p.eta_mean_sla},
                                      {"sd", p.eta_sd},
                                      {"kappa3", p.eta_kappa3_sla},
                                      {"q05", p.eta_q05_sla},
                                      {"q95", p.eta_q95_sla}};
    if (!p.eta_mean_ccd.empty()) {
      json design = json::array();
      for (const auto& d : p.ccd)
        design.push_back({{"log_rho", d.theta[0]}, {"log_sigma", d.theta[1]}, {"objective", d.objective},
                          {"weight", d.weight}});
      jp["eta_ccd"] = {{"mean", p.eta_mean_ccd},
                       {"sd", p.eta_sd_ccd},
                       {"simplified_laplace", !p.eta_mean_sla.empty()},
                       {"design", design},
                       {"factorizations", p.ccd_factorizations},
                       {"selected_inverses", p.ccd_selinvs}};
    }
    jp["iterations"] = {{"newton", p.newton_iterations},
                        {"eb_steps", p.eb_steps},
                        {"eb_accepted", p.eb_accepted},
                        {"factorizations", p.factorizations},
                        {"selected_inverses", p.selinvs}};
    jp["seconds"] = p.seconds;
    parts[p.name] = jp;
  }
  j["parts"] = parts;
  return j;
}

}  // namespace sarrt_host
