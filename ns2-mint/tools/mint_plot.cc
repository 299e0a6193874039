// mint-plot: draws an experiment's mint.jsonl as trajectories.png — the arena
// and its obstacles, each robot's requested moves (thin dashed lines from
// where the robot was to the target, X at the target) and its tracked path
// (solid), with start (circle) and end (filled disc) marked; each camera's
// footprint (thin grey, labelled), pauses (bar) and halts (square) where
// they happened, blocked targets (red ring), and for a replay the scenario's
// intended trajectory (dotted) beside the tracked one. The records it reads
// are those of the README's "mint.jsonl records" table (ns2-mint/mint_log.cc
// writes them).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ns2-mint/lag_meter.hpp"
#include "ns2-mint/tools/arena_drawing.hpp"

namespace {

using nlohmann::json;
using namespace mint::ns2::drawing;

struct RobotTrack {
  std::vector<cv::Point2d> tracked;
  std::vector<std::pair<cv::Point2d, cv::Point2d>> requested;  // from, to
  std::map<long, cv::Point2d> target_by_request;
  std::vector<cv::Point2d> pauses, halts, blocked_targets;
  std::vector<cv::Point2d> intended;  // a replay's scenario, arena inches
  double radius_in = 6.7;
};

// What the plot needs of a mint.jsonl.
struct RunLog {
  json header;  // the testbed record
  std::map<std::string, RobotTrack> robots;
  std::vector<std::string> order;  // as the header lists them
  double t_end = 0;
  mint::ns2::LagMeter lag;  // real-time runs: capture -> simulation, per pose
};

// rec is not const: a missing key reads as null (a const json has no such key to read).
void read_record(json& rec, RunLog& log) {
  const std::string type = rec.value("type", "");
  log.t_end = std::max(log.t_end, rec.value("t", 0.0));
  auto& robots = log.robots;
  if (type == "testbed") {
    log.header = rec;
    for (const auto& r : rec["robots"]) {
      const std::string id = r["id"];
      log.order.push_back(id);
      robots[id].radius_in = r.value("radius_in", 6.7);
      robots[id].tracked.push_back({r["start"][0].get<double>(), r["start"][1].get<double>()});
    }
  } else if (type == "pose") {
    robots[rec["robot"]].tracked.push_back({rec["x_in"].get<double>(), rec["y_in"].get<double>()});
    if (rec.contains("lag_ms")) log.lag.record(rec["lag_ms"].get<double>());
  } else if (type == "request") {
    auto& r = robots[rec["robot"]];
    const cv::Point2d from = r.tracked.empty() ? cv::Point2d() : r.tracked.back();
    const cv::Point2d to{rec["target_in"][0].get<double>(), rec["target_in"][1].get<double>()};
    r.requested.push_back({from, to});
    r.target_by_request[rec.value("id", 0L)] = to;
  } else if (type == "event" && robots.count(rec.value("robot", ""))) {
    auto& r = robots[rec["robot"]];
    const std::string kind = rec.value("kind", "");
    if (!r.tracked.empty() && kind == "pause") r.pauses.push_back(r.tracked.back());
    if (!r.tracked.empty() && kind == "halt") r.halts.push_back(r.tracked.back());
  } else if (type == "outcome" && rec.value("reason", "") == "blocked") {
    auto& r = robots[rec["robot"]];
    auto target = r.target_by_request.find(rec.value("id", 0L));
    if (target != r.target_by_request.end()) r.blocked_targets.push_back(target->second);
  } else if (type == "fidelity" && !log.header.is_null() && rec.contains("intended_m")) {
    auto& r = robots[rec.value("robot", "")];
    for (const auto& w : rec["intended_m"])
      r.intended.push_back(to_arena(log.header, w[1].get<double>(), w[2].get<double>()));
  }
}

// Every record of the file; lines that are not JSON are skipped with a note.
void read_log(std::istream& in, const char* file, RunLog& log) {
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    json rec;
    try {
      rec = json::parse(line);
    } catch (const json::exception& e) {
      std::cerr << "mint-plot: " << file << ":" << line_no << ": not JSON (" << e.what() << "), skipped\n";
      continue;
    }
    try {
      read_record(rec, log);
    } catch (const json::exception& e) {  // JSON, but not the record its type says (a pose without a robot, ...)
      std::cerr << "mint-plot: " << file << ":" << line_no << ": a " << rec.value("type", std::string("?"))
                << " record without the fields mint.jsonl gives it (" << e.what() << "), skipped\n";
    }
  }
}

void print_lag(const mint::ns2::LagMeter& lag) {
  const json s = lag.summary();
  std::printf(
      "real-time lag, capture -> simulation, %zu poses: mean %.2f ms, median %.2f, p95 %.2f, max %.2f; "
      "%ld over ns-2's %.0f ms slop\n",
      lag.count(), s["mean_ms"].get<double>(), s["p50_ms"].get<double>(), s["p95_ms"].get<double>(),
      s["max_ms"].get<double>(), s["over_slop"].get<long>(), s["slop_ms"].get<double>());
  std::printf("  histogram:");
  for (const auto& bin : s["histogram_ms"])
    std::printf(" %s%g:%ld", bin.contains("le") ? "<=" : ">",
                bin.contains("le") ? bin["le"].get<double>() : bin["gt"].get<double>(), bin["count"].get<long>());
  std::printf(" (ms:poses)\n");
}

