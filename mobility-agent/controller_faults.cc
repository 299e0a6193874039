#include "mobility-agent/controller_faults.hpp"

#include <cmath>
#include <stdexcept>

#include "mobility-agent/controller_detail.hpp"

namespace mint::agent {

using detail::fmt;

RepeatedFaults::RepeatedFaults(double reminder_s) : reminder_s_(reminder_s) {
  if (!(reminder_s > 0) || !std::isfinite(reminder_s))
    throw std::invalid_argument("repeated faults: reminder period must be > 0 s, got " + fmt(reminder_s));
}

void RepeatedFaults::recurred(double t_s, const std::string& key, const std::string& detail, double end_after_s,
                              std::vector<AgentEvent>& events) {
  auto [it, started] = open_.try_emplace(key);
  Open& o = it->second;
  o.detail = detail;
  o.last_s = t_s;
  o.end_after_s = end_after_s;
  ++o.cycles;
  if (started) {
    o.since_s = o.reported_s = t_s;
    events.push_back({t_s, "", EventKind::Fault, detail});
    return;
  }
  ++o.unreported;
  if (t_s - o.reported_s < reminder_s_ - 1e-9) return;
  events.push_back({t_s, "", EventKind::Fault,
                    detail + " (still failing: " + std::to_string(o.unreported) + " more times in the last " +
                        fmt(t_s - o.reported_s, 1) + " s, since t=" + fmt(o.since_s) + " s)"});
  o.reported_s = t_s;
  o.unreported = 0;
}

void RepeatedFaults::end_cycle(double t_s, std::vector<AgentEvent>& events) {
  for (auto it = open_.begin(); it != open_.end();) {
    const Open& o = it->second;
    // Recurred this cycle, or still within its quiet period.
    if (o.last_s >= t_s - 1e-9 || t_s - o.last_s < o.end_after_s - 1e-9) {
      ++it;
      continue;
    }
    events.push_back(
        {t_s, "", EventKind::Camera,
         "ended after " + std::to_string(o.cycles) + " cycles over " + fmt(o.last_s - o.since_s) + " s: " + o.detail});
    it = open_.erase(it);
  }
}

}  // namespace mint::agent
