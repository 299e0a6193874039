#include "tracker/error_model.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

namespace mint::tracker {

extern const char* const kBuiltinErrorModelYaml;  // generated from tracker/error_model.yaml

namespace {

constexpr double kMaxCorrelation = 0.95;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    std::ostringstream msg;
    msg << source_;
    if (at.IsDefined() && at.Mark().line >= 0) msg << ":" << at.Mark().line + 1;
    msg << ": " << what;
    throw ErrorModelError(msg.str());
  }
  const YAML::Node& map(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) fail(node, field + " must be a mapping");
    return node;
  }
  YAML::Node need(const YAML::Node& parent, const std::string& key, const std::string& where) const {
    const YAML::Node n = parent[key];
    if (!n) fail(parent, where + " has no '" + key + "'");
    return n;
  }
  double number(const YAML::Node& parent, const std::string& key, const std::string& where, double lo,
                double hi) const {
    const YAML::Node n = need(parent, key, where);
    double v = NAN;
    try {
      if (!n.IsScalar()) fail(n, where + "." + key + " must be a number");
      v = n.as<double>();
    } catch (const YAML::BadConversion&) {
      fail(n, where + "." + key + " must be a number, not '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream msg;
      msg << where << "." << key << " must be in [" << lo << ", " << hi << "], not " << n.Scalar();
      fail(n, msg.str());
    }
    return v;
  }
  std::string text(const YAML::Node& parent, const std::string& key, const std::string& where) const {
    const YAML::Node n = need(parent, key, where);
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, where + "." + key + " must be a non-empty string");
    return n.Scalar();
  }
  void only_keys(const YAML::Node& node, const std::set<std::string>& known, const std::string& where) const {
    for (const auto& kv : node)
      if (!known.count(kv.first.Scalar())) fail(kv.first, "unknown field '" + kv.first.Scalar() + "' in " + where);
  }
  AxisError axis(const YAML::Node& parent, const std::string& key, double max_sigma) const {
    const YAML::Node n = map(need(parent, key, "the model"), key);
    only_keys(n, {"bias", "sigma", "correlation"}, key);
    return {number(n, "bias", key, -max_sigma, max_sigma), number(n, "sigma", key, 0, max_sigma),
            number(n, "correlation", key, 0, kMaxCorrelation)};
  }

 private:
  std::string source_;
};

// A YAML double-quoted scalar (printable text; backslash and quote escaped).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\t') ? ' ' : c;
  }
  return out + "\"";
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

}  // namespace

ErrorModel parse_error_model(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ErrorModelError(source_name + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  const Reader r(source_name);
  if (!root.IsMap()) throw ErrorModelError(source_name + ": an error model must be a YAML mapping");
  r.only_keys(root,
              {"measured", "cycle_s", "along_in", "across_in", "heading_deg", "detection", "reported", "latency_ms"},
              "the model");
  ErrorModel m;
  const YAML::Node measured = r.map(r.need(root, "measured", "the model"), "measured");
  r.only_keys(measured, {"by", "at", "on", "samples"}, "measured");
  m.measured_by = r.text(measured, "by", "measured");
  m.measured_at = r.text(measured, "at", "measured");
  m.measured_on = r.text(measured, "on", "measured");
  m.samples = static_cast<long>(r.number(measured, "samples", "measured", 1, 1e12));
  m.cycle_s = r.number(root, "cycle_s", "the model", 1e-3, 10);
  m.along_in = r.axis(root, "along_in", 20);
  m.across_in = r.axis(root, "across_in", 20);
  m.heading_deg = r.axis(root, "heading_deg", 180);
  const YAML::Node detection = r.map(r.need(root, "detection", "the model"), "detection");
  r.only_keys(detection, {"rate", "lose_per_cycle", "regain_per_cycle", "losses_seen"}, "detection");
  m.detect_rate = r.number(detection, "rate", "detection", 0, 1);
  m.lose_per_cycle = r.number(detection, "lose_per_cycle", "detection", 0, 1);
  m.regain_per_cycle = r.number(detection, "regain_per_cycle", "detection", 0, 1);
  m.losses_seen = static_cast<long>(r.number(detection, "losses_seen", "detection", 0, 1e12));
  if (m.lose_per_cycle > 0 && m.regain_per_cycle <= 0)
    r.fail(detection["regain_per_cycle"], "detection.regain_per_cycle must be positive when robots can be lost");
  const YAML::Node reported = r.map(r.need(root, "reported", "the model"), "reported");
  r.only_keys(reported, {"error_in", "inliers"}, "reported");
  m.reported_error_in = r.number(reported, "error_in", "reported", 0, 100);
  m.inliers = r.number(reported, "inliers", "reported", 0, 1e6);
  m.latency_ms = r.number(root, "latency_ms", "the model", 0, 1e4);
  return m;
}

ErrorModel load_error_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ErrorModelError(path + ": cannot read the error model");
  std::stringstream text;
  text << in.rdbuf();
  return parse_error_model(text.str(), path);
}

ErrorModel default_error_model() {
  return parse_error_model(kBuiltinErrorModelYaml, "tracker/error_model.yaml (built in)");
}

