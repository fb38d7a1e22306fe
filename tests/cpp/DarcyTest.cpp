// Darcy exchange, explicit and implicit: conservation between closed walls, stability, and 1D consolidation
// against Terzaghi.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
FluidCore coreAtRest(const BoxScene& s, const Parameters& p) {
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    core.step(s.packing.positions, wallPositions(s.walls), 0.0);  // builds the network, no motion
    return core;
}

std::vector<double> randomPressures(size_t n, unsigned seed, double scale) {
    std::mt19937_64 gen(seed);
    std::vector<double> p(n);
    for (auto& x : p) x = scale * (double(gen() >> 11) / double(1ull << 53));
    return p;
}

double maxAbs(const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
}

// Terzaghi: drained at depth 0, impermeable at depth H, uniform initial excess u0.
double terzaghi(double depth, double H, double timeFactor, double u0) {
    double u = 0;
    for (int m = 0; m < 200; ++m) {
        const double M = pi * (2 * m + 1) / 2;
        u += 2 * u0 / M * std::sin(M * depth / H) * std::exp(-M * M * timeFactor);
    }
    return u;
}

struct Column {
    BoxScene scene;
    double H;
};

// A column of randomly packed balls, drained at its top plane (+z, wall 5), closed elsewhere. Packed inside
// its walls, it has the dense ball layer at every wall that wall-bounded packings have; cut out of a larger
// packing, its walls cross the packing at random, as the continuum's boundaries do.
Column drainedColumn(Index n, std::uint64_t seed, bool cut = true) {
    Column c;
    if (!cut) {
        c.scene = boxScene(n, 0.005, 0.58, Vec3(1, 1, 6), seed);
    } else {
        const double margin = 0.02;
        BoxScene big = boxScene(Index(n * 1.0), 0.005, 0.58, Vec3(1, 1, 6), seed);
        const Vec3 scale = (big.hi - big.lo).array() + 2 * margin;
        big = boxScene(Index(double(n) * scale.prod() / (big.hi - big.lo).prod()), 0.005, 0.58, scale / scale[0], seed);
        c.scene.lo = big.lo + Vec3::Constant(margin);
        c.scene.hi = big.hi - Vec3::Constant(margin);
        for (size_t i = 0; i < big.packing.positions.size(); ++i) {
            const Vec3& x = big.packing.positions[i];
            if (((x - c.scene.lo).array() > 0).all() && ((c.scene.hi - x).array() > 0).all()) {
                c.scene.packing.positions.push_back(x);
                c.scene.packing.radii.push_back(big.packing.radii[i]);
            }
        }
        c.scene.walls = boxWalls(c.scene.lo, c.scene.hi);
    }
    c.scene.walls[5].drained = true;
    c.H = c.scene.hi[2] - c.scene.lo[2];
    return c;
}
}  // namespace

TEST(Darcy, ClosedBoxConservesFluidOver10000Steps) {
    const BoxScene s = boxScene(400, 0.005, 0.58, Vec3(1, 1, 1), 21);
    FluidCore core = coreAtRest(s, paperParameters());
    core.setPressures(randomPressures(s.packing.positions.size(), 5, 2e4));
    const double before = core.fluidContent();
    const double h = 0.5 * core.diagnostics().stableStep;
    for (int i = 0; i < 10000; ++i) core.exchange(h);
    const double after = core.fluidContent();
    EXPECT_LT(std::abs(after - before) / std::abs(before), 1e-12);
    // And the exchange did something: the pressures equalised.
    const auto& p = core.pressures();
    const double spread = *std::max_element(p.begin(), p.end()) - *std::min_element(p.begin(), p.end());
    EXPECT_LT(spread, 0.01 * 2e4);
}

TEST(Darcy, CriticalStepIsBracketedByTheGershgorinBound) {
    const BoxScene s = boxScene(300, 0.005, 0.58, Vec3(1, 1, 1), 22);
    FluidCore core = coreAtRest(s, paperParameters());
    const double bound = core.diagnostics().stableStep, critical = core.criticalStep();
    EXPECT_GE(critical, bound * (1 - 1e-9));
    EXPECT_LE(critical, 2 * bound * (1 + 1e-9));
}

