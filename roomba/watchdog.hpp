#pragma once
// Real time only: a thread that stops the robot when the owner's loop stops
// calling Driver::poll() (a hung planner, a blocked socket), instead of
// waiting for the next poll() to notice. Checks every `check_period_s` on
// the wall clock. Never use it with a VirtualClock: there a stalled owner
// stalls simulated time too, and poll() makes the same check.
#include <condition_variable>
#include <mutex>
#include <thread>

#include "roomba/driver.hpp"

namespace mint::roomba {

class DriverWatchdog {
 public:
  // `driver` must outlive the watchdog.
  explicit DriverWatchdog(Driver& driver, double check_period_s = 0.05);
  ~DriverWatchdog();  // stops and joins the thread
  DriverWatchdog(const DriverWatchdog&) = delete;
  DriverWatchdog& operator=(const DriverWatchdog&) = delete;

  // Times the watchdog stopped the robot.
  int trips() const;

 private:
  void run();
  Driver& driver_;
  double period_s_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  int trips_ = 0;
  std::thread thread_;
};

}  // namespace mint::roomba
