// Pore forces: a uniform pressure loads walls with u x area and leaves balls unloaded (consistent model);
// a linear pressure field gives the seepage force of the mixture volume. The paper's model is measured.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "Scenes.hpp"
#include "WettedArea.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
// A core on the scene's balls and walls with no Darcy exchange: its pressures follow the strains alone.
FluidCore undrainedCore(const BoxScene& s, ForceModel model, bool wallImages = false) {
    Parameters p = paperParameters();
    p.forceModel = model;
    p.wallImages = wallImages;
    p.darcy = false;
    return coreOn(s, p);
}

FluidCore coreWithPressure(const BoxScene& s, ForceModel model, const std::function<double(const Vec3&)>& field,
                           bool wallImages = false) {
    FluidCore core = undrainedCore(s, model, wallImages);
    std::vector<double> u;
    for (const auto& x : s.packing.positions) u.push_back(field(x));
    core.setPressures(u);
    core.step(s.packing.positions, wallPositions(s.walls), 0.0);  // no motion: pressures stay, forces follow
    return core;
}

double faceArea(const BoxScene& s, int wall) {
    const Vec3 e = s.hi - s.lo;
    const int axis = wall / 2;
    return e[(axis + 1) % 3] * e[(axis + 2) % 3];
}
}  // namespace

TEST(PoreForce, UniformPressureConsistentModelPutsUTimesAreaOnEveryWall) {
    const BoxScene s = boxScene(800, 0.005, 0.58, Vec3(1, 2, 1.5), 41);
    const double u = 2e4;
    FluidCore core = coreWithPressure(s, ForceModel::Consistent, [&](const Vec3&) { return u; });
    for (int w = 0; w < 6; ++w) {
        const Vec3 f = core.wallForces()[w];
        const double ratio = f.norm() / (u * faceArea(s, w));
        EXPECT_NEAR(ratio, 1.0, 0.05) << "wall " << w;
        EXPECT_LT(f.dot(s.walls[w].normal), 0) << "pressure must push the wall outwards";
    }
    double worst = 0;
    for (const auto& f : core.ballForces()) worst = std::max(worst, f.norm());
    EXPECT_LT(worst, 1e-9 * u * 0.005 * 0.005);
}

TEST(PoreForce, UniformPressurePaperModelIsMeasured) {
    const BoxScene s = boxScene(800, 0.005, 0.58, Vec3(1, 2, 1.5), 41);
    const double u = 2e4, R = 0.005;
    FluidCore core = coreWithPressure(s, ForceModel::Paper, [&](const Vec3&) { return u; });
    // The paper's wall load: every sphere cutting the wall at distance L < 2R adds u pi (4R^2 - L^2).
    // Checked against a brute-force sum over all balls; the figure against u x area is what it is (printed).
    double mean = 0;
    for (int w = 0; w < 6; ++w) {
        double expected = 0;
        for (const auto& x : s.packing.positions) {
            const double l = std::abs((x - s.walls[w].position).dot(s.walls[w].normal));
            if (l < 2 * R) expected += u * pi * (4 * R * R - l * l);
        }
        const double got = core.wallForces()[w].norm();
        EXPECT_NEAR(got, expected, 1e-9 * expected) << "wall " << w;
        const double ratio = got / (u * faceArea(s, w));
        std::printf("paper model, uniform u: wall %d force / (u x area) = %.3f\n", w, ratio);
        mean += ratio / 6;
    }
    std::printf("paper model, uniform u: mean wall force / (u x area) = %.3f\n", mean);
    // Interior balls: each is pushed outwards by every sphere it cuts; the pushes cancel only on average.
    double net = 0;
    int count = 0;
    for (size_t a = 0; a < s.packing.positions.size(); ++a) {
        const Vec3& x = s.packing.positions[a];
        if (((x - s.lo).array() < 3 * R).any() || ((s.hi - x).array() < 3 * R).any()) continue;
        net += core.ballForces()[a].norm();
        ++count;
    }
    std::printf("paper model, uniform u: mean |net force| on %d interior balls = %.3f u pi r^2\n", count, net / count / (u * pi * R * R));
    EXPECT_GT(count, 20);
}