std::string format_error_model(const ErrorModel& m) {
  std::ostringstream o;
  o << std::setprecision(6);
  const auto axis = [&](const char* name, const AxisError& a, const char* comment) {
    o << name << ": {bias: " << a.bias << ", sigma: " << a.sigma << ", correlation: " << a.correlation << "}  # "
      << comment << "\n";
  };
  o << "# The SIFT tracker's error model, read by pose_source: model (tracker/error_model.hpp).\n"
       "# Measured, not tuned: regenerate with ./mint bench tracking --write-error-model FILE.\n"
    << "measured:\n"
    << "  by: " << quoted(m.measured_by) << "\n"
    << "  at: " << quoted(m.measured_at) << "\n"
    << "  on: " << quoted(m.measured_on) << "\n"
    << "  samples: " << m.samples << "  # robot-cycles\n"
    << "cycle_s: " << m.cycle_s << "  # the correlations and the detection chain are per cycle\n";
  axis("along_in", m.along_in, "position error along the robot's heading, in");
  axis("across_in", m.across_in, "position error across it (left +), in");
  axis("heading_deg", m.heading_deg, "heading error (CCW +), deg");
  o << "detection:\n"
    << "  rate: " << m.detect_rate << "  # robot-cycles with a pose\n"
    << "  lose_per_cycle: " << m.lose_per_cycle << "  # P(no pose next cycle | a pose now)\n"
    << "  regain_per_cycle: " << m.regain_per_cycle << "  # P(a pose next cycle | none now); 1 when no loss seen\n"
    << "  losses_seen: " << m.losses_seen << "\n"
    << "reported:  # what the tracker says of its own poses\n"
    << "  error_in: " << m.reported_error_in << "  # mean 1-sigma estimate (err_in in mint.jsonl)\n"
    << "  inliers: " << m.inliers << "\n"
    << "latency_ms: " << m.latency_ms
    << "  # capture to pose in real time (CPU of a predictive cycle, 4 moving robots); 0 in lockstep\n";
  return o.str();
}

void write_error_model(const ErrorModel& model, const std::string& path) {
  const std::string text = format_error_model(model);
  parse_error_model(text, path);  // what is written must read back
  std::ofstream out(path);
  if (!(out << text)) throw ErrorModelError(path + ": cannot write the error model");
}

void ErrorModelEstimator::add(const std::string& sequence, bool found, const Pose2& reported, const Pose2& truth,
                              double reported_error_in, int inliers) {
  Sample s{found, 0, 0, 0};
  if (found) {
    const double dx = reported.x - truth.x, dy = reported.y - truth.y;
    const double c = std::cos(truth.theta), sn = std::sin(truth.theta);
    s.along = dx * c + dy * sn;
    s.across = -dx * sn + dy * c;
    s.heading_deg = wrap_angle(reported.theta - truth.theta) * 180.0 / kPi;
    error_in_sum_ += reported_error_in;
    inliers_sum_ += inliers;
    ++found_;
  }
  sequences_[sequence].push_back(s);
  ++samples_;
}

namespace {

// Mean, deviation and lag-1 autocorrelation of one axis over consecutive
// found samples of every sequence (pairs across a loss are left out).
AxisError axis_stats(const std::map<std::string, std::vector<double>>& found_runs) {
  std::vector<double> all;
  for (const auto& [key, v] : found_runs) all.insert(all.end(), v.begin(), v.end());
  AxisError a;
  a.bias = mean_of(all);
  double var = 0;
  for (double x : all) var += (x - a.bias) * (x - a.bias);
  var = all.size() > 1 ? var / (all.size() - 1) : 0.0;
  a.sigma = std::sqrt(var);
  double cov = 0;
  long pairs = 0;
  for (const auto& [key, v] : found_runs)
    for (size_t i = 1; i < v.size(); ++i, ++pairs) cov += (v[i] - a.bias) * (v[i - 1] - a.bias);
  if (pairs > 0 && var > 0) a.correlation = std::clamp(cov / pairs / var, 0.0, kMaxCorrelation);
  return a;
}

}  // namespace

ErrorModel ErrorModelEstimator::estimate() const {
  if (found_ < 10)
    throw ErrorModelError("the error model needs at least 10 tracked samples, the benchmark gave " +
                          std::to_string(found_));
  ErrorModel m;
  m.samples = samples_;
  m.detect_rate = static_cast<double>(found_) / samples_;
  // Runs of consecutive found samples (a key per run), and the chain's transitions.
  std::map<std::string, std::vector<double>> along, across, heading;
  long from_found = 0, lost_after_found = 0, from_lost = 0, found_after_lost = 0;
  for (const auto& [key, seq] : sequences_) {
    int run = 0;
    for (size_t i = 0; i < seq.size(); ++i) {
      if (i > 0) {
        if (seq[i - 1].found) {
          ++from_found;
          lost_after_found += !seq[i].found;
        } else {
          ++from_lost;
          found_after_lost += seq[i].found;
        }
      }
      if (!seq[i].found) {
        ++run;
        continue;
      }
      const std::string k = key + "#" + std::to_string(run);
      along[k].push_back(seq[i].along);
      across[k].push_back(seq[i].across);
      heading[k].push_back(seq[i].heading_deg);
    }
  }
  m.along_in = axis_stats(along);
  m.across_in = axis_stats(across);
  m.heading_deg = axis_stats(heading);
  m.losses_seen = lost_after_found;
  m.lose_per_cycle = from_found ? static_cast<double>(lost_after_found) / from_found : 0.0;
  m.regain_per_cycle = from_lost ? std::max(static_cast<double>(found_after_lost) / from_lost, 1e-3) : 1.0;
  m.reported_error_in = error_in_sum_ / found_;
  m.inliers = inliers_sum_ / found_;
  return m;
}

}  // namespace mint::tracker
