#include "roomba/watchdog.hpp"

#include <chrono>
#include <stdexcept>

namespace mint::roomba {

DriverWatchdog::DriverWatchdog(Driver& driver, double check_period_s) : driver_(driver), period_s_(check_period_s) {
  if (!(check_period_s > 0)) throw std::invalid_argument("driver watchdog: check period must be > 0");
  thread_ = std::thread([this] { run(); });
}

DriverWatchdog::~DriverWatchdog() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

int DriverWatchdog::trips() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return trips_;
}

void DriverWatchdog::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, std::chrono::duration<double>(period_s_), [this] { return stop_; })) {
    lock.unlock();
    const bool tripped = driver_.check_watchdog();
    lock.lock();
    if (tripped) ++trips_;
  }
}

}  // namespace mint::roomba