TEST(Darcy, TwiceTheCriticalStepDivergesWithoutSubsteppingAndNotWithIt) {
    const BoxScene s = boxScene(300, 0.005, 0.58, Vec3(1, 1, 1), 23);
    const auto p0 = randomPressures(s.packing.positions.size(), 6, 1e4);
    Parameters raw = paperParameters();
    raw.substepping = false;
    FluidCore unstable = coreAtRest(s, raw);
    const double critical = unstable.criticalStep();
    unstable.setPressures(p0);
    int steps = 0;
    try {
        for (; steps < 200 && maxAbs(unstable.pressures()) < 1e6 * maxAbs(p0); ++steps) unstable.exchange(2 * critical);
    } catch (const NumericalFailure&) {
    }
    std::printf("without sub-stepping, dt = 2 x %.3g s: |u| grew %.3g-fold in %d steps\n", critical,
                maxAbs(unstable.pressures()) / maxAbs(p0), steps);
    EXPECT_GT(maxAbs(unstable.pressures()), 1e6 * maxAbs(p0));

    FluidCore stable = coreAtRest(s, paperParameters());
    FluidCore fine = coreAtRest(s, paperParameters());
    stable.setPressures(p0);
    fine.setPressures(p0);
    for (int i = 0; i < 25; ++i) {
        stable.exchange(2 * critical);
        for (int k = 0; k < 40; ++k) fine.exchange(2 * critical / 40);
        ASSERT_LE(maxAbs(stable.pressures()), maxAbs(p0) * (1 + 1e-12));
    }
    double diff = 0;
    for (size_t a = 0; a < p0.size(); ++a) diff = std::max(diff, std::abs(stable.pressures()[a] - fine.pressures()[a]));
    std::printf("with sub-stepping (%ld sub-steps per step): max difference to a 40x finer run %.3g of max |u0|\n",
                stable.diagnostics().substeps, diff / maxAbs(p0));
    EXPECT_LT(diff, 0.01 * maxAbs(p0));
}

// Largest |slice mean - Terzaghi| / u0 of a consolidating column at time factor T. Terzaghi's solution is
// one-dimensional: compare it with the column's profile, the mean over horizontal slices one ball diameter
// thick; single spheres scatter about it (printed).
double consolidationError(const Column& col, double T, const Parameters& p = paperParameters(), int exchanges = 1) {
    FluidCore core = coreAtRest(col.scene, p);
    const double u0 = 1e4, slice = 0.01;
    core.setPressures(std::vector<double>(col.scene.packing.positions.size(), u0));
    const double c = p.permeability * p.fluidModulus / (p.fluidDensity * p.gravity);
    for (int i = 0; i < exchanges; ++i) core.exchange(T * col.H * col.H / c / exchanges);
    const int slices = int(std::ceil(col.H / slice));
    std::vector<double> sum(slices, 0.0), exact(slices, 0.0);
    std::vector<int> count(slices, 0);
    double worstSphere = 0;
    for (size_t a = 0; a < col.scene.packing.positions.size(); ++a) {
        const double depth = col.scene.hi[2] - col.scene.packing.positions[a][2];
        const int s = std::min(slices - 1, int(depth / slice));
        const double ref = terzaghi(depth, col.H, T, u0);
        sum[s] += core.pressures()[a];
        exact[s] += ref;
        ++count[s];
        worstSphere = std::max(worstSphere, std::abs(core.pressures()[a] - ref));
    }
    double worst = 0;
    for (int s = 0; s < slices; ++s)
        if (count[s]) worst = std::max(worst, std::abs(sum[s] - exact[s]) / count[s]);
    std::printf("T = %.2f, %s in %d exchanges: %zu balls, max |slice mean - Terzaghi| = %.4f u0, max over single spheres %.4f u0 "
                "(correction %.3f)\n", T, darcySchemeName(p.darcyScheme).c_str(), exchanges, col.scene.packing.positions.size(),
                worst / u0, worstSphere / u0, core.diagnostics().networkCorrection);
    return worst / u0;
}