TEST(PoreForce, LinearPressureGivesTheSeepageForceOfTheMixture) {
    const BoxScene s = boxScene(1500, 0.005, 0.58, Vec3(1, 1, 2), 42);
    const double gz = 1e5;  // Pa/m
    FluidCore core = coreWithPressure(s, ForceModel::Consistent, [&](const Vec3& x) { return 1e4 + gz * x[2]; });
    Vec3 total = Vec3::Zero();
    for (const auto& f : core.ballForces()) total += f;
    const double volume = (s.hi - s.lo).prod();
    std::printf("linear u: total seepage force / (-V grad u) = %.4f\n", total[2] / (-volume * gz));
    EXPECT_NEAR(total[2] / (-volume * gz), 1.0, 0.1);
    EXPECT_LT(std::hypot(total[0], total[1]), 0.02 * volume * gz);
    // Walls see the field extrapolated to them: bottom and top differ by grad u x height x area.
    const double bottom = core.wallForces()[4].norm(), top = core.wallForces()[5].norm();
    const double area = faceArea(s, 4), height = s.hi[2] - s.lo[2];
    EXPECT_NEAR(bottom / area, 1e4 + gz * s.lo[2], 0.01 * gz * height);
    EXPECT_NEAR(top / area, 1e4 + gz * s.hi[2], 0.01 * gz * height);
}

TEST(WettedArea, FacetedCylinderBetweenPlatensIsClippedToTheSpecimen) {
    // A 24-sided prism of facets, taller than the specimen, closed by two plates: the lateral wetted area is
    // the prism's perimeter times the plate spacing, the plates' the polygon's area.
    const int sides = 24;
    const double R = 0.025, zTop = 0.08, height = 0.12;
    std::vector<Wall> walls{makePlane(Vec3(0, 0, 0), Vec3::UnitZ()), makePlane(Vec3(0, 0, zTop), -Vec3::UnitZ())};
    std::vector<Vec3> inward{Vec3::UnitZ(), -Vec3::UnitZ()};
    for (int i = 0; i < sides; ++i) {
        const double a0 = 2 * pi * i / sides, a1 = 2 * pi * (i + 1) / sides;
        const Vec3 p0(R * std::cos(a0), R * std::sin(a0), -0.01), p1(R * std::cos(a1), R * std::sin(a1), -0.01);
        const Vec3 up(0, 0, height);
        for (const auto& tri : {std::array<Vec3, 3>{p0, p1, Vec3(p1 + up)}, std::array<Vec3, 3>{p0, Vec3(p1 + up), Vec3(p0 + up)}}) {
            walls.push_back(makeFacet((tri[0] + tri[1] + tri[2]) / 3, tri));
            const Vec3 mid = 0.5 * (p0 + p1);
            inward.push_back(walls.back().normal.dot(-mid) > 0 ? walls.back().normal : Vec3(-walls.back().normal));
        }
    }
    std::vector<Vec3> balls{Vec3(0.0, 0.0, 0.005), Vec3(0.0, 0.0, zTop - 0.005), Vec3(R - 0.005, 0, 0.04), Vec3(-R + 0.005, 0, 0.04),
                            Vec3(0, R - 0.005, 0.04), Vec3(0, -R + 0.005, 0.04)};
    std::vector<double> radius(balls.size(), 0.005);
    std::vector<double> area;
    computeWettedAreas(walls, inward, balls, radius, area);
    double lateral = 0;
    for (size_t w = 2; w < walls.size(); ++w) lateral += area[w];
    const double side = 2 * R * std::sin(pi / sides);
    EXPECT_NEAR(lateral, sides * side * zTop, 1e-9);
    const double polygon = 0.5 * sides * R * R * std::sin(2 * pi / sides);
    EXPECT_NEAR(area[0], polygon, 1e-9);
    EXPECT_NEAR(area[1], polygon, 1e-9);
}

