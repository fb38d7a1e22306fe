// The least-squares strain fit recovers affine motion exactly and degrades explicitly on degenerate sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "Scenes.hpp"
#include "SphereRadius.hpp"
#include "StrainFit.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
Mat3 someGradient() {
    Mat3 g;
    g << 1.2e-3, -0.4e-3, 0.7e-3, 0.3e-3, -2.1e-3, 0.5e-3, -0.8e-3, 0.9e-3, 0.6e-3;
    return g;
}

struct Fitted {
    SphereLinks links;
    StrainFitResult fit;
};

Fitted fitMotion(const std::vector<Vec3>& ref, const std::vector<double>& r, std::vector<Wall> walls, const Mat3& g, const Vec3& t,
                 const Vec3& about, bool weighted = false, bool mirrors = false) {
    std::vector<Vec3> pos(ref.size()), disp(ref.size());
    for (size_t i = 0; i < ref.size(); ++i) {
        disp[i] = t + g * (ref[i] - about);
        pos[i] = ref[i] + disp[i];
    }
    std::vector<Vec3> wallDisp;
    for (auto& w : walls) {
        // A plane's body sits on the plane: moving it affinely moves the plane affinely along its normal.
        const Vec3 d = t + g * (w.position - about);
        wallDisp.push_back(d);
        w.position += d;
    }
    Membership m;
    m.setMirrors(mirrors);
    std::vector<double> rho;
    measurementRadii(r, 2.0, SphereRadiusRule::Packing, rho);
    m.update(pos, disp, r, rho, walls, wallDisp, 0.5 * r[0], 0.5 * r[0]);
    Fitted f;
    f.links = m.links();
    if (weighted) fitWeights(r, f.fit.weight, f.fit.wallWeight);
    fitStrainIncrements(f.links, pos, disp, wallDisp, f.fit);
    return f;
}
}  // namespace

TEST(StrainFit, FitWeightsAreTheVolumeRatioToTheLargestBallAndExactlyOneForEqualBalls) {
    std::vector<double> w;
    double wall = 0;
    fitWeights(std::vector<double>(5, 0.0037), w, wall);
    EXPECT_TRUE(w.empty());  // all exactly 1: the unweighted fit
    EXPECT_EQ(wall, 1.0);
    fitWeights({0.01, 0.005, 0.0025}, w, wall);
    EXPECT_DOUBLE_EQ(w[1], 0.125);
    EXPECT_DOUBLE_EQ(w[2], 0.015625);
    EXPECT_DOUBLE_EQ(wall, (1 + 0.125 + 0.015625) / 3);
}

TEST(StrainFit, WeightedFitOfAGradedCloudRecoversAnAffineMotionExactly) {
    // The weighted scatter transforms as F S F^T: gradient and log-volume stay exact whatever the weights.
    const auto ref = randomCloud(3000, 7);
    std::vector<double> r(ref.size());
    for (size_t i = 0; i < r.size(); ++i) r[i] = 0.05 * (0.5 + double(i % 7) / 6);  // radii 0.025 .. 0.075
    const Mat3 g = someGradient();
    const Fitted f = fitMotion(ref, r, {}, g, Vec3(1e-3, -2e-3, 5e-4), Vec3(0.5, 0.5, 0.5), true);
    const double logVolume = std::log((Mat3::Identity() + g).determinant());
    int checked = 0;
    double worstG = 0, worstV = 0;
    for (size_t a = 0; a < ref.size(); ++a) {
        const bool inner = (ref[a].array() > 0.2).all() && (ref[a].array() < 0.8).all();
        if (!inner || f.fit.sparse[a]) continue;
        worstG = std::max(worstG, (f.fit.gradient[a] - g).norm() / g.norm());
        worstV = std::max(worstV, std::abs(f.fit.volumetricIncrement[a] - logVolume) / std::abs(logVolume));
        ++checked;
    }
    EXPECT_GT(checked, 500);
    EXPECT_LT(worstG, 1e-10);
    EXPECT_LT(worstV, 1e-10);
}

