#pragma once
// What the controller's files (controller.cc, controller_submit.cc,
// controller_cycle.cc, controller_runaway.cc, controller_faults.cc) share: how they spell numbers, points and the
// battery in the events and reasons they report.
#include <string>

#include "mint/geometry.hpp"
#include "roomba/robot_port.hpp"

namespace mint::agent::detail {

std::string fmt(double v, int precision = 2);
// "(x, y) in", to two decimals.
std::string at(const Point2& p);
// "charge of capacity mAh, percent %".
std::string battery_text(const roomba::BatteryLevel& b);

}  // namespace mint::agent::detail