TEST(WettedArea, ClosedCellGeometryOfABoxAndAnOpenCell) {
    const std::vector<Wall> box = boxWalls(Vec3(0, 0, 0), Vec3(0.1, 0.2, 0.3));
    const CellGeometry g = closedCellGeometry(box, Vec3(0.02, 0.15, 0.1));
    EXPECT_NEAR(g.volume, 0.1 * 0.2 * 0.3, 1e-15);
    EXPECT_NEAR(g.area[0], 0.2 * 0.3, 1e-15);
    EXPECT_NEAR(g.area[5], 0.1 * 0.2, 1e-15);
    const std::vector<Wall> open(box.begin(), box.end() - 1);
    EXPECT_THROW(closedCellGeometry(open, Vec3(0.02, 0.15, 0.1)), std::invalid_argument);
    EXPECT_THROW(closedCellGeometry(box, Vec3(0.2, 0.15, 0.1)), std::invalid_argument);
}

TEST(PoreForce, WorkModelLeavesBallsUnloadedInAUniformPressureAndGivesTheSeepageForceOfALinearOne) {
    const BoxScene s = boxScene(1500, 0.005, 0.58, Vec3(1, 1, 2), 42);
    FluidCore uniform = coreWithPressure(s, ForceModel::Work, [&](const Vec3&) { return 2e4; });
    double worst = 0;
    for (const auto& f : uniform.ballForces()) worst = std::max(worst, f.norm());
    EXPECT_LT(worst, 1e-9 * 2e4 * 0.005 * 0.005);
    const double gz = 1e5;
    FluidCore core = coreWithPressure(s, ForceModel::Work, [&](const Vec3& x) { return 1e4 + gz * x[2]; });
    // On a ball far from the walls the force is its share of -V grad u (the derivative of the log-volume
    // strain weighs its neighbours' pressures as a least-squares gradient would): the mean over interior
    // balls, within the scatter of 1,500 random balls. (The balls' total is not -V grad u: every sphere's
    // forces on its own members sum to zero, so the rest of the drag sits in the spheres cut by walls.)
    double sum = 0;
    int count = 0;
    for (size_t a = 0; a < s.packing.positions.size(); ++a) {
        const Vec3& x = s.packing.positions[a];
        if ((x - s.lo).minCoeff() < 0.03 || (s.hi - x).minCoeff() < 0.03) continue;
        const double share = sphereVolume(s.packing.radii[a]) / core.solidFractions()[a];
        sum += core.ballForces()[a][2] / (-share * gz);
        ++count;
    }
    std::printf("work model, linear u: interior balls' force / (-(V/phi) grad u) = %.3f over %d balls\n", sum / count, count);
    Vec3 total = Vec3::Zero();
    for (const auto& f : core.ballForces()) total += f;
    std::printf("work model, linear u: all balls' force / (-V grad u) = %.3f\n", total[2] / (-(s.hi - s.lo).prod() * gz));
    const FluidCore imaged = coreWithPressure(s, ForceModel::Work, [&](const Vec3& x) { return 1e4 + gz * x[2]; }, true);
    Vec3 totalImaged = Vec3::Zero();
    for (const auto& f : imaged.ballForces()) totalImaged += f;
    std::printf("work model with wall images, linear u: all balls' force / (-V grad u) = %.3f\n",
                totalImaged[2] / (-(s.hi - s.lo).prod() * gz));
    EXPECT_GT(count, 100);
    EXPECT_NEAR(sum / count, 1.0, 0.25);
}