class Consolidation : public ::testing::TestWithParam<double> {};

TEST_P(Consolidation, ColumnDrainedAtTheTopFollowsTerzaghiWithin3Percent) {
    EXPECT_LT(consolidationError(drainedColumn(1500, 31), GetParam()), 0.03);
}

// With the dense layer of balls a wall-bounded packing has at its drained wall, the boundary acts about one
// radius R beyond the wall: the early profile lags by R du/dz(0) = R / sqrt(pi c t), 3.5% of u0 at T = 0.05
// for this column, decreasing as 1/sqrt(T). Measured, with that estimate (x 1.5) as the bound.
TEST_P(Consolidation, WallBoundedColumnLagsByTheWallLayerSkin) {
    const double T = GetParam();
    const Column col = drainedColumn(1500, 31, false);
    const double skinEstimate = 0.005 / std::sqrt(pi * T * col.H * col.H);
    EXPECT_LT(consolidationError(col, T), std::max(0.03, 1.5 * skinEstimate));
}

// Backward Euler in 40 steps (each thousands of explicit sub-steps long): its first-order error in time is
// (lambda dt)^2 / 2 per step for the slowest mode, 1e-4 of it at T = 0.5, and the fast modes it damps too little
// (lambda dt near 1) have decayed by the times compared; the same 3 % as the sub-stepped exchange.
TEST_P(Consolidation, ImplicitInFortyStepsFollowsTerzaghiWithin3Percent) {
    Parameters p = paperParameters();
    p.darcyScheme = DarcyScheme::Implicit;
    EXPECT_LT(consolidationError(drainedColumn(1500, 31), GetParam(), p, 40), 0.03);
}

INSTANTIATE_TEST_SUITE_P(TimeFactors, Consolidation, ::testing::Values(0.05, 0.2, 0.5));

// The slowest Terzaghi mode decays as exp(-pi^2 c t / (4 H^2)): its measured rate gives the network's
// effective consolidation coefficient, hence its permeability relative to the input one.
double effectivePermeabilityRatio(bool correction) {
    const Column col = drainedColumn(1500, 32);
    Parameters p = paperParameters();
    p.networkCorrection = correction;
    FluidCore core = coreAtRest(col.scene, p);
    const size_t n = col.scene.packing.positions.size();
    core.setPressures(std::vector<double>(n, 1.0));
    const double c = p.permeability * p.fluidModulus / (p.fluidDensity * p.gravity);
    const double tUnit = col.H * col.H / c;
    auto mean = [&] {
        double s = 0;
        for (double u : core.pressures()) s += u;
        return s / double(n);
    };
    core.exchange(0.3 * tUnit);
    const double m1 = mean();
    core.exchange(0.3 * tUnit);
    const double m2 = mean();
    const double rate = std::log(m1 / m2) / (0.3 * tUnit);
    return rate / (pi * pi * c / (4 * col.H * col.H));
}

TEST(Darcy, NetworkPermeabilityAsWrittenAndCorrected) {
    const double raw = effectivePermeabilityRatio(false), corrected = effectivePermeabilityRatio(true);
    std::printf("effective / input permeability: %.3f with the paper's conductances, %.3f corrected\n", raw, corrected);
    EXPECT_LT(raw, 0.8);  // pi r^2 / L over overlapping 2R spheres under-represents the permeability
    EXPECT_NEAR(corrected, 1.0, 0.05);
}

TEST(Darcy, DrainedWallOnlyEverRemovesFluid) {
    const Column col = drainedColumn(600, 33);
    FluidCore core = coreAtRest(col.scene, paperParameters());
    core.setPressures(std::vector<double>(col.scene.packing.positions.size(), 1e4));
    double last = core.fluidContent();
    for (int i = 0; i < 50; ++i) {
        core.exchange(core.diagnostics().stableStep);
        const double now = core.fluidContent();
        EXPECT_LT(now, last);
        last = now;
    }
    for (double u : core.pressures()) EXPECT_GE(u, 0);  // no overshoot below the drained pressure
}

