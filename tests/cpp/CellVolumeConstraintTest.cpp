// The cell-volume constraint on its own, against hand arithmetic on a box whose volume is a product of extents.
#include <gtest/gtest.h>

#include <cmath>

#include "CellVolumeConstraint.hpp"
#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {

struct Box {
    std::vector<Wall> walls = boxWalls(Vec3::Zero(), Vec3(1.0, 2.0, 4.0));
    std::vector<Vec3> balls{Vec3(0.5, 1.0, 2.0), Vec3(0.4, 0.9, 1.0)};
    std::vector<double> radius{0.1, 0.2};
    double cubes = 0.001 + 0.008;
    std::vector<double> increment{-1e-3, 3e-3}, solid{0.6, 0.5}, pressure{100.0, 200.0};
    std::vector<Vec3> wallForce = std::vector<Vec3>(6, Vec3::Zero());
    // The top (+z) wall moves in by dz: the box's volume falls by 1 x 2 x dz.
    void pushTop(double dz) { walls[5].position[2] -= dz; }
    double apply(CellVolumeConstraint& c, const Parameters& p) {
        return c.apply(p, walls, balls, {}, radius, cubes, increment, solid, pressure, wallForce);
    }
};

}  // namespace

TEST(CellVolumeConstraint, TheFirstUpdateRecordsTheVolumeOnly) {
    Box b;
    CellVolumeConstraint c;
    EXPECT_EQ(b.apply(c, Parameters()), 0.0);
    EXPECT_DOUBLE_EQ(c.volume, 8.0);
    EXPECT_EQ(b.pressure, (std::vector<double>{100.0, 200.0}));
}

TEST(CellVolumeConstraint, PaperLawMovesTheVolumeWeightedMeanByEwTimesTheCellsStrain) {
    Box b;
    CellVolumeConstraint c;
    Parameters p;
    p.fluidModulus = 1e6;
    b.apply(c, p);
    b.pushTop(0.04);  // dV/V = -0.08 / 8 = -1e-2
    const double shift = b.apply(c, p);
    const double meanStrain = (0.001 * -1e-3 + 0.008 * 3e-3) / b.cubes;
    EXPECT_NEAR(shift, -1e6 * (-1e-2 - meanStrain), 1e-6);
    EXPECT_NEAR(b.pressure[0], 100.0 + shift, 1e-9);
    EXPECT_NEAR(b.pressure[1], 200.0 + shift, 1e-9);
    // each closed wall takes shift x its face, pushed outwards (against its inward normal)
    EXPECT_NEAR(b.wallForce[5][2], shift * 1.0 * 2.0, 1e-6);
    EXPECT_NEAR(b.wallForce[0][0], -shift * 2.0 * 3.96, 1e-6);
    EXPECT_DOUBLE_EQ(c.volume, 7.92);
}

TEST(CellVolumeConstraint, PorosityLawWeighsByPoreVolumeAndUsesTheCellsPorosity) {
    Box b;
    CellVolumeConstraint c;
    Parameters p;
    p.fluidModulus = 1e6;
    p.pressureLaw = PressureLawKind::Porosity;
    b.apply(c, p);
    b.pushTop(0.04);
    const double shift = b.apply(c, p);
    const double nCell = 1.0 - 4.0 / 3.0 * M_PI * b.cubes / 7.92;
    const double poreMean = (0.001 * -1e-3 + 0.008 * 3e-3) / (0.001 * 0.4 + 0.008 * 0.5);
    EXPECT_NEAR(shift, -1e6 * (-1e-2 / nCell - poreMean), 1e-6);
}

TEST(CellVolumeConstraint, ADrainedWallTakesNoShiftAndAnOpenCellNone) {
    Box b;
    b.walls[5].drained = true;
    CellVolumeConstraint c;
    b.apply(c, Parameters());
    b.pushTop(0.04);
    const double shift = b.apply(c, Parameters());
    EXPECT_NE(shift, 0.0);
    EXPECT_EQ(b.wallForce[5], Vec3::Zero());
    EXPECT_NE(b.wallForce[4], Vec3::Zero());

    Box open;
    open.walls.pop_back();  // no top: the cell is open, there is no volume to follow
    CellVolumeConstraint d;
    EXPECT_EQ(open.apply(d, Parameters()), 0.0);
    EXPECT_EQ(open.apply(d, Parameters()), 0.0);
    EXPECT_EQ(open.pressure, (std::vector<double>{100.0, 200.0}));
}

TEST(CellVolumeConstraint, TheCoreAppliesItWithTheConsistentForcesOnlyAndKeepsItsVolume) {
    BoxScene s = boxScene(200, 0.005, 0.55, Vec3(1, 1, 1), 3);
    for (ForceModel model : {ForceModel::Consistent, ForceModel::Paper}) {
        Parameters p = paperParameters();
        p.permeability = 0;
        p.forceModel = model;
        FluidCore core(p);
        core.setBalls(s.packing.positions, s.packing.radii);
        core.setWalls(s.walls);
        EXPECT_TRUE(std::isnan(core.cellVolume()));
        std::vector<Vec3> wallPos = wallPositions(s.walls);
        core.step(s.packing.positions, wallPos, 1e-5);
        wallPos[5][2] -= 1e-3 * s.hi[2];  // a 0.1 % axial compression, balls held
        core.step(s.packing.positions, wallPos, 1e-5);
        double mean = 0, weights = 0;
        for (size_t i = 0; i < s.packing.radii.size(); ++i) {
            const double w = std::pow(s.packing.radii[i], 3);
            mean += w * core.pressures()[i];
            weights += w;
        }
        mean /= weights;
        if (model == ForceModel::Consistent) {
            // the balls did not move: their strain is the walls' alone, and the mean is Ew x 0.1 %
            EXPECT_NEAR(mean, p.fluidModulus * 1e-3, 1e-6 * p.fluidModulus * 1e-3);
            EXPECT_NEAR(core.cellVolume(), s.hi.prod() * (1 - 1e-3), 1e-12 * s.hi.prod());
        } else {
            EXPECT_TRUE(std::isnan(core.cellVolume()));
        }
    }
    FluidCore core;
    EXPECT_THROW(core.setCellVolume(-1.0), std::invalid_argument);
}
