// mint-bench-soak: a long run of the closed loop with faults (issue 11 item 9).
//
//   ./mint bench soak [--minutes M] [--pose-source sift|model] [--seed S] [--json FILE]
//
// 12 virtual robots on the thesis arena (144 x 120 in, walls around it,
// six virtual cameras) take random moves for M simulated minutes (default
// 20) while faults from the README's fault matrix are injected at random: a
// severed serial link (the robot runs on, out of control, until a wall
// stops it), held wheels, a bumper hit, a cliff, a low battery, a covered
// tag and (full vision only) an unplugged camera. Then no new moves, the
// faults that can be lifted are, and the run drains; whatever is still
// under way after kDrainS is ended by an operator stop.
//
// Measured against the ground truth (never shown to the controller) and
// asserted (exit 1 when one fails): no collision between two robots under
// control, no robot under control out of the arena or against its wall,
// every accepted move ended exactly once with a reason, no outcome for a
// move never accepted, resident memory growing under 5 % after warm-up.
// Collisions involving a robot out of control are counted and reported.
// Poses come from the SIFT tracker on rendered frames by default;
// --pose-source model takes them from the tracker's measured error model,
// for longer runs (the output says which).
#include <nlohmann/json.hpp>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mobility-agent/bench/bench_flags.hpp"
#include "mobility-agent/bench/nav_scenarios.hpp"
#include "mobility-agent/bench/nav_world.hpp"

using namespace mint;
using namespace mint::agent;
using namespace mint::agent::navbench;

namespace {

constexpr int kRobots = 12;
constexpr double kDrainS = 180.0;        // after the last move: time for the moves under way to end
constexpr double kMeanFaultGapS = 15.0;  // between two injected faults (exponential)
constexpr double kMaxRssGrowthPct = 5.0;
// Faults that take a robot out of service for good (a severed link, a
// cliff, a flat battery): at most this many, so the run keeps moving robots.
constexpr int kMaxPermanentFaults = 4;
constexpr double kSupersedeChance = 0.05;  // of the moves: a new one comes while it is on its way

struct Options {
  double minutes = 20.0;
  PoseSource pose_source = PoseSource::Sift;
  unsigned seed = 1;
  std::string json;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "mint-bench-soak: " << why << "\n"
            << "usage: mint-bench-soak [--minutes M (0.5..600, default 20)] [--pose-source sift|model]\n"
            << "                       [--seed S] [--json FILE]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  BenchFlags flags(argc, argv, usage);
  while (flags.next()) {
    const std::string& a = flags.flag();
    if (a == "--minutes") {
      o.minutes = flags.number(0.5, 600);
    } else if (a == "--pose-source") {
      const std::string v = flags.value();
      if (v != "sift" && v != "model") usage("--pose-source '" + v + "' is not one of sift, model");
      o.pose_source = v == "sift" ? PoseSource::Sift : PoseSource::Model;
    } else if (a == "--seed") {
      const double s = flags.number(0, 4294967295.0);
      if (s != std::floor(s)) usage("--seed '" + std::to_string(s) + "' is not a whole number");
      o.seed = static_cast<unsigned>(s);
    } else if (a == "--json") {
      o.json = flags.value();
    } else if (a == "-h" || a == "--help") {
      usage("help");
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  return o;
}

// Anonymous resident memory (RssAnon: what a leak grows; the libraries'
// code pages, touched as new paths first run, are left out), after glibc
// has handed back what is free (malloc_trim, every arena): full-vision
// scans allocate ~50 MiB for a moment (SIFT's pyramids over whole frames),
// and pages freed but kept by the allocator would count as growth.
double rss_mib() {
  malloc_trim(0);
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("RssAnon:", 0) == 0) return std::stod(line.substr(8)) / 1024.0;  // "RssAnon:  1234 kB"
  throw std::runtime_error("cannot read RssAnon from /proc/self/status");
}

enum class Fault { SeveredLink, HeldWheels, Bump, Cliff, LowBattery, CoveredTag, CameraUnplugged };
const char* name_of(Fault f) {
  switch (f) {
    case Fault::SeveredLink: return "severed_link";
    case Fault::HeldWheels: return "held_wheels";
    case Fault::Bump: return "bump";
    case Fault::Cliff: return "cliff";
    case Fault::LowBattery: return "low_battery";
    case Fault::CoveredTag: return "covered_tag";
    case Fault::CameraUnplugged: return "camera_unplugged";
  }
  return "?";
}
bool permanent(Fault f) { return f == Fault::SeveredLink || f == Fault::Cliff || f == Fault::LowBattery; }

// The bench's view of one robot: what it was told and what was done to it.
struct SoakRobot {
  std::string id;
  RequestId pending = 0;  // the move it is on (0: none)
  double next_move_s = 0;
  double supersede_at_s = -1;  // a new move then, if it is still on its way
  bool out_of_control = false;  // link severed: nobody can stop it
  bool out_of_service = false;  // takes no moves any more (severed, cliff, flat battery)
  double held_until_s = -1, bump_until_s = -1, tag_until_s = -1;
  bool outside = false;  // under control and out of the arena / against its wall (counted once per visit)
};

// The reason's kind: "arrived", "blocked", "superseded", "bump", "lost", ...
std::string reason_kind(const std::string& reason) {
  const size_t end = reason.find_first_of(":(");
  std::string k = reason.substr(0, end);
  while (!k.empty() && k.back() == ' ') k.pop_back();
  return k.empty() ? "(no reason)" : k;
}

class Soak {
 public:
  Soak(const Options& o, TestbedConfig cfg)
      : opt_(o), cfg_(std::move(cfg)), tb_(cfg_), rng_(o.seed * 7919u + 17u) {
    for (const auto& r : cfg_.robots) robots_.push_back({r.id});
    touching_.assign(robots_.size(), std::vector<bool>(robots_.size(), false));
    next_fault_s_ = 5.0 + gap();
  }

