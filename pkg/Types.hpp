// Basic types of the msflow core. The core knows nothing of YADE or Python: arrays in, forces out.
#pragma once
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

namespace msflow {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::ptrdiff_t;

constexpr double pi = 3.14159265358979323846;

inline double sphereVolume(double radius) { return 4.0 / 3.0 * pi * radius * radius * radius; }

}  // namespace msflow
