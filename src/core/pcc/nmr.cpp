// pcc_lab core: NMR porosity damage (paper Section 2: Eq. 1, Table 2, Eq. 2).
#include "pcc_lab/pcc/nmr.hpp"

#include "pcc_lab/base/paths.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

namespace pcc {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void check_porosity(const char* field, double v) {
  if (!std::isfinite(v) || v < 0.0 || v >= 1.0)
    throw InputError(std::string("porosity ") + field + " = " + num(v) +
                     ": must be a fraction in [0, 1)");
}

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.push_back("");  // trailing empty field
  return out;
}

// Whole-field strict number parse; throws with file:line and the column name.
double parse_number(const std::string& s, const std::string& where, const char* column) {
  if (s.empty()) throw InputError(where + ": column '" + column + "' is empty");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw InputError(where + ": column '" + column + "': expected a finite number, got '" + s + "'");
  return v;
}

const char* kHeader = "solution,days,initial_porosity_pct,corroded_porosity_pct";

}  // namespace

// Paper Eq. 1: D = (n - n0) / (1 - n0).
double porosity_damage(double n0, double n) {
  check_porosity("n0", n0);
  check_porosity("n", n);
  return (n - n0) / (1.0 - n0);
}

// Table 2 last column / Fig. 2 "damage rate": (n - n0) / n0.
double porosity_change_rate(double n0, double n) {
  check_porosity("n0", n0);
  check_porosity("n", n);
  if (n0 <= 0.0) throw InputError("porosity n0 = 0: the change rate (n - n0)/n0 needs n0 > 0");
  return (n - n0) / n0;
}

std::vector<NmrRecord> load_table2(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw InputError("NMR table '" + csv_path + "': cannot open file");
  std::vector<NmrRecord> rows;
  bool header_seen = false;
  std::string raw;
  int lineno = 0;
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = "NMR table '" + csv_path + "' line " + std::to_string(lineno);
    const auto f = split_csv(line);
    if (!header_seen) {
      std::string joined;
      for (std::size_t i = 0; i < f.size(); ++i) joined += (i ? "," : "") + f[i];
      if (joined != kHeader)
        throw InputError(where + ": expected header '" + kHeader + "', got '" + line + "'");
      header_seen = true;
      continue;
    }
    if (f.size() != 4)
      throw InputError(where + ": expected 4 comma-separated fields (" + kHeader + "), got " +
                       std::to_string(f.size()) + " in '" + line + "'");
    if (f[0].empty()) throw InputError(where + ": column 'solution' is empty");
    NmrRecord r;
    r.solution = f[0];
    r.days = parse_number(f[1], where, "days");
    if (r.days < 0.0) throw InputError(where + ": column 'days' must be >= 0, got '" + f[1] + "'");
    const double p0 = parse_number(f[2], where, "initial_porosity_pct");
    const double p = parse_number(f[3], where, "corroded_porosity_pct");
    if (p0 <= 0.0 || p0 >= 100.0)
      throw InputError(where + ": column 'initial_porosity_pct' must be in (0, 100) percent, got '" +
                       f[2] + "'");
    if (p < 0.0 || p >= 100.0)
      throw InputError(where + ": column 'corroded_porosity_pct' must be in [0, 100) percent, got '" +
                       f[3] + "'");
    r.n0 = p0 / 100.0;  // percent -> fraction
    r.n = p / 100.0;
    rows.push_back(r);
  }
  if (!header_seen) throw InputError("NMR table '" + csv_path + "': no header line (" + kHeader + ")");
  if (rows.empty()) throw InputError("NMR table '" + csv_path + "': no data rows");
  return rows;
}

std::string table2_default_path() {
  const std::string p = share_file("data/table2_nmr_porosity.csv");
  return p.empty() ? std::string("data/table2_nmr_porosity.csv") : p;
}

