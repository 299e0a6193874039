// mint-render: a run's video from its mint.jsonl — the arena from above
// (grid, obstacles, camera footprints), each robot where it was tracked
// (disc, heading, trail), the targets of its moves under way (dashed line,
// X), blocked and failed outcomes flagged, and the simulation time in a
// corner; written through OpenCV's VideoWriter as MJPEG AVI.
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ns2-mint/tools/arena_drawing.hpp"

namespace {

using nlohmann::json;
using namespace mint::ns2::drawing;

struct Pose {
  double t, x, y, theta_deg;
};
struct Move {
  double issued_s, ended_s = 1e300;
  cv::Point2d target;
  std::string reason;
};
struct Robot {
  std::vector<Pose> poses;
  std::vector<Move> moves;
  double radius_in = 6.7;
  size_t colour = 0;
};

struct Log {
  json header;
  std::map<std::string, Robot> robots;
  double end_s = 0;
};

// Reads the records the video shows; a line that is not JSON is an error
// naming it.
Log read_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Log log;
  std::map<long, std::pair<std::string, size_t>> move_of;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    json rec;
    try {
      rec = json::parse(line);
    } catch (const json::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": not JSON (" + e.what() + ")");
    }
    const std::string type = rec.value("type", "");
    log.end_s = std::max(log.end_s, rec.value("t", 0.0));
    if (type == "testbed" && log.header.is_null()) {
      log.header = rec;
      size_t i = 0;
      for (const auto& r : rec["robots"]) {
        Robot& robot = log.robots[r["id"]];
        robot.radius_in = r.value("radius_in", 6.7);
        robot.colour = i++;
        robot.poses.push_back(
            {0.0, r["start"][0].get<double>(), r["start"][1].get<double>(), r["start"][2].get<double>()});
      }
    } else if (type == "pose" && log.robots.count(rec.value("robot", ""))) {
      log.robots[rec["robot"]].poses.push_back(
          {rec["t"].get<double>(), rec["x_in"].get<double>(), rec["y_in"].get<double>(), rec.value("theta_deg", 0.0)});
    } else if (type == "request" && log.robots.count(rec.value("robot", ""))) {
      Robot& robot = log.robots[rec["robot"]];
      robot.moves.push_back(
          {rec["t"].get<double>(), 1e300, {rec["target_in"][0].get<double>(), rec["target_in"][1].get<double>()}, ""});
      move_of[rec.value("id", 0L)] = {rec["robot"], robot.moves.size() - 1};
    } else if (type == "outcome") {
      auto it = move_of.find(rec.value("id", 0L));
      if (it == move_of.end()) continue;
      Move& move = log.robots[it->second.first].moves[it->second.second];
      move.ended_s = rec["t"].get<double>();
      move.reason = rec.value("reason", "");
    }
  }
  if (log.header.is_null()) throw std::runtime_error(path + " has no testbed header line");
  return log;
}

// One frame: the robots as they were at t.
void draw_frame(cv::Mat& img, const Canvas& canvas, const Log& log, double t) {
  for (const auto& [id, robot] : log.robots) {
    const cv::Scalar colour = palette(robot.colour);
    std::vector<cv::Point> trail;
    for (const auto& p : robot.poses) {
      if (p.t > t) break;
      trail.push_back(canvas.px({p.x, p.y}));
    }
    if (trail.empty()) continue;
    if (trail.size() > 1) cv::polylines(img, trail, false, colour, 1, cv::LINE_AA);
    for (const auto& move : robot.moves) {
      if (move.issued_s > t) continue;
      const bool under_way = move.ended_s > t;
      if (under_way) {
        dashed_line(img, trail.back(), canvas.px(move.target), colour);
        cv::drawMarker(img, canvas.px(move.target), colour, cv::MARKER_TILTED_CROSS, 12, 2, cv::LINE_AA);
      } else if (move.reason != "arrived" && move.reason != "superseded" && t - move.ended_s < 2.0) {
        cv::circle(img, canvas.px(move.target), static_cast<int>(robot.radius_in * kPxPerIn), {0, 0, 230}, 2,
                   cv::LINE_AA);
        cv::putText(img, move.reason, canvas.px(move.target) + cv::Point(10, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    {0, 0, 230}, 1, cv::LINE_AA);
      }
    }
    const Pose* now = nullptr;
    for (const auto& p : robot.poses)
      if (p.t <= t) now = &p;
    const cv::Point c = canvas.px({now->x, now->y});
    const double a = now->theta_deg * CV_PI / 180.0;
    cv::circle(img, c, static_cast<int>(robot.radius_in * kPxPerIn), colour, 2, cv::LINE_AA);
    cv::line(img, c, canvas.px({now->x + robot.radius_in * std::cos(a), now->y + robot.radius_in * std::sin(a)}),
             colour, 2, cv::LINE_AA);
    cv::putText(img, id, c + cv::Point(-8, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
  }
  char clock[64];
  std::snprintf(clock, sizeof clock, "t = %.2f s", t);
  cv::putText(img, clock, {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 2, cv::LINE_AA);
}

int usage(int status) {
  std::cerr << "usage: mint-render MINT.jsonl OUT.avi [--fps N] [--speed X]\n"
               "Writes the run as an MJPEG AVI: the arena, each robot's tracked pose, trail and\n"
               "moves under way, the simulation time; X simulated seconds per video second\n"
               "(default 4), N frames per second (default 15).\n";
  return status;
}

double positive(const char* text, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v > 0) || !std::isfinite(v))
    throw std::runtime_error(std::string(what) + " must be a positive number, not \"" + text + "\"");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--help") return usage(0);
  if (argc < 3 || argc % 2 == 0) return usage(2);
  try {
    double fps = 15, speed = 4;
    for (int i = 3; i + 1 < argc; i += 2) {
      const std::string flag = argv[i];
      if (flag == "--fps")
        fps = positive(argv[i + 1], "--fps");
      else if (flag == "--speed")
        speed = positive(argv[i + 1], "--speed");
      else
        throw std::runtime_error("unknown option " + flag);
    }
    const Log log = read_log(argv[1]);
    const double w = log.header["arena"]["width_in"], h = log.header["arena"]["height_in"];
    Canvas background(w, h);
    draw_arena(background, log.header);
    cv::VideoWriter video(argv[2], cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, background.image().size());
    if (!video.isOpened()) throw std::runtime_error(std::string("cannot write ") + argv[2]);
    int frames = 0;
    for (double t = 0; t <= log.end_s + 1e-9; t += speed / fps, ++frames) {
      cv::Mat frame = background.image().clone();
      draw_frame(frame, background, log, t);
      video.write(frame);
    }
    // VideoWriter says nothing of a failed write (disk full): the file must
    // read back with every frame.
    video.release();
    cv::VideoCapture check(argv[2], cv::CAP_OPENCV_MJPEG);  // the reader of what it wrote, no other backend
    const int written = check.isOpened() ? static_cast<int>(check.get(cv::CAP_PROP_FRAME_COUNT)) : 0;
    if (written != frames)
      throw std::runtime_error(std::string("cannot write ") + argv[2] + ": " + std::to_string(written) + " of " +
                               std::to_string(frames) + " frames in the file (disk full?)");
    std::printf("mint-render: %s: %d frames, %.1f s of simulation at %.1fx in %.1f s of video\n", argv[2], frames,
                log.end_s, speed, frames / fps);
  } catch (const std::exception& e) {
    std::cerr << "mint-render: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