TEST(StrainFit, ASphereWhoseWeightSitsOnOneMemberIsSparse) {
    // Sphere 0 (a fine ball) has one coarse member and six fine ones spread around it: eight points, a
    // well-spread set, but weighted by volume the fit rests on the coarse ball alone, an effective
    // (sum w)^2 / sum w^2 of about one point.
    std::vector<Vec3> pos{Vec3::Zero(), Vec3(0.012, 0, 0)};
    std::vector<double> radius{0.001, 0.01};
    for (int axis = 0; axis < 3; ++axis)
        for (double side : {-1.0, 1.0}) {
            Vec3 x = Vec3::Zero();
            x[axis] = 0.003 * side;
            x[(axis + 1) % 3] = 0.001;
            pos.push_back(x);
            radius.push_back(0.001);
        }
    const Index n = Index(pos.size());
    SphereLinks L;
    L.start.assign(n + 1, n - 1);
    L.start[0] = 0;
    for (Index b = 1; b < n; ++b) {
        L.other.push_back(b);
        L.distance.push_back(pos[b].norm());
        L.link.push_back(1);
        L.member.push_back(1);
    }
    L.wallStart.assign(n + 1, 0);
    const std::vector<Vec3> disp(n, Vec3::Zero());
    StrainFitResult plain, weighted;
    fitStrainIncrements(L, pos, disp, {}, plain);
    fitWeights(radius, weighted.weight, weighted.wallWeight);
    fitStrainIncrements(L, pos, disp, {}, weighted);
    EXPECT_FALSE(plain.sparse[0]);
    EXPECT_TRUE(weighted.sparse[0]);
}

TEST(StrainFit, AffineMotionOfRandomCloudIsRecoveredTo1e10) {
    const auto ref = randomCloud(3000, 7);
    const std::vector<double> r(ref.size(), 0.05);
    const Mat3 g = someGradient();
    const Fitted f = fitMotion(ref, r, {}, g, Vec3(1e-3, -2e-3, 5e-4), Vec3(0.5, 0.5, 0.5));
    int checked = 0;
    double worst = 0;
    for (size_t a = 0; a < ref.size(); ++a) {
        const bool inner = (ref[a].array() > 0.2).all() && (ref[a].array() < 0.8).all();
        if (!inner) continue;
        ASSERT_FALSE(f.fit.degenerate[a]);
        worst = std::max(worst, (f.fit.gradient[a] - g).norm() / g.norm());
        ++checked;
    }
    EXPECT_GT(checked, 500);
    EXPECT_LT(worst, 1e-10);
}

TEST(StrainFit, WallsMovingWithTheAffineFieldKeepTheFitExact) {
    const BoxScene s = boxScene(600, 0.005, 0.55, Vec3(1, 1, 2), 3);
    const Mat3 g = Vec3(-1e-4, -1e-4, -3e-4).asDiagonal();  // box walls move along their normals only
    const Fitted f = fitMotion(s.packing.positions, s.packing.radii, s.walls, g, Vec3::Zero(), 0.5 * (s.lo + s.hi));
    double worst = 0;
    int withWalls = 0;
    for (size_t a = 0; a < s.packing.positions.size(); ++a) {
        if (f.fit.degenerate[a]) continue;
        if (f.links.wallStart[a + 1] > f.links.wallStart[a]) ++withWalls;
        worst = std::max(worst, (f.fit.gradient[a] - g).norm() / g.norm());
    }
    EXPECT_GT(withWalls, 100);
    EXPECT_LT(worst, 1e-9);
}