TEST(PoreForce, WallImagesCarryALinearFieldThroughADrainedWallAndFlattenItAtAClosedOne) {
    // With wallImages the spheres by a plane wall fit their pressure gradient to the images of their members
    // too: reflected oddly about a drained wall's pressure (the field goes on through it), evenly at a closed
    // wall (no flux: the normal gradient vanishes there). The layer of balls touching the wall shows it.
    const BoxScene s = boxScene(1500, 0.005, 0.58, Vec3(1, 1, 2), 42);
    const double u0 = 2e4;
    const FluidCore uniform = coreWithPressure(s, ForceModel::Consistent, [&](const Vec3&) { return u0; }, true);
    double worst = 0;
    for (const auto& f : uniform.ballForces()) worst = std::max(worst, f.norm());
    EXPECT_LT(worst, 1e-9 * u0 * 0.005 * 0.005);
    EXPECT_NEAR(uniform.wallForces()[4].norm() / faceArea(s, 4), u0, 1e-9 * u0);
    const double gz = 1e5;
    auto field = [&](const Vec3& x) { return 1e4 + gz * x[2]; };
    BoxScene drained = s;
    drained.walls[5].drained = true;
    drained.walls[5].drainedPressure = field(s.hi);
    const FluidCore core = coreWithPressure(drained, ForceModel::Consistent, field, true);
    auto layer = [&](bool top) {  // the layer's force over its seepage force
        double force = 0, seepage = 0;
        for (size_t a = 0; a < s.packing.positions.size(); ++a) {
            const double z = s.packing.positions[a][2];
            if ((top ? s.hi[2] - z : z - s.lo[2]) > 1.5 * 0.005) continue;
            force += core.ballForces()[a][2];
            seepage += -sphereVolume(s.packing.radii[a]) / core.solidFractions()[a] * gz;
        }
        return force / seepage;
    };
    double interior = 0;
    int count = 0;
    for (size_t a = 0; a < s.packing.positions.size(); ++a) {
        const Vec3& x = s.packing.positions[a];
        if ((x - s.lo).minCoeff() < 0.03 || (s.hi - x).minCoeff() < 0.03) continue;
        interior += core.ballForces()[a][2] / (-sphereVolume(s.packing.radii[a]) / core.solidFractions()[a] * gz);
        ++count;
    }
    std::printf("wall images, linear u: layer at the drained wall %.3f, at the closed one %.3f, interior %.3f of the "
                "seepage force\n", layer(true), layer(false), interior / count);
    EXPECT_NEAR(interior / count, 1.0, 1e-6);  // no image reaches the interior's spheres: the plain fit there
    EXPECT_NEAR(layer(true), 1.0, 0.1);
    // Even images: a ball at height r above the wall sees the field |z| fitted over -2r..4r, whose slope is
    // about half the field's (the least-squares slope of |z| on that range, 0.48).
    EXPECT_NEAR(layer(false), 0.5, 0.2);
}

TEST(PoreForce, AtADrainedWallTheBallsTakeWhatTheWallDoesNot) {
    // A uniform pressure u0 in a box whose top wall is drained at 0: the wall takes nothing, and the unresolved
    // layer in which the pressure drops to 0 pushes the balls whose spheres cut it onto it with u0 x area (the
    // force the wall would take if it were closed), so the fluid's forces on balls and walls sum to zero. With
    // wall images the images' odd pressures do the pushing, through the fitted gradients (0.88 of it, measured).
    const BoxScene s = boxScene(1500, 0.005, 0.58, Vec3(1, 1, 2), 42);
    const double u0 = 2e4;
    BoxScene drained = s;
    drained.walls[5].drained = true;
    for (bool images : {false, true}) {
        const FluidCore core = coreWithPressure(drained, ForceModel::Consistent, [&](const Vec3&) { return u0; }, images);
        Vec3 balls = Vec3::Zero(), walls = Vec3::Zero();
        for (const auto& f : core.ballForces()) balls += f;
        for (const auto& f : core.wallForces()) walls += f;
        const double expected = u0 * faceArea(s, 5);
        std::printf("uniform u, top drained, images %d: balls' force along the wall's outward normal %.3f of u0 x "
                    "area, sum of all %.3f of it\n", int(images), balls[2] / expected, (balls + walls).norm() / expected);
        EXPECT_NEAR(core.wallForces()[5].norm(), 0.0, 1e-12 * expected);
        EXPECT_NEAR(balls[2] / expected, 1.0, images ? 0.2 : 1e-6) << "images " << images;
        EXPECT_LT((balls + walls).norm() / expected, images ? 0.2 : 1e-6) << "images " << images;
    }
}

