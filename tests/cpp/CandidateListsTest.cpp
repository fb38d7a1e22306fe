// Candidate lists: after local rebuilds around fast balls (and the full rebuilds between) the membership
// equals a fresh search's exactly; a ball far away neither sizes the grid nor changes the others' spheres.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

#include "Membership.hpp"
#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {
// Every link of every sphere, with its member flag, and every wall entry: what the strain fit and the Darcy
// network read from the membership (candidates that are not links are not compared: they are only a superset).
std::set<std::tuple<Index, Index, bool>> linkSet(const SphereLinks& L) {
    std::set<std::tuple<Index, Index, bool>> s;
    for (Index a = 0; a + 1 < Index(L.start.size()); ++a)
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
            if (L.link[k]) s.emplace(a, L.other[k], bool(L.member[k]));
    return s;
}

std::set<std::pair<Index, Index>> wallSet(const SphereLinks& L) {
    std::set<std::pair<Index, Index>> s;
    for (Index a = 0; a + 1 < Index(L.wallStart.size()); ++a)
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) s.emplace(a, L.wall[k]);
    return s;
}

// Link lists must stay sorted: the sums over them then run in the same order as after a fresh search.
bool sorted(const SphereLinks& L) {
    for (Index a = 0; a + 1 < Index(L.start.size()); ++a)
        if (!std::is_sorted(L.other.begin() + L.start[a], L.other.begin() + L.start[a + 1])) return false;
    return true;
}
}  // namespace

TEST(CandidateLists, LocalRebuildsAroundFastBallsGiveTheMembershipOfAFreshSearch) {
    BoxScene s = boxScene(1500, 1.0, 0.55, Vec3(1, 1, 1), 7);
    const Index n = Index(s.packing.positions.size());
    const std::vector<double>& r = s.packing.radii;
    const std::vector<double> rho(r.begin(), r.end());
    std::vector<double> sphere(n);
    for (Index i = 0; i < n; ++i) sphere[i] = 2 * r[i];
    const double skin = 0.1;
    std::vector<Vec3> pos = s.packing.positions, disp(n, Vec3::Zero());
    std::vector<Vec3> wallDisp(s.walls.size(), Vec3::Zero());
    Membership kept;
    kept.update(pos, disp, r, sphere, s.walls, wallDisp, skin, skin);

    std::mt19937_64 gen(3);
    std::normal_distribution<double> jitter(0.0, 0.04 * skin);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_int_distribution<Index> pick(0, n - 1);
    int local = 0, full = 0;
    for (int round = 0; round < 40; ++round) {
        // Most balls creep (they turn fast one by one as their creep adds up); a few jump by up to 1.5 skins,
        // some towards a neighbour; the top wall creeps down.
        for (Index i = 0; i < n; ++i) disp[i] = Vec3(jitter(gen), jitter(gen), jitter(gen));
        for (int j = 0; j < 20; ++j) disp[pick(gen)] = 1.5 * skin * Vec3(unit(gen), unit(gen), unit(gen)).normalized() * std::abs(unit(gen));
        for (Index i = 0; i < n; ++i) pos[i] += disp[i];
        wallDisp.assign(s.walls.size(), Vec3::Zero());
        wallDisp[5] = Vec3(0, 0, -0.03 * skin);
        s.walls[5].position += wallDisp[5];

        const CandidateChange c = kept.update(pos, disp, r, sphere, s.walls, wallDisp, skin, skin);
        local += !c.rebuilt && c.refound > 0;
        full += c.rebuilt;
        Membership fresh;
        fresh.update(pos, disp, r, sphere, s.walls, wallDisp, skin, skin);
        ASSERT_EQ(linkSet(kept.links()), linkSet(fresh.links())) << "round " << round;
        ASSERT_EQ(wallSet(kept.links()), wallSet(fresh.links())) << "round " << round;
        ASSERT_TRUE(sorted(kept.links()));
        ASSERT_EQ(kept.links().memberCount, fresh.links().memberCount);
    }
    // The fast balls were searched alone in most rounds; the wall's creep (s/2 in 17 rounds) forces a full one
    // now and then.
    EXPECT_GE(local, 30);
    EXPECT_LE(full, 4);
    EXPECT_GE(full, 1);
}

