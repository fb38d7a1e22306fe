// Measurement-sphere membership: for every ball A, the balls and walls that intersect its measurement
// sphere (radius rho_A, see SphereRadius.hpp). The exact lists are refreshed at every fluid update from
// candidate lists kept between rebuilds (CandidateLists.hpp).
#pragma once
#include <vector>

#include "CandidateLists.hpp"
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
    // Bit w set if sphere A cuts wall w (only kept when there are at most 64 walls: wallMaskValid).
    std::vector<unsigned long long> wallMask;
    bool wallMaskValid = false;
    bool cutsWall(Index a, Index w) const {
        if (wallMaskValid) return (wallMask[a] >> w) & 1ull;
        for (Index k = wallStart[a]; k < wallStart[a + 1]; ++k)
            if (wall[k] == w) return true;
        return false;
    }
};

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
    double skin() const { return candidates_.skin(); }

private:
    void refreshWalls(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& sphereRadius,
                      const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp);
    // One thread's wall entries while refreshWalls runs (scratch, kept to reuse its memory).
    struct WallEntries {
        std::vector<Index> wall;
        std::vector<double> distance;
        std::vector<Vec3> foot, outward;
    };
    std::vector<WallEntries> threadWalls_;
    CandidateLists candidates_;
    std::vector<Vec3> halfwayWallPos_, midPos_;
    std::vector<Wall> midWalls_;
    SphereLinks links_;
};

// Normal of each wall oriented into the fluid: a plane's own normal; for a facet, its normal turned towards
// the side its member spheres are on (zero for a facet no sphere reaches).
std::vector<Vec3> wallInwardNormals(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<Wall>& walls);
}  // namespace msflow