// The implicit step solves backward Euler: (p' - p) / dt equals the network's rate of change at p', measured
// by one tiny explicit step from p' (an independent evaluation of the same operator), with a drained wall's back
// pressure in it. I + dt K has no eigenvalue below 1, so the solve's error is at most its residual, which it
// takes below kImplicitDarcyTolerance of the change; the explicit probe's round-off, 1e-16 |p'| / h against
// |p' - p| / dt (dt / h = 1e5), is 1e-11 of it. The balls are equal, so that the 2-norm here is the solve's
// storage-weighted one to a constant.
TEST(Darcy, ImplicitStepSatisfiesBackwardEuler) {
    Column col = drainedColumn(600, 34);
    col.scene.walls[5].drainedPressure = 3e3;
    Parameters implicitParams = paperParameters(), explicitParams = paperParameters();
    implicitParams.darcyScheme = DarcyScheme::Implicit;
    explicitParams.substepping = false;
    FluidCore implicitCore = coreAtRest(col.scene, implicitParams), probe = coreAtRest(col.scene, explicitParams);
    const auto p0 = randomPressures(col.scene.packing.positions.size(), 7, 1e4);
    const double dt = 1000 * implicitCore.diagnostics().stableStep, h = 1e-2 * implicitCore.diagnostics().stableStep;
    implicitCore.setPressures(p0);
    implicitCore.exchange(dt);
    const std::vector<double> p1 = implicitCore.pressures();
    probe.setPressures(p1);
    probe.exchange(h);
    double residual = 0, change = 0;
    for (size_t a = 0; a < p0.size(); ++a) {
        const double rate = (probe.pressures()[a] - p1[a]) / h;
        residual += std::pow(p1[a] - p0[a] - dt * rate, 2);
        change += std::pow(p1[a] - p0[a], 2);
    }
    std::printf("implicit step of 1000 stable steps: %ld iterations; |p' - p - dt K p'| = %.2e of |p' - p| (tolerance %.0e)\n",
                implicitCore.diagnostics().darcyIterations, std::sqrt(residual / change), kImplicitDarcyTolerance);
    EXPECT_EQ(implicitCore.diagnostics().substeps, 1);
    EXPECT_LT(std::sqrt(residual / change), 2 * kImplicitDarcyTolerance);
}

// Between closed walls the implicit steps conserve the fluid to the solve's residual and even the pressures out
// as the sub-steps do, at steps a thousand times the explicit bound.
TEST(Darcy, ImplicitClosedBoxConservesFluidAtAThousandStableSteps) {
    const BoxScene s = boxScene(400, 0.005, 0.58, Vec3(1, 1, 1), 21);
    Parameters p = paperParameters();
    p.darcyScheme = DarcyScheme::Implicit;
    FluidCore core = coreAtRest(s, p);
    core.setPressures(randomPressures(s.packing.positions.size(), 5, 2e4));
    const double before = core.fluidContent();
    long iterations = 0;
    for (int i = 0; i < 20; ++i) {
        core.exchange(1000 * core.diagnostics().stableStep);
        iterations += core.diagnostics().darcyIterations;
    }
    const double after = core.fluidContent();
    std::printf("implicit, 20 steps of 1000 stable steps: %ld iterations in all, fluid content moved by %.2e of itself\n", iterations,
                std::abs(after - before) / std::abs(before));
    EXPECT_LT(std::abs(after - before) / std::abs(before), 1e-10);
    const auto& q = core.pressures();
    EXPECT_LT(*std::max_element(q.begin(), q.end()) - *std::min_element(q.begin(), q.end()), 0.01 * 2e4);
}

