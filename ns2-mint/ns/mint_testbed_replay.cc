// The commands behind mint-replay (tcl/mint-replay.tcl) and the rebuild
// they need before the first move (a fitted scale, staged start poses).
#include <cmath>
#include <fstream>

#include "mobility-agent/agent_factory.hpp"
#include "ns2-mint/fit.hpp"
#include "ns2-mint/move_arguments.hpp"
#include "ns2-mint/ns/mint_testbed.hpp"

namespace mint::ns2 {

void MintTestbed::rebuild(mint::agent::TestbedConfig config) {
  if (!session_->untouched())
    throw ArgumentError("the testbed has moved robots already: fit and stage before any move");
  const auto bindings = session_->robots_by_node();
  const auto scripts = session_->arrival_scripts();
  auto agent =
      mint::agent::make_agent(config, real_time_ ? mint::agent::TestbedTime::Wall : mint::agent::TestbedTime::Virtual);
  if (watched_fd_ >= 0) Tcl_DeleteFileHandler(watched_fd_);
  watched_fd_ = -1;
  session_.reset();
  const int ready_fd = agent->reports_ready_fd();
  session_ = std::make_unique<Session>(std::move(config), std::move(agent), std::make_unique<std::ofstream>(log_path_),
                                       log_path_);
  if (real_time_ && ready_fd >= 0) watch_reports(ready_fd);
  const double now = Scheduler::instance().clock();
  for (const auto& [node, robot] : bindings) {
    const auto update = session_->attach(node, robot, now);
    nodes_.at(node)->set_tracked_position(update.x_m, update.y_m, update.heading_rad, 0.0, 0.0, session_->cycle_s());
  }
  for (const auto& [node, script] : scripts) session_->on_arrival(node, script);
  for (const auto& [type, fields] : early_notes_) session_->note(type, fields, now);
}

void MintTestbed::note(const std::string& type, const nlohmann::json& fields) {
  if (session_->untouched()) early_notes_.push_back({type, fields});
  session_->note(type, fields, Scheduler::instance().clock());
}

std::string MintTestbed::replay_fit(const mint::Point2& lo, const mint::Point2& hi) {
  mint::agent::TestbedConfig config = session_->testbed();
  config.scale = fit_scale(config, lo, hi);
  const std::string said = describe_fit(config.scale, lo, hi, reachable_rect(config));
  rebuild(config);
  note("fit", {{"field_m", {lo.x, lo.y, hi.x, hi.y}},
               {"sim_m_per_arena_in", config.scale.sim_m_per_arena_in},
               {"origin_sim_m", {config.scale.origin_sim_m.x, config.scale.origin_sim_m.y}},
               {"detail", said}});
  return said;
}

std::string MintTestbed::replay_stage(bool place, const std::vector<std::string>& list) {
  if (list.size() % 3 != 0) throw ArgumentError("staging wants node x y triples");
  std::vector<std::pair<std::string, mint::Point2>> wanted;
  for (size_t i = 0; i < list.size(); i += 3) {
    const int node = static_cast<int>(parse_number(list[i], "node"));
    wanted.push_back({session_->robot_of(node),
                      session_->map().to_arena({parse_number(list[i + 1], "x"), parse_number(list[i + 2], "y")})});
  }
  std::vector<mint::Point2> others;  // robots that keep their places
  for (const auto& r : session_->testbed().robots) {
    bool moved = false;
    for (const auto& w : wanted) moved = moved || w.first == r.id;
    if (!moved) others.push_back({r.start.x, r.start.y});
  }
  const auto placed = place_robots(session_->testbed(), wanted, others, staging_separation_in());
  mint::agent::TestbedConfig config = session_->testbed();
  std::string out;
  for (const auto& p : placed) {
    const mint::Point2 sim = session_->map().to_sim(p.placed_in);
    out += p.robot + " " + std::to_string(sim.x) + " " + std::to_string(sim.y) + " " +
           std::to_string(session_->map().length_to_sim(p.moved_in())) + " ";
    for (auto& r : config.robots)
      if (r.id == p.robot) r.start = {p.placed_in.x, p.placed_in.y, r.start.theta};
  }
  if (place) {
    for (const auto& r : config.robots)
      if (r.link != testbed::LinkKind::Virtual || !r.noded.empty() || config.agent != testbed::AgentKind::Embedded)
        throw ArgumentError("robot " + r.id + " is not an embedded virtual robot: it cannot be placed, only driven");
    rebuild(config);
  }
  return out;
}

// The commands behind mint-replay (tcl/mint-replay.tcl).
int MintTestbed::replay_command(const std::string& cmd, int argc, const char* const* argv) {
  Tcl& tcl = Tcl::instance();
  const double now = Scheduler::instance().clock();
  const auto number = [&](int i, const char* what) { return parse_number(argv[i], what); };
  const auto result = [&](const std::string& text) {
    Tcl_SetObjResult(tcl.interp(), Tcl_NewStringObj(text.c_str(), -1));
    return TCL_OK;
  };
  if (cmd == "replay-fit" && argc == 6)  // replay-fit XLO YLO XHI YHI: returns the mapping said
    return result(replay_fit({number(2, "field x min"), number(3, "field y min")},
                             {number(4, "field x max"), number(5, "field y max")}));
  if (cmd == "replay-stage" && argc == 4) {  // replay-stage place|plan {node x y ...}: "robot x y moved_m" each
    int count = 0;
    const char** items = nullptr;
    if (Tcl_SplitList(tcl.interp(), argv[3], &count, &items) != TCL_OK) return TCL_ERROR;
    const std::vector<std::string> list(items, items + count);
    Tcl_Free(reinterpret_cast<char*>(items));
    return result(replay_stage(std::string(argv[2]) == "place", list));
  }
  if (cmd == "replay-reachable" && argc == 4) {  // replay-reachable X Y: "x_m y_m moved_m", the nearest reachable point
    const auto& map = session_->map();
    const mint::Point2 want = map.to_arena({number(2, "x"), number(3, "y")});
    const mint::Point2 sim = map.to_sim(nearest_reachable(session_->testbed(), want));
    return result(std::to_string(sim.x) + " " + std::to_string(sim.y) + " " +
                  std::to_string(std::hypot(sim.x - number(2, "x"), sim.y - number(3, "y"))));
  }
  if (cmd == "replay-speed-limits" && argc == 3) {
    const auto [lo, hi] = session_->speed_limits_m_s(mobile_node(argv[2])->nodeid());
    return result(std::to_string(lo) + " " + std::to_string(hi));
  }
  if (cmd == "replay-initial" && argc == 5) {  // replay-initial NODE X Y
    session_->fidelity().set_initial(mobile_node(argv[2])->nodeid(), now, {number(3, "x"), number(4, "y")});
    return TCL_OK;
  }
  if (cmd == "replay-leg" && argc == 8) {  // replay-leg NODE X Y SPEED SLOW ID: the leg starting now
    const int node = mobile_node(argv[2])->nodeid();
    const mint::Point2 target{number(3, "x"), number(4, "y")};
    const double speed = number(5, "speed");
    session_->fidelity().add_leg(node, now, target, speed, std::string(argv[6]) == "1");
    const mint::Point2 from = session_->fidelity().intended(node, now);
    const long id = static_cast<long>(number(7, "request id"));
    if (id > 0 && speed > 0) session_->fidelity().expect(id, node, now + mint::distance(from, target) / speed);
    return TCL_OK;
  }
  if (cmd == "replay-refused" && argc == 4) {  // replay-refused NODE WHY
    session_->replay_refused(mobile_node(argv[2])->nodeid(), now, argv[3]);
    return TCL_OK;
  }
  if (cmd == "replay-note" && argc == 4) {  // replay-note TYPE JSON-OBJECT
    note(argv[2], nlohmann::json::parse(argv[3]));
    return TCL_OK;
  }
  if (cmd == "replay-outcome" && argc == 3)  // "" while the move is under way
    return result(session_->outcome_of(static_cast<long>(number(2, "request id"))));
  if (cmd == "replay-fidelity" && argc == 2) return result(session_->finish_fidelity(now));
  return fail("mint-replay", "bad internal call \"" + cmd + "\" with " + std::to_string(argc - 2) + " arguments");
}

}  // namespace mint::ns2