TEST(StrainFit, MirrorMembersOfWallsMovingWithTheAffineFieldKeepTheFitExact) {
    // The images of the members move as the balls' mirror images across the moving planes do: a box's
    // compression along its axes is then recovered exactly at the walls and edges too.
    const BoxScene s = boxScene(600, 0.005, 0.55, Vec3(1, 1, 2), 3);
    const Mat3 g = Vec3(-1e-4, -2e-4, -3e-4).asDiagonal();
    const Fitted f = fitMotion(s.packing.positions, s.packing.radii, s.walls, g, Vec3::Zero(), 0.5 * (s.lo + s.hi), false, true);
    ASSERT_TRUE(f.links.mirrors());
    double worst = 0, worstVolume = 0;
    int reflections[4] = {0, 0, 0, 0};
    for (size_t m = 0; m < f.links.mirrorMask.size(); ++m) ++reflections[__builtin_popcount(f.links.mirrorMask[m])];
    const double exact = std::log((Mat3::Identity() + g).determinant());
    for (size_t a = 0; a < s.packing.positions.size(); ++a) {
        if (f.fit.degenerate[a] || f.links.mirrorStart[a + 1] == f.links.mirrorStart[a]) continue;
        worst = std::max(worst, (f.fit.gradient[a] - g).norm() / g.norm());
        worstVolume = std::max(worstVolume, std::abs(f.fit.volumetricIncrement[a] / exact - 1));
    }
    std::printf("images across 1 / 2 / 3 walls: %d / %d / %d\n", reflections[1], reflections[2], reflections[3]);
    EXPECT_GT(reflections[1], 500);
    EXPECT_GT(reflections[2], 20);
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worstVolume, 1e-9);
}

TEST(StrainFit, MirrorMembersAreEveryImageThatCutsTheSphere) {
    // The images are looked for among a sphere's members only; a search over every ball and every set of
    // the sphere's walls finds the same ones.
    const BoxScene s = boxScene(400, 0.005, 0.55, Vec3(1, 1, 1), 5, 0.3);
    const Fitted f = fitMotion(s.packing.positions, s.packing.radii, s.walls, Mat3::Zero(), Vec3::Zero(), Vec3::Zero(), false, true);
    const SphereLinks& L = f.links;
    std::vector<double> rho;
    measurementRadii(s.packing.radii, 2.0, SphereRadiusRule::Packing, rho);
    const auto& x = s.packing.positions;
    long found = 0;
    for (Index a = 0; a < Index(x.size()); ++a) {
        const Index entries = L.wallStart[a + 1] - L.wallStart[a];
        std::vector<std::pair<Index, unsigned>> expected, listed;
        for (unsigned mask = 1; mask < (1u << entries); ++mask)
            for (Index b = 0; b < Index(x.size()); ++b) {
                const Vec3 image = imageAcross(L, a, mask, x[b], [&](Index k) -> const Vec3& { return L.wallFoot[k]; });
                if ((image - x[a]).norm() < rho[a] + s.packing.radii[b]) expected.push_back({b, mask});
            }
        for (Index m = L.mirrorStart[a]; m < L.mirrorStart[a + 1]; ++m) listed.push_back({L.mirrorBall[m], L.mirrorMask[m]});
        std::sort(expected.begin(), expected.end());
        std::sort(listed.begin(), listed.end());
        ASSERT_EQ(listed, expected) << "sphere " << a;
        found += Index(listed.size());
    }
    EXPECT_GT(found, 300);
}

TEST(StrainFit, ScatterInverseOfFullRankMatrixIsTheInverse) {
    Mat3 m;
    m << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
    bool degenerate;
    const Mat3 inv = scatterInverse(m, 1e-6, degenerate);
    EXPECT_FALSE(degenerate);
    EXPECT_LT((inv * m - Mat3::Identity()).norm(), 1e-12);
}

