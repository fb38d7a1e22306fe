// Measurement-sphere membership: for every ball A, the balls and walls that intersect its measurement
// sphere (radius rho_A, see SphereRadius.hpp). Candidates come from a cell grid and are kept while nothing has
// moved more than half the skin; the exact lists are refreshed from the candidates at every fluid update.
#pragma once
#include <vector>

#include "CellGrid.hpp"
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
    // (positions pos - disp/2, walls at position - wallDisp/2). Returns true if the candidates were rebuilt.
    bool update(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& radius,
                const std::vector<double>& sphereRadius, const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp,
                double skinLength);
    const SphereLinks& links() const { return links_; }
    // Forget the candidates (the balls or walls were replaced).
    void invalidate() { valid_ = false; }

private:
    bool candidatesStale(const std::vector<Vec3>& pos, const std::vector<Wall>& walls) const;
    void rebuildCandidates(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& sphereRadius,
                           const std::vector<Wall>& walls);
    void refreshWalls(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& sphereRadius,
                      const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp);
    // One thread's wall entries while refreshWalls runs (scratch, kept to reuse its memory).
    struct WallEntries {
        std::vector<Index> wall;
        std::vector<double> distance;
        std::vector<Vec3> foot, outward;
    };
    std::vector<WallEntries> threadWalls_;
    bool valid_ = false;
    double skin_ = 0;
    CellGrid grid_;
    std::vector<Vec3> builtPos_, builtWallPos_, halfwayWallPos_;
    std::vector<Index> candWallStart_, candWall_;
    SphereLinks links_;
};

// Normal of each wall oriented into the fluid: a plane's own normal; for a facet, its normal turned towards
// the side its member spheres are on (zero for a facet no sphere reaches).
std::vector<Vec3> wallInwardNormals(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<Wall>& walls);
}  // namespace msflow
