// Scenes shared by the core tests: random packings in boxes closed by six planes.
#pragma once
#include <random>
#include <vector>

#include "FluidCore.hpp"
#include "RandomPacking.hpp"

namespace msflow::test {

// Six planes bounding [lo, hi], normals into the box, body positions on the planes (order -x +x -y +y -z +z).
inline std::vector<Wall> boxWalls(const Vec3& lo, const Vec3& hi) {
    std::vector<Wall> w;
    for (int axis = 0; axis < 3; ++axis) {
        w.push_back(makePlane(lo, Vec3::Unit(axis)));
        w.push_back(makePlane(hi, -Vec3::Unit(axis)));
    }
    return w;
}

inline std::vector<Vec3> wallPositions(const std::vector<Wall>& walls) {
    std::vector<Vec3> p;
    for (const auto& w : walls) p.push_back(w.position);
    return p;
}

// A packing of n balls of radius r at solid fraction phi in a box of aspect (ax, ay, az).
struct BoxScene {
    Packing packing;
    Vec3 lo, hi;
    std::vector<Wall> walls;
};

inline BoxScene boxScene(Index n, double r, double phi, const Vec3& aspect, std::uint64_t seed, double spread = 0.0) {
    const double volume = double(n) * sphereVolume(r) / phi;
    const double scale = std::cbrt(volume / (aspect[0] * aspect[1] * aspect[2]));
    BoxScene s;
    s.lo = Vec3::Zero();
    s.hi = scale * aspect;
    s.packing = relaxedPacking(n, s.lo, s.hi, r, spread, seed);
    s.walls = boxWalls(s.lo, s.hi);
    return s;
}

// Random points (not a packing) in the unit cube.
// A rattler of a graded packing: a 7 x 7 x 7 cubic lattice of balls of radius r at spacing 2 r whose central
// ball (index centre) has radius fine.
struct RattlerLattice {
    std::vector<Vec3> pos;
    std::vector<double> radius;
    Index centre = -1;
};

inline RattlerLattice rattlerLattice(double r, double fine) {
    RattlerLattice L;
    for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j)
            for (int k = 0; k < 7; ++k) {
                const bool middle = i == 3 && j == 3 && k == 3;
                if (middle) L.centre = Index(L.pos.size());
                L.pos.push_back(2 * r * Vec3(i, j, k));
                L.radius.push_back(middle ? fine : r);
            }
    return L;
}

inline std::vector<Vec3> randomCloud(Index n, std::uint64_t seed) {
    std::mt19937_64 gen(seed);
    std::vector<Vec3> p(n);
    for (auto& x : p)
        for (int k = 0; k < 3; ++k) x[k] = double(gen() >> 11) / double(1ull << 53);
    return p;
}

// A core with parameters p on the scene's balls and walls.
inline FluidCore coreOn(const BoxScene& s, const Parameters& p) {
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    return core;
}

inline Parameters paperParameters() {
    Parameters p;
    p.fluidModulus = kPaperFluidModulus;
    p.permeability = kPaperPermeability;
    return p;
}

}  // namespace msflow::test