TEST(StrainFit, CoplanarMembersFallBackToTheInPlaneFit) {
    // Nine balls in the plane z = 0: the fit resolves the in-plane gradient and sets the rest to zero.
    std::vector<Vec3> ref;
    for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j) ref.emplace_back(0.01 * i, 0.01 * j, 0.0);
    const std::vector<double> r(ref.size(), 0.006);
    Mat3 g = Mat3::Zero();
    g(0, 0) = 1e-3;
    g(1, 1) = -2e-3;
    g(0, 1) = 5e-4;
    g(2, 2) = 7e-3;  // out-of-plane stretch: invisible to coplanar members
    const Fitted f = fitMotion(ref, r, {}, g, Vec3::Zero(), Vec3::Zero());
    const size_t centre = 4;
    EXPECT_TRUE(f.fit.degenerate[centre]);
    const Mat3& fit = f.fit.gradient[centre];
    EXPECT_TRUE(fit.allFinite());
    EXPECT_NEAR(fit(0, 0), 1e-3, 1e-12);
    EXPECT_NEAR(fit(1, 1), -2e-3, 1e-12);
    EXPECT_NEAR(fit(0, 1), 5e-4, 1e-12);
    EXPECT_NEAR(fit(2, 2), 0.0, 1e-15);
    EXPECT_NEAR(f.fit.volumetricIncrement[centre], -1e-3, 1e-12);
}

TEST(StrainFit, BallWithoutNeighboursHasZeroStrain) {
    const std::vector<Vec3> ref{Vec3(0, 0, 0), Vec3(1, 0, 0)};
    const std::vector<double> r{0.01, 0.01};
    const Fitted f = fitMotion(ref, r, {}, 1e-3 * Mat3::Identity(), Vec3(1e-4, 0, 0), Vec3::Zero());
    for (int a = 0; a < 2; ++a) {
        EXPECT_TRUE(f.fit.degenerate[a]);
        EXPECT_EQ(f.fit.gradient[a].norm(), 0.0);
    }
}

// A fine ball in a lattice void, under the paper's rule (sphere 2 r): its sphere holds no other ball, so it
// cannot fit a strain of its own and takes its linked neighbours' mean (StrainFit.hpp, "sparse").
TEST(StrainFit, SparseSphereTakesItsNeighboursMeanStrain) {
    const double r = 0.01;
    const RattlerLattice lattice = rattlerLattice(r, 0.1 * r);
    const std::vector<Vec3>& ref = lattice.pos;
    const std::vector<double>& radius = lattice.radius;
    const Index centre = lattice.centre;
    std::vector<double> rho;
    measurementRadii(radius, 2.0, SphereRadiusRule::Ball, rho);
    auto fit = [&](const std::vector<Vec3>& disp, Fitted& f) {
        std::vector<Vec3> pos(ref.size());
        for (size_t i = 0; i < ref.size(); ++i) pos[i] = ref[i] + disp[i];
        Membership m;
        m.update(pos, disp, radius, rho, {}, {}, 0.1 * r, 0.1 * r);
        f.links = m.links();
        fitStrainIncrements(f.links, pos, disp, {}, f.fit);
    };
    // Affine compression: the sparse sphere gets the exact strain from its neighbours.
    const double eps = 1e-4;
    std::vector<Vec3> disp(ref.size());
    for (size_t i = 0; i < ref.size(); ++i) disp[i] = -eps * (ref[i] - ref[centre]);
    Fitted f;
    fit(disp, f);
    ASSERT_TRUE(f.fit.sparse[centre]);
    EXPECT_NEAR(f.fit.volumetricIncrement[centre], 3 * std::log1p(-eps), 1e-12);
    // The fine ball alone moves (a rattler): its increment is its neighbours' mean, not its own flight.
    std::fill(disp.begin(), disp.end(), Vec3::Zero());
    disp[centre] = Vec3(0.3 * r, -0.2 * r, 0.1 * r);
    fit(disp, f);
    double sum = 0;
    long count = 0;
    for (Index k = f.links.start[centre]; k < f.links.start[centre + 1]; ++k)
        if (f.links.link[k] && !f.fit.sparse[f.links.other[k]]) {
            sum += f.fit.volumetricIncrement[f.links.other[k]];
            ++count;
        }
    ASSERT_GE(count, 3);
    EXPECT_DOUBLE_EQ(f.fit.volumetricIncrement[centre], sum / double(count));
    EXPECT_EQ(f.fit.sparseCount, 1);
}
