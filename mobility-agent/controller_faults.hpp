#pragma once
// Faults that recur every cycle while a condition lasts (tracking that fails
// because no camera answers, a camera server that does not reply): said when
// they start, then at most every reminder_s with how often they recurred
// meanwhile, and once when they have stopped recurring. Without it a lone
// failed camera put 20 "tracking failed" lines a second into mint.jsonl.
#include <map>
#include <string>
#include <vector>

#include "mobility-agent/agent.hpp"

namespace mint::agent {

class RepeatedFaults {
 public:
  // Throws std::invalid_argument for a reminder period that is not > 0.
  explicit RepeatedFaults(double reminder_s = 10.0);

  // The condition `key` (e.g. "tracking", "camera 'cam0'") recurred at t_s
  // with this `detail`: a "fault" event in `events` when it starts or its
  // reminder is due, nothing otherwise. It counts as ended once it has not
  // recurred for `end_after_s` (0: the first cycle without it).
  void recurred(double t_s, const std::string& key, const std::string& detail, double end_after_s,
                std::vector<AgentEvent>& events);
  // At the end of each cycle at t_s: one "camera" event ("ended after N
  // cycles over S s: DETAIL") per condition that stopped recurring.
  void end_cycle(double t_s, std::vector<AgentEvent>& events);

  size_t open() const { return open_.size(); }

 private:
  struct Open {
    std::string detail;  // the latest
    double since_s = 0.0, last_s = 0.0, reported_s = 0.0, end_after_s = 0.0;
    long cycles = 0, unreported = 0;
  };
  double reminder_s_;
  std::map<std::string, Open> open_;
};

}  // namespace mint::agent
