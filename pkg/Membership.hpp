// Measurement-sphere membership: for every ball A, the balls and walls that intersect its measurement
// sphere (radius rho_A, see SphereRadius.hpp). The exact lists are refreshed at every fluid update from
// candidate lists kept between rebuilds (CandidateLists.hpp).
#pragma once
#include <vector>

#include "CandidateLists.hpp"
#include "Partition.hpp"
#include "SpatialOrder.hpp"
#include "Walls.hpp"

namespace msflow {

struct SphereLinks {
    // Candidate balls of sphere A (A itself excluded), CSR: entries start[A] .. start[A+1], kept between
    // rebuilds; distances and flags are refreshed at every update (refreshing beats compacting the lists).
    // link: either ball intersects the other's sphere (symmetric: the Darcy network);
    // member: ball B intersects sphere A (d < rho_A + r_B), the set the strain fit uses (implies link).
    std::vector<Index> start, other;
    std::vector<double> distance;
    std::vector<unsigned char> link, member;
    long memberCount = 0, linkCount = 0;  // totals over all spheres
    // Walls intersecting sphere A, CSR: wallStart[A] .. wallStart[A+1].
    std::vector<Index> wallStart, wall;
    std::vector<double> wallDistance;  // from the sphere centre to the wall's closest point
    std::vector<Vec3> wallFoot;        // that closest point
    std::vector<Vec3> wallOutward;     // unit normal pointing out of the fluid, away from the sphere centre
    // Only with mirror members (Membership::setMirrors): the images of balls (A's own included) across the
    // plane walls sphere A cuts, and across two or three of them at once (a box's edges and corners), whose
    // image cuts sphere A. CSR: mirrorStart[A] .. mirrorStart[A+1]; mirrorBall is the imaged ball and
    // mirrorMask the set of A's wall entries reflected across, bit j for entry wallStart[A] + j, applied in
    // entry order. wallMirrored[k] marks the plane entries, whose wall is then represented by the images
    // instead of its foot point.
    std::vector<Index> mirrorStart, mirrorBall;
    std::vector<unsigned char> mirrorMask, wallMirrored;
    bool mirrors() const { return !mirrorStart.empty(); }
    // The spheres in the caller's order (SpatialOrder::innerOf; empty: the core's order is the caller's). Sums
    // over spheres run in it (forEachInCallerOrder), and each sphere's ball lists are in it, so that the
    // core's layout never changes a result.
    std::vector<Index> byCaller;
    // Bit w set if sphere A cuts wall w (only kept when there are at most 64 walls: wallMaskValid).
    std::vector<unsigned long long> wallMask;
    bool wallMaskValid = false;
    // The core's share of the cell when it holds part of one (Partition.hpp); null: the whole cell. Sums over the
    // cell take the owned spheres, then every core's.
    const Partition* partition = nullptr;
    const Partition& part() const { return partition ? *partition : wholeCell(); }
    bool cutsWall(Index a, Index w) const {
        if (wallMaskValid) return (wallMask[a] >> w) & 1ull;
        for (Index k = wallStart[a]; k < wallStart[a + 1]; ++k)
            if (wall[k] == w) return true;
        return false;
    }
};

// Calls f(k) for each of sphere a's wall entries k in mask (see SphereLinks::mirrorMask), in entry order.
template <class F>
void forEachReflection(const SphereLinks& L, Index a, unsigned mask, F&& f) {
    for (Index j = 0; mask; ++j, mask >>= 1)
        if (mask & 1u) f(L.wallStart[a] + j);
}
// Image of point x across those planes, the plane of entry k through planePoint(k) with unit normal
// L.wallOutward[k].
template <class PlanePoint>
Vec3 imageAcross(const SphereLinks& L, Index a, unsigned mask, Vec3 x, PlanePoint&& planePoint) {
    forEachReflection(L, a, mask, [&](Index k) { x += 2 * (planePoint(k) - x).dot(L.wallOutward[k]) * L.wallOutward[k]; });
    return x;
}
// The displacement of that image when x moves by u and the plane of entry k by wallDisp(k).
template <class WallDisp>
Vec3 imageDisplacement(const SphereLinks& L, Index a, unsigned mask, Vec3 u, WallDisp&& wallDisp) {
    forEachReflection(L, a, mask, [&](Index k) { u -= 2 * (u - wallDisp(k)).dot(L.wallOutward[k]) * L.wallOutward[k]; });
    return u;
}
// A force on the image as it acts on the ball: the transpose of the image's linear part. Reflections about
// planes through the origin are symmetric, and those of a box's walls commute, so their order does not matter.
inline Vec3 forceFromImage(const SphereLinks& L, Index a, unsigned mask, Vec3 f) {
    forEachReflection(L, a, mask, [&](Index k) { f -= 2 * f.dot(L.wallOutward[k]) * L.wallOutward[k]; });
    return f;
}

class Membership {
public:
    // Refreshes the candidates if needed, then the exact links, judged at the middle of the increment
    // (positions pos - disp/2, walls at position - wallDisp/2). Returns what the candidates needed.
    CandidateChange update(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& radius,
                const std::vector<double>& sphereRadius, const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp,
                double minSkin, double maxSkin);
    const SphereLinks& links() const { return links_; }
    // Forget the candidates (the balls or walls were replaced).
    void invalidate() { candidates_.invalidate(); }
    // Whether to list mirror members at plane walls (SphereLinks::mirrorStart). Off: the lists stay empty.
    void setMirrors(bool on) { mirrors_ = on; }
    // The balls' layout (SpatialOrder.hpp): the lists are kept sorted by the caller's index.
    void setOrder(const SpatialOrder& order) {
        links_.byCaller = order.innerOf();
        candidates_.setKeys(order.callerOf());
        candidates_.invalidate();
    }
    double skin() const { return candidates_.skin(); }
    // The core's share of the cell (SphereLinks::partition); it must outlive the links.
    void setPartition(const Partition* partition) { links_.partition = partition; }

private:
    void refreshWalls(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& sphereRadius,
                      const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp);
    void refreshMirrors(const std::vector<double>& radius, const std::vector<double>& sphereRadius);
    bool mirrors_ = false;
    // One thread's wall entries while refreshWalls runs (scratch, kept to reuse its memory).
    struct WallEntries {
        std::vector<Index> wall;
        std::vector<double> distance;
        std::vector<Vec3> foot, outward;
    };
    std::vector<WallEntries> threadWalls_;
    struct MirrorEntries {  // one thread's images while refreshMirrors runs (scratch)
        std::vector<Index> ball;
        std::vector<unsigned char> mask;
    };
    std::vector<MirrorEntries> threadMirrors_;
    CandidateLists candidates_;
    std::vector<Vec3> halfwayWallPos_, midPos_;
    std::vector<Wall> midWalls_;
    SphereLinks links_;
};

// The same links with the balls numbered in the caller's order (SpatialOrder::callerOf) and the spheres in it.
SphereLinks linksInCallerOrder(const SphereLinks& inner, const SpatialOrder& order);

// Normal of each wall oriented into the fluid: a plane's own normal; for a facet, its normal turned towards
// the side its member spheres are on (zero for a facet no sphere reaches).
std::vector<Vec3> wallInwardNormals(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<Wall>& walls);
}  // namespace msflow
