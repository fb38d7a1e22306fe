// Cavitation: the pressure floor on its own, by hand arithmetic, and in the core against the same core without it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "Cavitation.hpp"
#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

TEST(Cavitation, BelowTheFloorTheRestBecomesVapourAndIsFilledFirst) {
    Cavitation c;
    std::vector<double> p{-150.0, -80.0, 20.0};
    EXPECT_EQ(c.apply(-100.0, p), 1);
    EXPECT_EQ(p, (std::vector<double>{-100.0, -80.0, 20.0}));
    EXPECT_EQ(c.vapour, (std::vector<double>{50.0, 0.0, 0.0}));
    p[0] -= 30.0;  // more dilation: more vapour
    EXPECT_EQ(c.apply(-100.0, p), 1);
    EXPECT_EQ(p[0], -100.0);
    EXPECT_EQ(c.vapour[0], 80.0);
    p[0] += 60.0;  // compression fills vapour before the pressure rises
    EXPECT_EQ(c.apply(-100.0, p), 1);
    EXPECT_EQ(p[0], -100.0);
    EXPECT_EQ(c.vapour[0], 20.0);
    p[0] += 25.0;  // the vapour gone, the rest raises the pressure
    EXPECT_EQ(c.apply(-100.0, p), 0);
    EXPECT_EQ(p[0], -95.0);
    EXPECT_EQ(c.vapour[0], 0.0);
}

namespace {
// The box scene scaled about its centre by (1 + eps) on every axis, balls and walls.
void scaled(const BoxScene& s, double eps, std::vector<Vec3>& pos, std::vector<Vec3>& wallPos) {
    const Vec3 c = 0.5 * (s.lo + s.hi);
    pos = s.packing.positions;
    for (auto& x : pos) x = c + (1 + eps) * (x - c);
    wallPos = wallPositions(s.walls);
    for (auto& x : wallPos) x = c + (1 + eps) * (x - c);
}

FluidCore sealedCore(const BoxScene& s, double floor) {
    Parameters p = paperParameters();
    p.darcy = false;
    p.minimumPressure = floor;
    return coreOn(s, p);
}
}  // namespace

// Dilated past the floor and compressed back, a sealed sphere's fluid ends where it would have without the floor:
// the vapour kept the fluid's volume. At the floor every ball sees a uniform pressure and every wall floor x area.
TEST(Cavitation, TheVapourKeepsTheFluidsVolumeThroughDilationAndBack) {
    const BoxScene s = boxScene(400, 0.005, 0.58, Vec3(1, 1, 1), 21);
    const double floor = -5e3;  // a dilation of 1e-3 per axis is about -19 kPa at the paper's modulus
    FluidCore free = sealedCore(s, -std::numeric_limits<double>::infinity()), capped = sealedCore(s, floor);
    std::vector<Vec3> pos, wallPos;
    for (double eps : {5e-4, 1e-3}) {
        scaled(s, eps, pos, wallPos);
        free.step(pos, wallPos, 1e-5);
        capped.step(pos, wallPos, 1e-5);
    }
    long below = 0;
    for (size_t a = 0; a < pos.size(); ++a) {
        const double u = free.pressures()[a];
        if (u < floor) {
            ++below;
            EXPECT_EQ(capped.pressures()[a], floor);
            EXPECT_NEAR(capped.vapour()[a], floor - u, 1e-9 * std::abs(u));
        } else {
            EXPECT_NEAR(capped.pressures()[a], u, 1e-9 * std::abs(u));
        }
    }
    EXPECT_EQ(below, long(pos.size()));  // an affine dilation strains every sphere alike
    EXPECT_EQ(capped.diagnostics().cavitatedSpheres, below);
    const double side = s.hi[0] * (1 + 1e-3);  // the +z wall's face, the box scaled about its centre
    EXPECT_NEAR(capped.wallForces()[5].dot(capped.walls()[5].normal), -floor * side * side,
                1e-6 * std::abs(floor) * side * side)
        << "a wall of a cell at the floor takes floor x its area (pulled in by the suction)";
    for (double eps : {5e-4, 0.0}) {
        scaled(s, eps, pos, wallPos);
        free.step(pos, wallPos, 1e-5);
        capped.step(pos, wallPos, 1e-5);
    }
    double scale = 0;
    for (double u : free.pressures()) scale = std::max(scale, std::abs(u));
    for (size_t a = 0; a < pos.size(); ++a) EXPECT_NEAR(capped.pressures()[a], free.pressures()[a], 1e-9 * scale + 1e-9);
    EXPECT_EQ(capped.diagnostics().cavitatedSpheres, 0);
}

TEST(Cavitation, TheFloorIsAnExcessPressureAtOrBelowZero) {
    Parameters p;
    p.minimumPressure = 1.0;
    EXPECT_THROW(p.validate(), std::invalid_argument);
    p.minimumPressure = std::nan("");
    EXPECT_THROW(p.validate(), std::invalid_argument);
    p.minimumPressure = -1e5;
    EXPECT_NO_THROW(p.validate());
    EXPECT_TRUE(p.cavitates());
    EXPECT_FALSE(Parameters().cavitates());
}
