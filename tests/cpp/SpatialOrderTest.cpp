// The core keeps its balls in an order of its own, cell by cell in space (SpatialOrder.hpp), for the cache's
// sake. That layout must never show in a result: a core laid out in space and one that keeps the caller's order
// must agree to the last bit, in every stage and every variant (force models, pressure laws, gradings, wall
// images, a drained wall, cavitation, local and full rebuilds of the candidate lists), and in every output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {

struct Variant {
    const char* name;
    ForceModel force;
    PressureLawKind law;
    double spread;
    bool images;
    double floor;
};

void expectSame(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << what << " " << i;
}
void expectSame(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_EQ(a[i][c], b[i][c]) << what << " " << i;
}
template <class T>
void expectSameList(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
    ASSERT_TRUE(a == b) << what;
}

constexpr double kNone = -std::numeric_limits<double>::infinity();  // no pressure floor

class SpatialOrderTest : public ::testing::TestWithParam<Variant> {};

}  // namespace

TEST_P(SpatialOrderTest, TheLayoutChangesNoResultToTheLastBit) {
    const Variant v = GetParam();
    BoxScene s = boxScene(900, 0.005, 0.58, Vec3(1, 1, 1.5), 23, v.spread);
    // The caller's numbering at random places, as makeCloud's.
    std::vector<size_t> perm(s.packing.positions.size());
    for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), std::mt19937_64(3));
    std::vector<Vec3> pos(perm.size());
    std::vector<double> radius(perm.size());
    for (size_t i = 0; i < perm.size(); ++i) pos[i] = s.packing.positions[perm[i]], radius[i] = s.packing.radii[perm[i]];
    s.walls[5].drained = true;
    s.walls[5].drainedPressure = 300;
    Parameters params = paperParameters();
    params.forceModel = v.force;
    params.pressureLaw = v.law;
    params.wallImages = v.images;
    params.minimumPressure = v.floor;
    FluidCore spatial(params), plain(params);
    plain.setSpatialOrder(false);
    for (FluidCore* c : {&spatial, &plain}) {
        c->setBalls(pos, radius);
        c->setWalls(s.walls);
    }
    const Index n = Index(pos.size());
    Index moved = 0;
    for (Index i = 0; i < n; ++i) moved += spatial.layout().callerOf()[size_t(i)] != i;
    ASSERT_GT(moved, 9 * n / 10) << "the test needs a layout that differs from the caller's order";
    for (Index i = 0; i < n; ++i) ASSERT_EQ(plain.layout().callerOf()[size_t(i)], i);

    std::vector<Vec3> wallPos = wallPositions(s.walls);
    std::mt19937_64 gen(7);
    std::normal_distribution<double> noise(0, 2e-4 * 0.005);
    const Vec3 centre = 0.5 * (s.lo + s.hi);
    for (int update = 0; update < 10; ++update) {
        for (auto& x : pos) {
            x = centre + (1 - 3e-5) * (x - centre);
            for (int c = 0; c < 3; ++c) x[c] += noise(gen);
        }
        if (update == 3)  // a few fast balls: a local rebuild
            for (Index i = 0; i < 5; ++i) pos[size_t(17 * i)] += Vec3(0.6, -0.3, 0.2) * 0.005;
        if (update == 6)  // everyone moves past the skin: a full rebuild
            for (auto& x : pos) x += Vec3(0.3, 0.1, -0.2) * 0.005;
        for (auto& x : wallPos) x = centre + (1 - 3e-5) * (x - centre);
        spatial.step(pos, wallPos, 5e-5);
        plain.step(pos, wallPos, 5e-5);
        expectSame(spatial.pressures(), plain.pressures(), "pressure");
        expectSame(spatial.ballForces(), plain.ballForces(), "ball force");
        expectSame(spatial.wallForces(), plain.wallForces(), "wall force");
        expectSame(spatial.volumetricStrains(), plain.volumetricStrains(), "volumetric strain");
        expectSame(spatial.solidFractions(), plain.solidFractions(), "solid fraction");
        expectSame(spatial.vapour(), plain.vapour(), "vapour");
        expectSameList(spatial.sparse(), plain.sparse(), "sparse");
        if (!std::isnan(plain.cellVolume())) ASSERT_EQ(spatial.cellVolume(), plain.cellVolume());  // NaN: no constraint
        else ASSERT_TRUE(std::isnan(spatial.cellVolume()));
    }
    const Diagnostics& a = spatial.diagnostics();
    const Diagnostics& b = plain.diagnostics();
    EXPECT_EQ(a.membershipRebuilds, b.membershipRebuilds);
    EXPECT_EQ(a.membershipLocalRebuilds, b.membershipLocalRebuilds);
    EXPECT_GE(a.membershipRebuilds, 2);  // the first update's and the forced one
    EXPECT_GE(a.membershipLocalRebuilds, 1);
    EXPECT_EQ(a.substeps, b.substeps);
    EXPECT_EQ(a.disorderRatio, b.disorderRatio);
    EXPECT_EQ(a.networkCorrection, b.networkCorrection);
    if (std::isfinite(v.floor)) {
        EXPECT_GT(a.cavitatedSpheres, 0) << "the floor must act for the test to cover it";
    }
    EXPECT_EQ(a.cavitatedSpheres, b.cavitatedSpheres);
    EXPECT_EQ(spatial.criticalStep(), plain.criticalStep());
    EXPECT_EQ(spatial.fluidContent(), plain.fluidContent());
    std::vector<Vec3> probe(pos.size());
    for (auto& x : probe) x = Vec3(noise(gen), noise(gen), noise(gen));
    expectSame(spatial.fluidStiffnessProduct(probe), plain.fluidStiffnessProduct(probe), "fluid stiffness");
    expectSame(spatial.wallFluidStiffness(), plain.wallFluidStiffness(), "wall fluid stiffness");
    const SphereLinks la = spatial.links(), lb = plain.links();
    expectSameList(la.start, lb.start, "link starts");
    expectSameList(la.other, lb.other, "links");
    expectSame(la.distance, lb.distance, "link distances");
    expectSameList(la.member, lb.member, "members");
    expectSameList(la.wallStart, lb.wallStart, "wall starts");
    expectSameList(la.wall, lb.wall, "walls");
    expectSameList(la.mirrorBall, lb.mirrorBall, "mirror images");
    expectSameList(la.mirrorMask, lb.mirrorMask, "mirror masks");
    // Two more updates from a restored state: the setters take the caller's order too.
    spatial.setPressures(plain.pressures());
    spatial.exchange(2e-5);
    plain.exchange(2e-5);
    expectSame(spatial.pressures(), plain.pressures(), "pressure after exchange");
}

INSTANTIATE_TEST_SUITE_P(
    Variants, SpatialOrderTest,
    ::testing::Values(Variant{"consistent_paper_graded", ForceModel::Consistent, PressureLawKind::Paper, 0.4, false, kNone},
                      Variant{"consistent_porosity_images_floor", ForceModel::Consistent, PressureLawKind::Porosity, 0.0, true, -30.0},
                      Variant{"paper_forces", ForceModel::Paper, PressureLawKind::Paper, 0.3, false, kNone},
                      Variant{"work_forces_images", ForceModel::Work, PressureLawKind::Porosity, 0.3, true, kNone}),
    [](const ::testing::TestParamInfo<Variant>& i) { return std::string(i.param.name); });
