// Each ball's displacement relative to its sphere's members (RelativeMotion.hpp): zero for any affine motion,
// sparse spheres included, and a ball moved alone at the centre of a symmetric cage moves by all of it.
#include <gtest/gtest.h>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
double largestNorm(const std::vector<Vec3>& v) {
    double m = 0;
    for (const auto& x : v) m = std::max(m, x.norm());
    return m;
}
}  // namespace

// A graded packing (radii 0.5-1.5 x the mean, each sphere 2 R of its own ball: fine balls' spheres are sparse,
// some with members that do not span 3D) moved by a displacement gradient with stretch, shear and rotation, and a
// translation: no ball moves against the grains around it. Without the members' gradient (their mean
// displacement alone), or with none where they do not span 3D, this fails: the gradient times the ball's offset
// from its members' centroid is left.
TEST(RelativeMotion, AnAffineMotionMovesNoBallAgainstItsNeighbours) {
    const double r = 0.005;
    const BoxScene s = boxScene(600, r, 0.55, Vec3(1, 1, 1), 11, 0.5);
    Parameters p = paperParameters();
    p.darcy = false;
    p.sphereRadius = SphereRadiusRule::Ball;
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls({});
    core.step(s.packing.positions, {}, 0.0);
    Mat3 g;
    g << 2e-4, 5e-4, -1e-4,  //
        -3e-4, -1e-4, 2e-4,  //
        4e-4, 1e-4, 3e-4;
    const Vec3 shift(1e-5, -2e-5, 3e-6), centre = 0.5 * (s.lo + s.hi);
    std::vector<Vec3> moved = s.packing.positions, disp;
    for (auto& x : moved) {
        disp.push_back(g * (x - centre) + shift);
        x += disp.back();
    }
    core.step(moved, {}, 1e-5);
    ASSERT_GT(core.diagnostics().sparseSpheres, 0);
    const std::vector<Vec3> rel = core.relativeMotion().displacement;
    ASSERT_EQ(rel.size(), moved.size());
    EXPECT_LT(largestNorm(rel), 1e-9 * largestNorm(disp));
}

// The central ball of a cubic lattice of touching equal balls moved alone by d: its 18 members (the face and
// edge neighbours) lie symmetrically about it, so their centroid is its own position and the gradient term
// vanishes whatever the fit; the members stand still, so it moves by d relative to them. A ball whose sphere
// and links do not reach the moved ball moves by nothing. The reach of the centre's reference is 2; a corner
// ball's, whose members lie to one side of it, is more.
TEST(RelativeMotion, ABallMovedAloneInASymmetricCageMovesByAllOfItsDisplacement) {
    const double r = 0.01;
    const RattlerLattice lattice = rattlerLattice(r, r);
    Parameters p = paperParameters();
    p.darcy = false;
    p.sphereRadius = SphereRadiusRule::Ball;
    FluidCore core(p);
    core.setBalls(lattice.pos, lattice.radius);
    core.setWalls({});
    core.step(lattice.pos, {}, 0.0);
    const Vec3 d = Vec3(0.3, -0.2, 0.1) * (0.01 * r);
    std::vector<Vec3> moved = lattice.pos;
    moved[lattice.centre] += d;
    core.step(moved, {}, 1e-5);
    const RelativeMotion motion = core.relativeMotion();
    const std::vector<Vec3>& rel = motion.displacement;
    EXPECT_LT((rel[lattice.centre] - d).norm(), 1e-9 * d.norm());
    // its reference is the plain mean of its members (weights 1/18 each): reach 1 + 1
    EXPECT_NEAR(motion.reach[lattice.centre], 2.0, 1e-12);
    // a corner ball's members (3 face, 3 edge neighbours) lie to one side: its reference leans on the far ones
    EXPECT_GT(motion.reach[0], 2.5);
    long far = 0;
    for (size_t i = 0; i < rel.size(); ++i) {
        if ((lattice.pos[i] - lattice.pos[lattice.centre]).norm() < 3.5 * r) continue;  // (a sphere reaches 3 r)
        ++far;
        EXPECT_EQ(rel[i].norm(), 0.0) << i;
    }
    EXPECT_GT(far, 100);
}

TEST(RelativeMotion, IsRefusedBeforeAnUpdate) {
    const RattlerLattice lattice = rattlerLattice(0.01, 0.01);
    FluidCore core(paperParameters());
    core.setBalls(lattice.pos, lattice.radius);
    core.setWalls({});
    EXPECT_THROW(core.relativeMotion().displacement, std::logic_error);
}
