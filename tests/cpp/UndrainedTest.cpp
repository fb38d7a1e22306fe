// Undrained pressure term: an isotropic compression raises every sphere's pressure by Ew x its volumetric strain,
// the log of its volume ratio.
#include <gtest/gtest.h>

#include <cmath>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
// Scales the scene about the box centre by (1 - eps) on every axis: every volume, the box's and each
// measurement sphere's member set's, changes by (1 - eps)^3, a volumetric strain of 3 log(1 - eps).
void compress(const BoxScene& s, double eps, std::vector<Vec3>& pos, std::vector<Vec3>& wallPos) {
    const Vec3 c = 0.5 * (s.lo + s.hi);
    pos = s.packing.positions;
    for (auto& x : pos) x = c + (1 - eps) * (x - c);
    wallPos = wallPositions(s.walls);
    for (auto& x : wallPos) x = c + (1 - eps) * (x - c);
}
}  // namespace

class UndrainedCompression : public ::testing::TestWithParam<bool> {};

TEST_P(UndrainedCompression, PressureRiseIsFluidModulusTimesVolumetricStrain) {
    const BoxScene s = boxScene(500, 0.005, 0.58, Vec3(1, 1, 1), 11);
    Parameters p = paperParameters();
    p.darcy = GetParam();
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    const double eps = 1e-4;
    std::vector<Vec3> pos, wallPos;
    compress(s, eps, pos, wallPos);
    core.step(pos, wallPos, 1e-5);
    const double expected = -p.fluidModulus * 3 * std::log1p(-eps);
    double worst = 0;
    for (size_t a = 0; a < pos.size(); ++a) {
        ASSERT_FALSE(core.degenerate()[a]);
        worst = std::max(worst, std::abs(core.pressures()[a] - expected) / expected);
    }
    EXPECT_LT(worst, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutDarcy, UndrainedCompression, ::testing::Values(false, true));

TEST(Undrained, PorosityLawDividesTheModulusByTheSpherePorosity) {
    const BoxScene s = boxScene(400, 0.005, 0.58, Vec3(1, 1, 1), 12);
    Parameters p = paperParameters();
    p.darcy = false;
    p.pressureLaw = PressureLawKind::Porosity;
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    const double eps = 1e-4;
    std::vector<Vec3> pos, wallPos;
    compress(s, eps, pos, wallPos);
    core.step(pos, wallPos, 0);
    double meanPorosity = 0;
    for (size_t a = 0; a < pos.size(); ++a) {
        const double n = 1 - core.solidFractions()[a];
        const double expected = -p.fluidModulus / n * 3 * std::log1p(-eps);
        EXPECT_NEAR(core.pressures()[a], expected, 1e-8 * expected);
        meanPorosity += n / double(pos.size());
    }
    // The spheres' porosity estimate agrees with the box's own (lens volumes against the known solid fraction).
    EXPECT_NEAR(meanPorosity, 1 - 0.58, 0.05);
}

TEST(Undrained, ExpansionLowersThePressure) {
    const BoxScene s = boxScene(300, 0.005, 0.58, Vec3(1, 1, 1), 13);
    FluidCore core(paperParameters());
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    std::vector<Vec3> pos, wallPos;
    compress(s, -1e-4, pos, wallPos);
    core.step(pos, wallPos, 1e-5);
    for (double u : core.pressures()) EXPECT_LT(u, 0);
}
