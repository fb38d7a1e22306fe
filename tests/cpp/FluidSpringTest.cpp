// The fluid's stiffness product K_f v (FluidSpring.cpp) against finite differences of the full update: a
// second core on the same scene stepped to positions moved by a small multiple of v.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
FluidCore restingCore(const BoxScene& s, ForceModel model, bool wallImages) {
    Parameters p = paperParameters();
    p.forceModel = model;
    p.wallImages = wallImages;
    p.darcy = false;
    p.pressureLaw = PressureLawKind::Porosity;
    FluidCore core(p);
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    core.step(s.packing.positions, wallPositions(s.walls), 0.0);
    return core;
}

std::vector<Vec3> randomField(size_t n, unsigned seed) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> normal;
    std::vector<Vec3> v(n);
    for (auto& x : v) x = Vec3(normal(gen), normal(gen), normal(gen));
    return v;
}

double norm(const std::vector<Vec3>& v) {
    double s = 0;
    for (const auto& x : v) s += x.squaredNorm();
    return std::sqrt(s);
}
}  // namespace

TEST(FluidSpring, ProductIsTheLinearisedUpdateForEveryForceModel) {
    const BoxScene s = boxScene(500, 0.005, 0.58, Vec3(1, 1.5, 1), 7);
    const std::vector<Vec3> v = randomField(s.packing.positions.size(), 11);
    for (ForceModel model : {ForceModel::Consistent, ForceModel::Work}) {
        for (bool images : {false, true}) {
            const FluidCore probe = restingCore(s, model, images);
            const std::vector<double> before = probe.pressures();
            const std::vector<Vec3> kv = probe.fluidStiffnessProduct(v);
            EXPECT_EQ(probe.pressures(), before) << "the product changes no state";

            // Finite difference: the full update (membership, fit, pressure law, forces) at x + h v.
            const double h = 1e-9;  // m per unit of v: far below the skin, so the member lists stay
            FluidCore moved = restingCore(s, model, images);
            const std::vector<Vec3> atRest = moved.ballForces();
            std::vector<Vec3> pos = s.packing.positions;
            for (size_t i = 0; i < pos.size(); ++i) pos[i] += h * v[i];
            moved.step(pos, wallPositions(s.walls), 0.0);
            std::vector<Vec3> diff(pos.size());
            for (size_t i = 0; i < pos.size(); ++i) diff[i] = kv[i] + (moved.ballForces()[i] - atRest[i]) / h;
            // The update also moves the force's geometry (the gradient fit at x + h v), which acts on the
            // pressures the step made, of order h: a relative residue of order h / R.
            EXPECT_LT(norm(diff), 1e-4 * norm(kv)) << "model " << int(model) << " images " << images;

            std::vector<Vec3> twice(v);
            for (auto& x : twice) x *= -2.0;
            const std::vector<Vec3> k2 = probe.fluidStiffnessProduct(twice);
            for (size_t i = 0; i < kv.size(); ++i) diff[i] = k2[i] + 2.0 * kv[i];
            EXPECT_LT(norm(diff), 1e-6 * norm(kv)) << "linear in v";
        }
    }
}

TEST(FluidSpring, ABallAloneFeelsItsOwnSpringAndNeedsAnUpdateFirst) {
    // The diagonal of K_f is of the order of one ball's spring M (pi r^2)^2 / V_s (msflow.fluid_stiffness);
    // the mean over the interior balls within a factor 2 of it (the fit's weights spread it unevenly).
    const BoxScene s = boxScene(500, 0.005, 0.58, Vec3(1, 1, 1), 3);
    const FluidCore core = restingCore(s, ForceModel::Consistent, true);
    const size_t n = s.packing.positions.size();
    double sum = 0, spring = 0;
    int counted = 0;
    for (size_t i = 0; i < n && counted < 60; ++i) {
        const Vec3 x = s.packing.positions[i];
        if (((x - s.lo).minCoeff() < 0.02) || ((s.hi - x).minCoeff() < 0.02)) continue;  // interior only
        std::vector<Vec3> v(n, Vec3::Zero());
        v[i] = Vec3(0, 0, 1);
        sum += core.fluidStiffnessProduct(v)[i].z();
        const double r = s.packing.radii[i], rho = core.sphereRadii()[i];
        const double modulus = core.parameters().fluidModulus / (1 - core.solidFractions()[i]);
        spring += modulus * (pi * r * r) * (pi * r * r) / (4.0 / 3.0 * pi * rho * rho * rho);
        ++counted;
    }
    ASSERT_GT(counted, 5);
    std::printf("interior balls: K_f diagonal / own spring = %.3f over %d balls\n", sum / spring, counted);
    EXPECT_GT(sum / spring, 0.5);
    EXPECT_LT(sum / spring, 2.0);

    Parameters p = paperParameters();
    FluidCore fresh(p);
    fresh.setBalls(s.packing.positions, s.packing.radii);
    fresh.setWalls(s.walls);
    EXPECT_THROW(fresh.fluidStiffnessProduct(std::vector<Vec3>(n, Vec3::Zero())), std::runtime_error);
    EXPECT_THROW(core.fluidStiffnessProduct(std::vector<Vec3>(n - 1, Vec3::Zero())), std::invalid_argument);
}