std::vector<std::string> table2_solutions(const std::vector<NmrRecord>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows)
    if (std::find(out.begin(), out.end(), r.solution) == out.end()) out.push_back(r.solution);
  return out;
}

// Ordinary least squares for the paper Eq. 2 form y = a1*t^2 + a2*t + c (also Eq. 9's D_p(t) in the
// inverse analysis). For conditioning, t is first mapped to u = (t - tm)/s in [-1, 1]; the least-squares
// problem for y = b2*u^2 + b1*u + b0 is solved by Eigen's column-pivoting Householder QR of the n x 3
// design matrix (no normal equations), and (b2, b1, b0) mapped back to (a1, a2, c).
QuadFit fit_quadratic(const std::vector<double>& t, const std::vector<double>& y) {
  if (t.size() != y.size())
    throw InputError("fit_quadratic: t has " + std::to_string(t.size()) + " values but y has " +
                     std::to_string(y.size()));
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!std::isfinite(t[i]) || !std::isfinite(y[i]))
      throw InputError("fit_quadratic: point " + std::to_string(i) + " (t, y) is not finite");
  std::vector<double> distinct(t);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 3)
    throw InputError("fit_quadratic: t needs at least 3 distinct values for a1*t^2 + a2*t + c, got " +
                     std::to_string(distinct.size()));

  const double tm = 0.5 * (distinct.front() + distinct.back());
  const double sc = 0.5 * (distinct.back() - distinct.front());  // > 0: >= 3 distinct values
  // design matrix, basis (u^2, u, 1); unknowns b = (b2, b1, b0)
  Eigen::MatrixXd A(t.size(), 3);
  Eigen::VectorXd yv(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double u = (t[i] - tm) / sc;
    A(static_cast<Eigen::Index>(i), 0) = u * u;
    A(static_cast<Eigen::Index>(i), 1) = u;
    A(static_cast<Eigen::Index>(i), 2) = 1.0;
    yv(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::Vector3d b = A.colPivHouseholderQr().solve(yv);
  // y = b2*((t - tm)/sc)^2 + b1*(t - tm)/sc + b0
  const double b2 = b(0) / (sc * sc), b1 = b(1) / sc;

  QuadFit f;
  f.a1 = b2;
  f.a2 = b1 - 2.0 * b2 * tm;
  f.c = b(2) - b1 * tm + b2 * tm * tm;
  f.t = t;
  f.y = y;
  f.n = static_cast<int>(t.size());
  double ss = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double fi = eval(f, t[i]);
    f.fitted.push_back(fi);
    f.residuals.push_back(y[i] - fi);
    ss += (y[i] - fi) * (y[i] - fi);
  }
  f.rms_residual = std::sqrt(ss / static_cast<double>(t.size()));
  return f;
}

QuadFit fit_damage_law(const std::vector<NmrRecord>& rows, const std::string& solution,
                       DamageMeasure m) {
  // The untouched state (t = 0, D = 0) is a data point (docs/model.md section 0).
  std::vector<double> t{0.0}, y{0.0};
  for (const auto& r : rows) {
    if (r.solution != solution) continue;
    t.push_back(r.days);
    y.push_back(m == DamageMeasure::damage_eq1 ? porosity_damage(r.n0, r.n)        // Eq. 1
                                               : porosity_change_rate(r.n0, r.n));  // Fig. 2
  }
  if (t.size() == 1) {
    std::string known;
    for (const auto& s : table2_solutions(rows)) known += (known.empty() ? "" : ", ") + s;
    throw InputError("NMR solution '" + solution + "' not found; known solutions: " +
                     (known.empty() ? std::string("(none)") : known));
  }
  return fit_quadratic(t, y);  // Eq. 2
}

// Paper Eq. 2: D_r = a1*t^2 + a2*t + c.
double eval(const QuadFit& fit, double days) { return (fit.a1 * days + fit.a2) * days + fit.c; }

}  // namespace pcc