TEST(CandidateLists, AFastBallDoesNotRebuildEveryonesLists) {
    BoxScene s = boxScene(800, 1.0, 0.55, Vec3(1, 1, 1), 5);
    const Index n = Index(s.packing.positions.size());
    std::vector<double> sphere(n);
    for (Index i = 0; i < n; ++i) sphere[i] = 2 * s.packing.radii[i];
    std::vector<Vec3> pos = s.packing.positions, disp(n, Vec3::Zero());
    const std::vector<Vec3> wallDisp(s.walls.size(), Vec3::Zero());
    Membership m;
    EXPECT_TRUE(m.update(pos, disp, s.packing.radii, sphere, s.walls, wallDisp, 0.1, 0.1).rebuilt);
    for (int k = 0; k < 10; ++k) {
        disp.assign(n, Vec3::Zero());
        disp[17] = Vec3(0.3, 0, 0);  // one ball flying across the box, 3 skins per update
        pos[17] += disp[17];
        const CandidateChange c = m.update(pos, disp, s.packing.radii, sphere, s.walls, wallDisp, 0.1, 0.1);
        EXPECT_FALSE(c.rebuilt);
        EXPECT_EQ(c.refound, 1);
    }
}

TEST(CellGrid, AStrayPointNeitherSizesTheGridNorHidesANeighbour) {
    std::vector<Vec3> pts = randomCloud(3000, 11);
    pts.push_back(Vec3(1e3, -2e3, 5e2));
    CellGrid grid;
    grid.build(pts, 0.08);
    EXPECT_DOUBLE_EQ(grid.cellSize(), 0.08);
    EXPECT_LE(grid.cellCount(), 2 * Index(pts.size()));
    // Every pair closer than the cell size is visited (brute force over all pairs, the stray point included).
    const Index n = Index(pts.size());
    for (Index i = 0; i < n; ++i) {
        std::set<Index> seen;
        grid.forEachNear(pts[i], [&](Index j) { seen.insert(j); });
        for (Index j = 0; j < n; ++j) {
            if ((pts[i] - pts[j]).norm() < 0.08) {
                ASSERT_TRUE(seen.count(j)) << i << " " << j;
            }
        }
    }
}

// The search by rows of cells within a reach, for reaches from a fraction of a cell to several cells, with
// stray points on both sides of the cloud (clamped into boundary cells, which must count as unbounded) and
// two of them close to each other far outside: every point within the reach is visited, and each only once.
TEST(CellGrid, EveryPointWithinTheReachIsVisitedOnce) {
    std::vector<Vec3> pts = randomCloud(2000, 5);
    pts.push_back(Vec3(1e3, -2e3, 5e2));
    pts.push_back(Vec3(1e3 + 0.01, -2e3, 5e2));
    pts.push_back(Vec3(-40, 0.5, 0.5));
    CellGrid grid;
    grid.build(pts, 0.05);
    const Index n = Index(pts.size());
    for (double reach : {0.03, 0.05, 0.1, 0.23}) {
        for (Index i = 0; i < n; i += 7) {
            std::vector<int> visits(n, 0);
            grid.forEachRunWithin(pts[i], reach, [&](Index first, Index end) {
                for (Index k = first; k < end; ++k) ++visits[grid.pointAt(k)];
            });
            for (Index j = 0; j < n; ++j) {
                ASSERT_LE(visits[j], 1) << reach << " " << i << " " << j;
                if ((pts[i] - pts[j]).norm() < reach) {
                    ASSERT_EQ(visits[j], 1) << reach << " " << i << " " << j;
                }
            }
        }
        for (Index i = n - 3; i < n; ++i) {  // the strays themselves
            std::vector<int> visits(n, 0);
            grid.forEachRunWithin(pts[i], reach, [&](Index first, Index end) {
                for (Index k = first; k < end; ++k) ++visits[grid.pointAt(k)];
            });
            for (Index j = 0; j < n; ++j) {
                if ((pts[i] - pts[j]).norm() < reach) {
                    ASSERT_EQ(visits[j], 1) << reach << " " << i << " " << j;
                }
            }
        }
    }
}