namespace {
// The walls' pore forces, outward along each wall's normal, after one more update with wall j moved in by h.
std::vector<double> outwardWallForces(const FluidCore& core, const std::vector<Wall>& walls) {
    std::vector<double> f(walls.size());
    for (size_t w = 0; w < walls.size(); ++w) f[w] = -core.wallForces()[w].dot(walls[w].normal);
    return f;
}
}  // namespace

TEST(FluidSpring, WallStiffnessIsTheLinearisedUpdateOfAMovedWall) {
    const BoxScene s = boxScene(500, 0.005, 0.58, Vec3(1, 1.5, 1), 7);
    const size_t nw = s.walls.size();
    const Vec3 size = s.hi - s.lo;
    const double volume = size.prod();
    for (bool images : {false, true}) {
        const FluidCore probe = restingCore(s, ForceModel::Consistent, images);
        const std::vector<double> K = probe.wallFluidStiffness();
        ASSERT_EQ(K.size(), nw * nw);
        const std::vector<double> atRest = outwardWallForces(probe, s.walls);
        for (size_t j = 0; j < nw; ++j) {
            const double h = 1e-9;  // m: far below the skin
            FluidCore moved = restingCore(s, ForceModel::Consistent, images);
            std::vector<Vec3> wp = wallPositions(s.walls);
            wp[j] += h * s.walls[j].normal;  // a plane's normal points into the fluid
            moved.step(s.packing.positions, wp, 0.0);
            const std::vector<double> after = outwardWallForces(moved, s.walls);
            double largest = 0;
            for (size_t w = 0; w < nw; ++w) largest = std::max(largest, std::abs(K[w * nw + j]));
            for (size_t w = 0; w < nw; ++w)
                EXPECT_NEAR(K[w * nw + j], (after[w] - atRest[w]) / h, 1e-4 * largest) << "wall " << w << ", moved " << j;
            // What a servo that counts the cell's spring M A_j^2 / V assumes of this wall, against what it has.
            const int axis = int(j / 2);
            const double area = volume / size[axis];
            const double modulus = probe.parameters().fluidModulus / (1 - 4.0 / 3.0 * pi * [&] {
                double v = 0;
                for (double r : s.packing.radii) v += r * r * r;
                return v;
            }() / volume);
            const double cell = modulus * area * area / volume;
            std::printf("images %d, wall %zu: own fluid spring %.3g N/m = %.2f x the cell's M A^2 / V\n", int(images), j,
                        K[j * nw + j], K[j * nw + j] / cell);
            EXPECT_GT(K[j * nw + j], cell) << "the cutting spheres alone are strained: a wall's spring is stiffer";
        }
    }
}

TEST(FluidSpring, ADrainedWallHoldsItsPressureAndIsNoSpring) {
    BoxScene s = boxScene(500, 0.005, 0.58, Vec3(1, 1.5, 1), 7);
    s.walls[3].drained = true;
    const FluidCore probe = restingCore(s, ForceModel::Consistent, true);
    const std::vector<double> K = probe.wallFluidStiffness();
    const size_t nw = s.walls.size();
    double closed = 0;
    for (size_t j = 0; j < nw; ++j) closed = std::max(closed, K[j * nw + j]);
    ASSERT_GT(closed, 0);
    for (size_t j = 0; j < nw; ++j) EXPECT_EQ(K[3 * nw + j], 0.0) << "a drained wall's pore force is its held pressure's";
    Parameters p = paperParameters();
    FluidCore fresh(p);
    fresh.setBalls(s.packing.positions, s.packing.radii);
    fresh.setWalls(s.walls);
    EXPECT_THROW(fresh.wallFluidStiffness(), std::runtime_error);
}