  int run();

 private:
  double gap() { return std::exponential_distribution<double>(1.0 / kMeanFaultGapS)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  size_t pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  void submit_moves(double t);
  void inject(double t);
  void lift_faults(double t, bool all);
  void take(const StepReport& rep, double t);
  void check_truth(double t);
  struct Ending {
    double end_s = 0, t_s = 0, warm_s = 0, rss_warm = -1, wall_s = 0, cpu_s = 0;
    long stopped_at_end = 0;
  };
  long drain(double t, double end_s);
  int report(const Ending& e);
  bool write_json(double rss_growth_pct, long unended, long faults_injected, double wall_s, double cpu_s) const;
  void step(double t) {
    take(tb_.advance_to(t), t);
    check_truth(t);
  }

  Options opt_;
  TestbedConfig cfg_;
  ClosedLoopTestbed tb_;
  std::mt19937 rng_;
  std::vector<SoakRobot> robots_;
  std::vector<std::vector<bool>> touching_;
  RequestId next_id_ = 1;
  // Per request id (they count up from 1): 0 never accepted, 1 accepted, 2 ended.
  // One byte each, so the bench's own memory stays flat next to the RSS it measures.
  std::vector<char> state_ = {0};
  long accepted_ = 0, ended_ = 0;
  long refused_ = 0, unknown_outcomes_ = 0, duplicate_outcomes_ = 0, no_reason_ = 0;
  std::map<std::string, long> refusals_, outcomes_, faults_;
  long collisions_ = 0, collisions_with_faulted_ = 0, left_arena_ = 0, runaway_at_wall_ = 0;
  long poses_ = 0, cycles_ = 0;
  int permanent_faults_ = 0;
  double t_ = 0;  // simulated time at the end of the drain
  double next_fault_s_ = 0;
  std::string camera_off_;
  std::map<std::string, AgentEvent> last_event_;  // per robot: what the moves the final stop ended were doing
  double camera_until_s_ = -1;
};

void Soak::submit_moves(double t) {
  const double r = cfg_.robots.front().radius_in + 3.0;
  for (auto& s : robots_) {
    if (s.out_of_service) continue;
    const bool idle = s.pending == 0 && t >= s.next_move_s;
    const bool supersede = s.pending != 0 && s.supersede_at_s >= 0 && t >= s.supersede_at_s;
    if (!idle && !supersede) continue;
    const MoveRequest req{next_id_++, s.id, {uniform(r, cfg_.width_in - r), uniform(r, cfg_.height_in - r)},
                          uniform(100, 300), t};
    try {
      state_.resize(static_cast<size_t>(req.id) + 1, 0);
      tb_.submit(req);
      state_[static_cast<size_t>(req.id)] = 1;
      ++accepted_;
      s.pending = req.id;
      s.supersede_at_s = uniform(0, 1) < kSupersedeChance ? t + uniform(2, 10) : -1;
    } catch (const std::invalid_argument& e) {
      ++refused_;
      ++refusals_[reason_kind(e.what())];
      s.next_move_s = t + uniform(0.5, 3.0);
      s.supersede_at_s = -1;
    }
  }
}

void Soak::inject(double t) {
  if (t < next_fault_s_) return;
  next_fault_s_ = t + gap();
  std::vector<Fault> kinds = {Fault::HeldWheels, Fault::Bump, Fault::CoveredTag};
  // The last permanent slot is kept for the severed link until one happened.
  const bool severed = faults_.count(name_of(Fault::SeveredLink)) > 0;
  if (permanent_faults_ < kMaxPermanentFaults) kinds.push_back(Fault::SeveredLink);
  if (permanent_faults_ < kMaxPermanentFaults - (severed ? 0 : 1)) kinds.insert(kinds.end(), {Fault::Cliff, Fault::LowBattery});
  if (opt_.pose_source == PoseSource::Sift && camera_off_.empty()) kinds.push_back(Fault::CameraUnplugged);
  // A runaway robot is the fault that most needs the others' care: a run has
  // one by its first third at the latest.
  const bool runaway_due = !severed && t >= opt_.minutes * 20.0 && permanent_faults_ < kMaxPermanentFaults;
  const Fault f = runaway_due ? Fault::SeveredLink : kinds[pick(kinds.size())];
  if (f == Fault::CameraUnplugged) {
    camera_off_ = cfg_.cameras[pick(cfg_.cameras.size())].id;
    tb_.camera(camera_off_).set_connected(false);
    camera_until_s_ = t + uniform(2, 8);
    ++faults_[name_of(f)];
    return;
  }
  // A robot in service, one that is moving if any (a fault on a standing
  // robot tests little).
  std::vector<size_t> moving, any;
  for (size_t i = 0; i < robots_.size(); ++i) {
    if (robots_[i].out_of_service) continue;
    any.push_back(i);
    if (robots_[i].pending) moving.push_back(i);
  }
  if (any.empty()) return;
  SoakRobot& s = robots_[moving.empty() ? any[pick(any.size())] : moving[pick(moving.size())]];
  roomba::VirtualRoomba& robot = tb_.link(s.id).robot();
  switch (f) {
    case Fault::SeveredLink:
      robot.sever_link();
      s.out_of_control = s.out_of_service = true;
      break;
    case Fault::HeldWheels:
      robot.set_held(true);
      s.held_until_s = t + uniform(3, 10);
      break;
    case Fault::Bump:
      robot.set_bumpers(true, uniform(0, 1) < 0.5);
      s.bump_until_s = t + 0.3;
      break;
    case Fault::Cliff:
      robot.set_cliff(true);
      s.out_of_service = true;
      break;
    case Fault::LowBattery:
      robot.set_battery_charge(100);  // of 2700 mAh
      s.out_of_service = true;
      break;
    case Fault::CoveredTag:
      tb_.cover_tag(s.id, true);
      s.tag_until_s = t + uniform(1, 14);  // some past lost_timeout_s: the move fails "lost"
      break;
    case Fault::CameraUnplugged:
      break;
  }
  if (permanent(f)) ++permanent_faults_;
  ++faults_[name_of(f)];
}

void Soak::lift_faults(double t, bool all) {
  for (auto& s : robots_) {
    if (s.out_of_control) continue;  // no link to lift anything through; its robot stays where the wall stopped it
    roomba::VirtualRoomba& robot = tb_.link(s.id).robot();
    if (s.held_until_s >= 0 && (all || t >= s.held_until_s)) robot.set_held(false), s.held_until_s = -1;
    if (s.bump_until_s >= 0 && (all || t >= s.bump_until_s)) robot.set_bumpers(false, false), s.bump_until_s = -1;
    if (s.tag_until_s >= 0 && (all || t >= s.tag_until_s)) tb_.cover_tag(s.id, false), s.tag_until_s = -1;
  }
  if (!camera_off_.empty() && (all || t >= camera_until_s_)) {
    tb_.camera(camera_off_).set_connected(true);
    camera_off_.clear();
  }
}

void Soak::take(const StepReport& rep, double t) {
  poses_ += static_cast<long>(rep.poses.size());
  ++cycles_;
  for (const AgentEvent& e : rep.events)
    if (!e.robot.empty() && e.kind != EventKind::Step) last_event_[e.robot] = e;
  for (const MoveOutcome& o : rep.outcomes) {
    const char st = o.id > 0 && static_cast<size_t>(o.id) < state_.size() ? state_[static_cast<size_t>(o.id)] : 0;
    if (st == 0) {
      ++unknown_outcomes_;
      continue;
    }
    if (st == 2) {
      ++duplicate_outcomes_;
      continue;
    }
    state_[static_cast<size_t>(o.id)] = 2;
    ++ended_;
    // A failure that does not say what happened (the kind alone).
    const MoveEnd k = o.reason.kind;
    const bool routine =
        k == MoveEnd::Arrived || k == MoveEnd::Blocked || k == MoveEnd::Superseded || k == MoveEnd::OperatorStop;
    if (!routine && o.reason.detail.empty()) ++no_reason_;
    ++outcomes_[move_end_name(o.reason.kind)];
    for (auto& s : robots_)
      if (s.pending == o.id) {
        s.pending = 0;
        s.next_move_s = t + uniform(0, 3);
      }
  }
}

void Soak::check_truth(double t) {
  const double radius = cfg_.robots.front().radius_in;
  std::vector<Pose2> now;
  for (size_t i = 0; i < robots_.size(); ++i) {
    SoakRobot& s = robots_[i];
    const Pose2 p = tb_.true_pose(s.id);
    now.push_back(p);
    const bool out = p.x < radius - 0.01 || p.y < radius - 0.01 || p.x > cfg_.width_in - radius + 0.01 ||
                     p.y > cfg_.height_in - radius + 0.01 || tb_.link(s.id).robot().at_wall();
    if (out && !s.outside) ++(s.out_of_control ? runaway_at_wall_ : left_arena_);
    s.outside = out;
  }
  for (size_t i = 0; i < now.size(); ++i)
    for (size_t j = i + 1; j < now.size(); ++j) {
      const bool touch = std::hypot(now[i].x - now[j].x, now[i].y - now[j].y) < 2 * radius;
      if (touch && !touching_[i][j]) {
        const bool faulted = robots_[i].out_of_control || robots_[j].out_of_control;
        ++(faulted ? collisions_with_faulted_ : collisions_);
        // Where and what each was doing, to find out why.
        std::fprintf(stderr, "  collision at t=%.2f s%s: %s (%.2f, %.2f, %.0f deg, move %llu) and %s (%.2f, %.2f, %.0f deg, "
                     "move %llu), centres %.2f in apart\n", t, faulted ? " (one out of control)" : "",
                     robots_[i].id.c_str(), now[i].x, now[i].y, now[i].theta * 180 / M_PI,
                     static_cast<unsigned long long>(robots_[i].pending), robots_[j].id.c_str(), now[j].x, now[j].y,
                     now[j].theta * 180 / M_PI, static_cast<unsigned long long>(robots_[j].pending),
                     std::hypot(now[i].x - now[j].x, now[i].y - now[j].y));
      }
      touching_[i][j] = touch;
    }
}

int Soak::run() {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const double end_s = opt_.minutes * 60.0;
  // Warm-up: the tracker's and planner's caches and the outbox fill in the
  // first minutes; growth after that is what a long run would pile up.
  const double warm_s = std::min(120.0, 0.25 * end_s);
  double rss_warm = -1;
  double t = 0;
  int next_progress_min = 1;
  while (t < end_s - 1e-9) {
    lift_faults(t, false);
    inject(t);
    submit_moves(t);
    t += cfg_.cycle_s;
    step(t);
    if (rss_warm < 0 && t >= warm_s) rss_warm = rss_mib();
    if (t >= next_progress_min * 60.0) {
      std::fprintf(stderr, "  [%d sim min: %ld moves, %ld collisions, %.0f s wall]\n", next_progress_min,
                   accepted_, collisions_ + collisions_with_faulted_,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
      ++next_progress_min;
    }
  }
  const long stopped_at_end = drain(t, end_s);
  Ending e;
  e.end_s = end_s;
  e.t_s = t_;
  e.warm_s = warm_s;
  e.rss_warm = rss_warm;
  e.stopped_at_end = stopped_at_end;
  e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  e.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  return report(e);
}

// No new moves, the faults lifted where a link still reaches the robot;
// what is still under way after kDrainS is ended by an operator stop.
// Returns how many moves that stop ended.
long Soak::drain(double t, double end_s) {
  lift_faults(t, true);
  while (tb_.busy() && t < end_s + kDrainS - 1e-9) step(t += cfg_.cycle_s);
  long stopped_at_end = 0;
  if (tb_.busy()) {
    for (const auto& r : robots_)
      if (r.pending && last_event_.count(r.id)) {
        const AgentEvent& e = last_event_[r.id];
        std::printf("  still under way after the drain: %s move %ld, last event at %.1f s: %s %s\n", r.id.c_str(),
                    r.pending, e.t_s, event_kind_name(e.kind), e.detail.c_str());
      }
    tb_.operator_stop("soak bench: end of the run");
    const long before = ended_;
    for (int i = 0; i < 40; ++i) step(t += cfg_.cycle_s);
    stopped_at_end = ended_ - before;
  }
  t_ = t;
  return stopped_at_end;
}

int Soak::report(const Ending& e) {
  const double t = e.t_s, end_s = e.end_s, warm_s = e.warm_s, rss_warm = e.rss_warm, wall_s = e.wall_s, cpu_s = e.cpu_s;
  const long stopped_at_end = e.stopped_at_end;
  const double rss_end = rss_mib();
  const double rss_growth_pct = rss_warm > 0 ? 100.0 * (rss_end - rss_warm) / rss_warm : 0.0;
  const long unended = accepted_ - ended_;
  long faults_injected = 0;
  for (const auto& [k, n] : faults_) faults_injected += n;

  const bool sift = opt_.pose_source == PoseSource::Sift;
  std::printf("soak: %d virtual robots, %.1f simulated min (+%.1f s drain), poses from %s\n", kRobots, opt_.minutes,
              t - end_s,
              sift ? "the SIFT tracker on rendered frames (full vision)"
                   : "the tracker's error model (--pose-source model: no rendering, no SIFT)");
  std::printf("  faults it can inject: severed_link held_wheels bump cliff low_battery covered_tag%s\n",
              sift ? " camera_unplugged" : " (camera_unplugged needs full vision)");
  std::printf("  faults injected: %ld:", faults_injected);
  for (const auto& [k, n] : faults_) std::printf(" %s %ld", k.c_str(), n);
  std::printf("\n  moves: %ld accepted, %ld refused", accepted_, refused_);
  for (const auto& [k, n] : refusals_) std::printf(" [%s: %ld]", k.c_str(), n);
  std::printf("\n  outcomes:");
  for (const auto& [k, n] : outcomes_) std::printf(" %s %ld", k.c_str(), n);
  std::printf("\n  ended by the operator stop at the end: %ld\n", stopped_at_end);
  std::printf("  poses reported: %ld over %ld cycles\n", poses_, cycles_);
  std::printf("  runaway robots stopped by a wall: %ld\n", runaway_at_wall_);
  std::printf("  RSS (anonymous, free memory trimmed first): %.1f MiB after warm-up (%.0f s), %.1f MiB at the end\n", rss_warm, warm_s, rss_end);
  std::printf("  [%.1f s wall, %.1f s CPU]\n", wall_s, cpu_s);

  struct Check {
    const char* what;
    bool ok;
    std::string figure;
  };
  const std::vector<Check> checks = {
      {"collisions between robots under control", collisions_ == 0, std::to_string(collisions_)},
      {"robots under control out of the arena or against its wall", left_arena_ == 0, std::to_string(left_arena_)},
      {"accepted moves without an outcome", unended == 0, std::to_string(unended)},
      {"outcomes without a reason", no_reason_ == 0, std::to_string(no_reason_)},
      {"outcomes for no accepted move, or twice for one", unknown_outcomes_ + duplicate_outcomes_ == 0,
       std::to_string(unknown_outcomes_) + " + " + std::to_string(duplicate_outcomes_)},
      {"RSS growth after warm-up under 5 %", rss_growth_pct < kMaxRssGrowthPct,
       std::to_string(rss_growth_pct) + " %"},
  };
  bool ok = accepted_ > 0;
  std::printf("  collisions involving a robot out of control: %ld (goal 0: the others keep away from it)\n",
              collisions_with_faulted_);
  for (const Check& c : checks) {
    std::printf("  %-4s %s: %s\n", c.ok ? "ok" : "FAIL", c.what, c.figure.c_str());
    ok = ok && c.ok;
  }
  if (accepted_ == 0) std::printf("  FAIL no move was accepted\n");

  if (!opt_.json.empty() && !write_json(rss_growth_pct, unended, faults_injected, wall_s, cpu_s)) return 1;
  return ok ? 0 : 1;
}

bool Soak::write_json(double rss_growth_pct, long unended, long faults_injected, double wall_s, double cpu_s) const {
  const bool sift = opt_.pose_source == PoseSource::Sift;
  nlohmann::json j = {{"sim_min", opt_.minutes},
                      {"robots", kRobots},
                      {"pose_source", sift ? "sift" : "model"},
                      {"moves", accepted_},
                      {"refused", refused_},
                      {"faults_injected", faults_injected},
                      {"faults", faults_},
                      {"outcomes", outcomes_},
                      {"collisions", collisions_},
                      {"collisions_with_faulted", collisions_with_faulted_},
                      {"left_arena", left_arena_},
                      {"unended", unended},
                      {"lost_reports", unknown_outcomes_ + duplicate_outcomes_ + no_reason_},
                      {"rss_growth_pct", rss_growth_pct},
                      {"wall_s", wall_s},
                      {"cpu_s", cpu_s}};
  std::ofstream out(opt_.json);
  out << j.dump(2) << "\n";
  if (!out) {
    std::fprintf(stderr, "mint-bench-soak: cannot write %s\n", opt_.json.c_str());
    return false;
  }
  return true;
}

// The thesis arena under six cameras (as the navigation benchmark), 12
// robots on a 4 x 3 grid facing random ways.
TestbedConfig soak_testbed(const Options& o) {
  TestbedConfig cfg = make_testbed(kScenarioArenaW, kScenarioArenaH, 3, 2, 90.0, o.seed);
  cfg.pose_source = o.pose_source;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> heading(-kPi, kPi);
  for (int i = 0; i < kRobots; ++i)
    add_robot(cfg, {18 + 36.0 * (i % 4), 20 + 40.0 * (i / 4), heading(rng)}, i % 2 ? "oi" : "sci");
  return cfg;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    Soak soak(o, soak_testbed(o));
    return soak.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mint-bench-soak: %s\n", e.what());
    return 1;
  }
}