TEST(CandidateLists, ABallFarAwayLeavesTheOtherSpheresAsTheyWere) {
    BoxScene s = boxScene(1000, 1.0, 0.55, Vec3(1, 1, 1), 9);
    const Index n = Index(s.packing.positions.size());
    std::vector<double> r = s.packing.radii, sphere(n);
    for (Index i = 0; i < n; ++i) sphere[i] = 2 * r[i];
    std::vector<Vec3> pos = s.packing.positions, disp(n, Vec3::Zero());
    const std::vector<Vec3> wallDisp(s.walls.size(), Vec3::Zero());
    Membership plain;
    plain.update(pos, disp, r, sphere, s.walls, wallDisp, 0.1, 0.1);
    pos.push_back(Vec3(1e4, 1e4, 1e4));
    disp.push_back(Vec3::Zero());
    r.push_back(1.0);
    sphere.push_back(2.0);
    Membership stray;
    stray.update(pos, disp, r, sphere, s.walls, wallDisp, 0.1, 0.1);
    auto links = linkSet(stray.links());
    for (auto it = links.begin(); it != links.end();) it = (std::get<0>(*it) == n || std::get<1>(*it) == n) ? links.erase(it) : std::next(it);
    EXPECT_EQ(links, linkSet(plain.links()));
    EXPECT_EQ(stray.links().start[n + 1] - stray.links().start[n], 0);
}

TEST(CandidateLists, ASlowPartnerCrossingItsRecordIsStillFoundAfterALocalRebuild) {
    // The case behind the 1.5 skin search of a fast ball: ball a creeps s/2 one way, fast ball f is searched
    // again, then a creeps back s/2 the other way (s from where f found it, still slow from its own record)
    // and f creeps s/2 towards it. Link cutoff 3 (radius 1, sphere 2), skin 0.1; ten balls far off keep the
    // fast share below a full rebuild's.
    const double s = 0.1;
    std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(10, 0, 0)};
    for (int k = 0; k < 10; ++k) pos.push_back(Vec3(100 + 10 * k, 50, 50));
    const Index n = Index(pos.size());
    const std::vector<double> r(n, 1.0), sphere(n, 2.0);
    const std::vector<Vec3> still(n, Vec3::Zero());
    const std::vector<Wall> noWalls;
    const std::vector<Vec3> noWallDisp;
    Membership m;
    m.update(pos, still, r, sphere, noWalls, noWallDisp, s, s);
    pos[0] = Vec3(-0.49 * s, 0, 0);
    pos[1] = pos[0] + Vec3(3 + 1.2 * s, 0, 0);  // farther than cutoff + s, nearer than cutoff + 1.5 s
    EXPECT_EQ(m.update(pos, still, r, sphere, noWalls, noWallDisp, s, s).refound, 1);
    EXPECT_EQ(m.links().linkCount, 0);
    pos[0] = Vec3(0.49 * s, 0, 0);
    pos[1] -= Vec3(0.49 * s, 0, 0);  // now 3 - 0.26 s apart: a link
    const CandidateChange c = m.update(pos, still, r, sphere, noWalls, noWallDisp, s, s);
    EXPECT_FALSE(c.rebuilt);
    EXPECT_EQ(c.refound, 0);
    EXPECT_EQ(m.links().linkCount, 2);  // a-f and f-a
}