void draw_robot(Canvas& canvas, const std::string& id, const RobotTrack& r, const cv::Scalar& color) {
  cv::Mat& img = canvas.image();
  for (const auto& [from, to] : r.requested) {
    dashed_line(img, canvas.px(from), canvas.px(to), color);
    const cv::Point t = canvas.px(to);
    cv::drawMarker(img, t, color, cv::MARKER_TILTED_CROSS, 12, 2, cv::LINE_AA);
  }
  for (size_t i = 1; i < r.intended.size(); ++i)
    dotted_line(img, canvas.px(r.intended[i - 1]), canvas.px(r.intended[i]), color);
  for (const auto& p : r.pauses) {
    const cv::Point c = canvas.px(p);
    cv::rectangle(img, c + cv::Point(-4, -6), c + cv::Point(-2, 6), color, cv::FILLED);
    cv::rectangle(img, c + cv::Point(2, -6), c + cv::Point(4, 6), color, cv::FILLED);
  }
  for (const auto& p : r.halts) cv::drawMarker(img, canvas.px(p), color, cv::MARKER_SQUARE, 10, 2, cv::LINE_AA);
  for (const auto& p : r.blocked_targets)
    cv::circle(img, canvas.px(p), static_cast<int>(r.radius_in * kPxPerIn), {0, 0, 230}, 2, cv::LINE_AA);
  std::vector<cv::Point> path;
  for (const auto& p : r.tracked) path.push_back(canvas.px(p));
  if (path.size() > 1) cv::polylines(img, path, false, color, 2, cv::LINE_AA);
  if (!path.empty()) {
    cv::circle(img, path.front(), static_cast<int>(r.radius_in * kPxPerIn), color, 1, cv::LINE_AA);
    cv::circle(img, path.back(), 5, color, cv::FILLED, cv::LINE_AA);
    cv::putText(img, id, path.back() + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.5, color, 1, cv::LINE_AA);
  }
}

void draw_legend(cv::Mat& img, double w, double h, double t_end, const json& header) {
  char title[256];
  std::snprintf(title, sizeof(title), "%.0f x %.0f in arena, 1 ft grid, %.1f s; dashed: requested, solid: tracked (%s)",
                w, h, t_end, header.value("pose_source", "?").c_str());
  cv::putText(img, title, {kMargin, kMargin / 2 - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "dotted: intended (replay); grey: camera footprints; bars: pauses, squares: halts, red: blocked",
              {kMargin, kMargin / 2 + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
}

// Encoded here and written with every step checked: imwrite can leave a
// truncated picture on a full disk and still say it succeeded.
bool write_picture(const std::string& path, const cv::Mat& img) {
  const auto dot = path.find_last_of('.');
  std::vector<uchar> encoded;
  bool encoded_ok = false;
  try {
    encoded_ok = dot != std::string::npos && cv::imencode(path.substr(dot), img, encoded);
  } catch (const cv::Exception&) {  // OpenCV throws, rather than returns false, for an extension it has no codec for
  }
  if (!encoded_ok) {
    std::cerr << "mint-plot: cannot write " << path << ": no picture format for its extension\n";
    return false;
  }
  errno = 0;
  std::FILE* out = std::fopen(path.c_str(), "wb");
  const bool written =
      out && std::fwrite(encoded.data(), 1, encoded.size(), out) == encoded.size() && std::fflush(out) == 0;
  const int error = errno;
  if ((out && std::fclose(out) != 0) || !written) {
    std::cerr << "mint-plot: cannot write " << path << ": " << std::strerror(error ? error : errno) << "\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: mint-plot MINT.jsonl OUT.png\n"
                 "Draws the arena with each robot's requested (dashed) and tracked (solid) paths.\n";
    return argc == 2 ? 0 : 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "mint-plot: cannot read " << argv[1] << "\n";
    return 1;
  }
  RunLog log;
  read_log(in, argv[1], log);
  if (log.header.is_null()) {
    std::cerr << "mint-plot: " << argv[1] << " has no testbed header line\n";
    return 1;
  }
  if (log.lag.count() > 0) print_lag(log.lag);
  try {
    const double w = log.header["arena"]["width_in"], h = log.header["arena"]["height_in"];
    Canvas canvas(w, h);
    draw_arena(canvas, log.header);
    int index = 0;
    for (const auto& id : log.order) draw_robot(canvas, id, log.robots[id], palette(index++));
    draw_legend(canvas.image(), w, h, log.t_end, log.header);
    return write_picture(argv[2], canvas.image()) ? 0 : 1;
  } catch (const json::exception& e) {
    std::cerr << "mint-plot: " << argv[1] << ": its testbed header line lacks what the picture needs (" << e.what()
              << ")\n";
    return 1;
  }
}