// At steps far beyond the explicit bound a drained column only ever loses fluid, and no pressure falls below
// the drained wall's or rises above the largest initial one. I + dt K is diagonally dominant and its
// off-diagonals are non-positive but for the odd images across the drained wall (p_A - (2 p_D - p_B)), so this
// maximum principle is measured here, not guaranteed by the matrix's sign pattern.
TEST(Darcy, ImplicitDrainedColumnKeepsTheMaximumPrinciple) {
    const Column col = drainedColumn(600, 33);
    Parameters p = paperParameters();
    p.darcyScheme = DarcyScheme::Implicit;
    FluidCore core = coreAtRest(col.scene, p);
    core.setPressures(randomPressures(col.scene.packing.positions.size(), 8, 1e4));
    double last = core.fluidContent();
    for (int i = 0; i < 20; ++i) {
        core.exchange(300 * core.diagnostics().stableStep);
        const double now = core.fluidContent();
        EXPECT_LT(now, last);
        last = now;
        for (double u : core.pressures()) {
            ASSERT_GE(u, -1e-9);
            ASSERT_LE(u, 1e4 * (1 + 1e-9));
        }
    }
}

// Under a steady load each update adds the same undrained rise q dt to every sphere (a uniform compression rate).
// The exact pressure then settles at the steady state of c d2u/dz2 = -q drained at the top, whose depth mean is
// q H^2 / (3 c) = sum over the Terzaghi modes (M = (2m + 1) pi / 2, lambda = M^2 c / H^2) of 2 q H^2 / (c M^4).
// Backward Euler's fixed point, p = (I + dt K)^-1 (p + q dt), is K p = q: the network's steady state at any
// interval, within the 5 % of the network's permeability (NetworkPermeabilityAsWrittenAndCorrected). The sub-steps
// decay each update's rise in full as exp(-K dt) before the next, which leaves (lambda dt) / (exp(lambda dt) - 1)
// of each mode's share: at an interval of 0.5 H^2 / c about half of it, since the slowest mode carries 98.6 % of
// the mean. That factor is computed with the network's own c (the implicit mean's) and held to 2 %.
TEST(Darcy, SteadyLoadAtLongIntervalsImplicitHoldsTheSteadyStateExplicitLosesHalf) {
    const Column col = drainedColumn(600, 33);
    const Parameters explicitParams = paperParameters();
    Parameters implicitParams = explicitParams;
    implicitParams.darcyScheme = DarcyScheme::Implicit;
    const double c = explicitParams.permeability * explicitParams.fluidModulus / (explicitParams.fluidDensity * explicitParams.gravity);
    const double dt = 0.5 * col.H * col.H / c, q = 1e4 * c / (col.H * col.H);
    const double steadyMean = q * col.H * col.H / (3 * c);
    auto meanAfterSteadyLoad = [&](const Parameters& p, int updates) {
        FluidCore core = coreAtRest(col.scene, p);
        std::vector<double> u(col.scene.packing.positions.size(), 0.0);
        for (int i = 0; i < updates; ++i) {
            for (double& x : u) x += q * dt;
            core.setPressures(u);
            core.exchange(dt);
            u = core.pressures();
        }
        double s = 0;
        for (double x : u) s += x;
        return s / double(u.size());
    };
    const double implicitMean = meanAfterSteadyLoad(implicitParams, 30), explicitMean = meanAfterSteadyLoad(explicitParams, 12);
    const double cNetwork = c * steadyMean / implicitMean;
    double kept = 0, whole = 0;
    for (int m = 0; m < 50; ++m) {
        const double M = pi * (2 * m + 1) / 2, x = M * M * cNetwork * dt / (col.H * col.H);
        whole += 1 / std::pow(M, 4);
        kept += x / std::expm1(x) / std::pow(M, 4);
    }
    std::printf("steady load, interval 0.5 H^2 / c: mean pressure over the steady state's: implicit %.3f, explicit sub-steps "
                "%.3f; explicit / implicit %.3f (modes' factor %.3f)\n", implicitMean / steadyMean, explicitMean / steadyMean,
                explicitMean / implicitMean, kept / whole);
    EXPECT_NEAR(implicitMean / steadyMean, 1.0, 0.05);
    EXPECT_NEAR(explicitMean / implicitMean, kept / whole, 0.02);
}
