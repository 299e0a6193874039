#pragma once
// The Roomba's wheel separation, stated once: the driver's odometry, the
// virtual Roomba, the planner's turn timing, the controller's speed limit
// and the kinematic model all read it from here (common/, because the
// planner sits beside roomba/, not above it).
namespace mint::roomba_geometry {

inline constexpr double kSciWheelbaseMm = 258.0;  // Roomba 400 series (SCI spec)
inline constexpr double kOiWheelbaseMm = 235.0;   // Roomba 500 / Create (OI spec)

}  // namespace mint::roomba_geometry