TEST(PoreForce, WorkModelCouplingIsSymmetricTheConsistentOneIsNot) {
    // Undrained, u_A = -M eps_A(x): the force's derivative K_ij = -dF_i/dx_j is the stiffness the fluid adds.
    // A conservative coupling has K symmetric; the seepage force's is not (so an undamped run gains energy).
    // Graded balls too: the fit weighs members by volume, and the force is the weighted log-volume's gradient.
    for (double spread : {0.0, 0.4}) {
    const BoxScene s = boxScene(300, 0.005, 0.58, Vec3(1, 1, 1), 7, spread);
    auto stiffness = [&](ForceModel model, size_t i, size_t j, int axis, bool images = false) {
        FluidCore core = undrainedCore(s, model, images);
        std::vector<Vec3> moved = s.packing.positions;
        const double h = 1e-7;
        moved[j][axis] += h;
        core.step(moved, wallPositions(s.walls), 1e-6);
        return -core.ballForces()[i][axis] / h;
    };
    // Two neighbours in the middle of the box.
    size_t i = 0, j = 0;
    double best = 1e9;
    const Vec3 mid = 0.5 * (s.lo + s.hi);
    for (size_t a = 0; a < s.packing.positions.size(); ++a)
        if ((s.packing.positions[a] - mid).norm() < best) best = (s.packing.positions[a] - mid).norm(), i = a;
    best = 1e9;
    for (size_t b = 0; b < s.packing.positions.size(); ++b) {
        const double d = (s.packing.positions[b] - s.packing.positions[i]).norm();
        if (b != i && d < best) best = d, j = b;
    }
    // And two at the bottom wall, where the wall images keep the work model's coupling symmetric too (the
    // foot point moves with the sphere's own ball, the images with their balls).
    size_t p = 0, q = 0;
    best = 1e9;
    for (size_t a = 0; a < s.packing.positions.size(); ++a)
        for (size_t b = a + 1; b < s.packing.positions.size(); ++b) {
            const double d = (s.packing.positions[b] - s.packing.positions[a]).norm();
            const double height = std::max(s.packing.positions[a][2], s.packing.positions[b][2]) - s.lo[2];
            if (height < 1.5 * s.packing.radii[a] && d < best) best = d, p = a, q = b;
        }
    for (int axis = 0; axis < 3; ++axis) {
        const double wij = stiffness(ForceModel::Work, p, q, axis, true), wji = stiffness(ForceModel::Work, q, p, axis, true);
        const double cij = stiffness(ForceModel::Consistent, p, q, axis, true), cji = stiffness(ForceModel::Consistent, q, p, axis, true);
        const double oij = stiffness(ForceModel::Consistent, p, q, axis), oji = stiffness(ForceModel::Consistent, q, p, axis);
        std::printf("spread %.1f, axis %d, at a wall, wall images: work K_ij %.4g K_ji %.4g; consistent K_ij %.4g K_ji %.4g "
                    "(without images %.4g, %.4g)\n", spread, axis, wij, wji, cij, cji, oij, oji);
        EXPECT_NEAR(wij, wji, 0.02 * std::abs(wij) + 1e-9);
    }
    for (int axis = 0; axis < 3; ++axis) {
        const double wij = stiffness(ForceModel::Work, i, j, axis), wji = stiffness(ForceModel::Work, j, i, axis);
        const double cij = stiffness(ForceModel::Consistent, i, j, axis), cji = stiffness(ForceModel::Consistent, j, i, axis);
        std::printf("spread %.1f, axis %d: work K_ij %.4g K_ji %.4g; consistent K_ij %.4g K_ji %.4g\n", spread, axis, wij,
                    wji, cij, cji);
        EXPECT_NEAR(wij, wji, 0.02 * std::abs(wij) + 1e-9);
        EXPECT_GT(std::abs(cij - cji), 0.05 * std::max(std::abs(cij), std::abs(cji)));
    }
    }
}

