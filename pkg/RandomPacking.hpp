// Random packings without a DEM run, for tests and benchmarks of the core: balls dropped at random in a box,
// then pushed apart pair by pair (and off the walls) until their overlaps are small. Reproducible from a seed.
#pragma once
#include <cstdint>
#include <vector>

#include "Types.hpp"

namespace msflow {

struct Packing {
    std::vector<Vec3> positions;
    std::vector<double> radii;
    double maxOverlap = 0;  // largest remaining overlap, relative to the mean radius
};

// n balls of radius r (x (1 +- spread), uniform) in the box [lo, hi]. Solid fractions up to ~0.6 relax to
// overlaps below a few per cent of r.
Packing relaxedPacking(Index n, const Vec3& lo, const Vec3& hi, double radius, double spread, std::uint64_t seed,
                       int iterations = 1000);

}  // namespace msflow