// A rattler of a graded packing: a fine ball in a lattice void, whose own sphere (the paper's 2 r) holds no
// other ball, so it is sparse and its gradient comes from its linked spheres (linkedPressureGradient). Sealed,
// moving by d it compresses the spheres of the neighbours it approaches and expands those it leaves: the
// seepage force on it must oppose d, and be the slope of the plane through its face neighbours' pressures.
// (The mean of the neighbours' own gradients, the former rule, gives it a small part of that here, since those
// spheres weigh the fine ball by its volume, and fails this test.) A linear field gives it the seepage force of
// that field.
TEST(PoreForce, ASparseSphereTakesTheGradientOfItsLinkedSpheresPressures) {
    const double r = 0.01, fine = 0.1 * r;
    const RattlerLattice lattice = rattlerLattice(r, fine);
    const std::vector<Vec3>& pos = lattice.pos;
    const std::vector<double>& radius = lattice.radius;
    const Index centre = lattice.centre;
    Parameters p = paperParameters();
    p.darcy = false;
    p.sphereRadius = SphereRadiusRule::Ball;
    const double volume = 4.0 / 3.0 * pi * fine * fine * fine;
    {
        FluidCore core(p);
        core.setBalls(pos, radius);
        core.setWalls({});
        const Vec3 g(2e5, -1e5, 3e5);  // Pa/m
        std::vector<double> u;
        for (const auto& x : pos) u.push_back(1e4 + g.dot(x));
        core.setPressures(u);
        core.step(pos, {}, 0.0);
        ASSERT_TRUE(core.sparse()[centre]);
        const Vec3 expected = -(volume / core.solidFractions()[centre]) * g;
        EXPECT_LT((core.ballForces()[centre] - expected).norm(), 1e-9 * expected.norm());
    }
    FluidCore core(p);
    core.setBalls(pos, radius);
    core.setWalls({});
    core.step(pos, {}, 0.0);
    const Vec3 d = Vec3(0.3, -0.2, 0.1) * (0.1 * r);
    std::vector<Vec3> moved = pos;
    moved[centre] += d;
    core.step(moved, {}, 0.0);
    ASSERT_TRUE(core.sparse()[centre]);
    const Vec3 f = core.ballForces()[centre];
    const double cosine = f.dot(d) / (f.norm() * d.norm());
    EXPECT_LT(cosine, -0.999);
    // The plane through the six face neighbours' pressures, u_b = -Ew eps_b at x_b = +-2 r e_i, has the slope
    // (u_+ - u_-) / (4 r) along each axis: they are its only linked spheres (the next are 2.8 r away).
    Vec3 slope;
    for (int i = 0; i < 3; ++i) {
        const Index plus = centre + Index(i == 0 ? 49 : i == 1 ? 7 : 1), minus = centre - Index(i == 0 ? 49 : i == 1 ? 7 : 1);
        slope[i] = (core.pressures()[plus] - core.pressures()[minus]) / (4 * r);
    }
    const Vec3 expected = -(volume / core.solidFractions()[centre]) * slope;
    std::printf("sealed rattler moved by d: force . d / (|force| |d|) = %.6f, |force| / the face neighbours' plane's "
                "= %.6f\n", cosine, f.norm() / expected.norm());
    EXPECT_LT((f - expected).norm(), 0.05 * expected.norm());
}
