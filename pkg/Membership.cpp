#include "Membership.hpp"
#include "ThreadBlock.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

namespace {
// Either ball cuts the other's sphere.
double linkCutoff(double rA, double rhoA, double rB, double rhoB) { return std::max(rhoA + rB, rhoB + rA); }

}  // namespace

bool Membership::candidatesStale(const std::vector<Vec3>& pos, const std::vector<Wall>& walls) const {
    if (!valid_ || pos.size() != builtPos_.size() || walls.size() != builtWallPos_.size()) return true;
    double maxBall2 = 0, maxWall2 = 0;
    for (size_t i = 0; i < pos.size(); ++i) maxBall2 = std::max(maxBall2, (pos[i] - builtPos_[i]).squaredNorm());
    for (size_t w = 0; w < walls.size(); ++w) maxWall2 = std::max(maxWall2, (walls[w].position - builtWallPos_[w]).squaredNorm());
    const double maxBall = std::sqrt(maxBall2), maxWall = std::sqrt(maxWall2);
    // Two balls can close in by twice the largest move; a ball and a wall by the sum of theirs.
    return 2 * maxBall >= skin_ || maxBall + maxWall >= skin_;
}

void Membership::rebuildCandidates(const std::vector<Vec3>& pos, const std::vector<double>& radius,
                                   const std::vector<double>& rho, const std::vector<Wall>& walls) {
    const Index n = Index(pos.size());
    const double rMax = n ? *std::max_element(radius.begin(), radius.end()) : 0;
    const double rhoMax = n ? *std::max_element(rho.begin(), rho.end()) : 0;
    grid_.build(pos, rhoMax + rMax + skin_);
    std::vector<Index>& start = links_.start;
    std::vector<Index>& cand = links_.other;
    start.assign(n + 1, 0);
    std::vector<std::vector<Index>> found(n);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        auto& list = found[a];
        grid_.forEachNear(pos[a], [&](Index b) {
            if (b == a) return;
            const double cut = linkCutoff(radius[a], rho[a], radius[b], rho[b]) + skin_;
            if ((pos[a] - pos[b]).squaredNorm() < cut * cut) list.push_back(b);
        });
        std::sort(list.begin(), list.end());
    }
    for (Index a = 0; a < n; ++a) start[a + 1] = start[a] + Index(found[a].size());
    cand.resize(start[n]);
    for (Index a = 0; a < n; ++a) std::copy(found[a].begin(), found[a].end(), cand.begin() + start[a]);

    candWallStart_.assign(n + 1, 0);
    candWall_.clear();
    for (Index a = 0; a < n; ++a) {
        const double reach = rho[a] + skin_;
        for (Index w = 0; w < Index(walls.size()); ++w)
            if ((walls[w].closestPoint(pos[a]) - pos[a]).squaredNorm() < reach * reach) candWall_.push_back(w);
        candWallStart_[a + 1] = Index(candWall_.size());
    }
    builtPos_ = pos;
    builtWallPos_.resize(walls.size());
    for (size_t w = 0; w < walls.size(); ++w) builtWallPos_[w] = walls[w].position;
    valid_ = true;
}

bool Membership::update(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& radius,
                        const std::vector<double>& rho, const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp,
                        double skinLength) {
    bool rebuilt = false;
    if (skinLength != skin_) valid_ = false;
    skin_ = skinLength;
    if (candidatesStale(pos, walls)) {
        rebuildCandidates(pos, radius, rho, walls);
        rebuilt = true;
    }
    const Index n = Index(pos.size());
    SphereLinks& L = links_;
    const size_t m = L.other.size();
    L.distance.resize(m);
    L.link.resize(m);
    L.member.resize(m);
    long members = 0, links = 0;
    const Index* start = L.start.data();
    const Index* other = L.other.data();
    double* distance = L.distance.data();
    unsigned char* linkFlag = L.link.data();
    unsigned char* memberFlag = L.member.data();
#pragma omp parallel for schedule(static) reduction(+ : members, links)
    for (Index a = 0; a < n; ++a) {
        const Vec3 pa = pos[a], da = disp[a];
        const double ra = radius[a], rhoA = rho[a];
        long nl = 0, nm = 0;
        for (Index k = start[a]; k < start[a + 1]; ++k) {
            const Index b = other[k];
            const double rb = radius[b];
            const Vec3 rel = pa - pos[b];
            distance[k] = rel.norm();
            // Membership is judged half way through the increment: judged at its end, a ball moving in
            // would count with its inward motion and one moving out would not count at all, so that
            // jiggling balls ratchet the fitted strain towards compression.
            const double mid = (rel - 0.5 * (da - disp[b])).norm();
            const bool isLink = mid < linkCutoff(ra, rhoA, rb, rho[b]);
            const bool isMember = mid < rhoA + rb;
            linkFlag[k] = isLink;
            memberFlag[k] = isMember;
            nl += isLink;
            nm += isMember;
        }
        links += nl;
        members += nm;
    }
    L.linkCount = links;
    L.memberCount = members;

    refreshWalls(pos, disp, rho, walls, wallDisp);
    return rebuilt;
}

void Membership::refreshWalls(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& sphereRadius,
                              const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp) {
    const Index n = Index(pos.size());
    SphereLinks& L = links_;
    const size_t nw = walls.size();
    L.wallMaskValid = nw <= 64;
    L.wallMask.assign(L.wallMaskValid ? n : 0, 0ull);
    L.wallStart.assign(n + 1, 0);
    halfwayWallPos_.resize(nw);
    for (size_t w = 0; w < nw; ++w) halfwayWallPos_[w] = walls[w].position - 0.5 * wallDisp[w];
    // Each thread takes a contiguous block of spheres and collects its wall entries; joining the blocks in
    // thread order gives the serial order whatever the thread count (as the Darcy network's images do).
#pragma omp parallel
    {
        const ThreadBlock block = threadBlock(n);
        const Index lo = block.lo, hi = block.hi;
#pragma omp single
        threadWalls_.resize(block.threads);
        WallEntries& mine = threadWalls_[block.thread];
        mine.wall.clear();
        mine.distance.clear();
        mine.foot.clear();
        mine.outward.clear();
        for (Index a = lo; a < hi; ++a) {
            const Index before = Index(mine.wall.size());
            if (candWallStart_[a + 1] > candWallStart_[a]) {
                const double rho = sphereRadius[a];
                const Vec3 xMid = pos[a] - 0.5 * disp[a];
                for (Index c = candWallStart_[a]; c < candWallStart_[a + 1]; ++c) {
                    const Index wi = candWall_[c];
                    const Wall& w = walls[wi];
                    if ((w.closestPointAt(xMid, halfwayWallPos_[wi]) - xMid).norm() >= rho) continue;
                    const Vec3 foot = w.closestPoint(pos[a]);
                    const Vec3 toWall = foot - pos[a];
                    const double dist = toWall.norm();
                    Vec3 out = (w.shape == Wall::Shape::Plane) ? Vec3(-w.normal) : Vec3(dist > 1e-12 * rho ? Vec3(toWall / dist) : Vec3(-w.normal));
                    mine.wall.push_back(wi);
                    mine.distance.push_back(dist);
                    mine.foot.push_back(foot);
                    mine.outward.push_back(out);
                    if (L.wallMaskValid) L.wallMask[a] |= 1ull << wi;
                }
            }
            L.wallStart[a + 1] = Index(mine.wall.size()) - before;  // a count until the prefix sum below
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index a = 0; a < n; ++a) L.wallStart[a + 1] += L.wallStart[a];
            const size_t total = size_t(L.wallStart[n]);
            L.wall.resize(total);
            L.wallDistance.resize(total);
            L.wallFoot.resize(total);
            L.wallOutward.resize(total);
        }
        const Index at = L.wallStart[lo];
        std::copy(mine.wall.begin(), mine.wall.end(), L.wall.begin() + at);
        std::copy(mine.distance.begin(), mine.distance.end(), L.wallDistance.begin() + at);
        std::copy(mine.foot.begin(), mine.foot.end(), L.wallFoot.begin() + at);
        std::copy(mine.outward.begin(), mine.outward.end(), L.wallOutward.begin() + at);
    }
}

std::vector<Vec3> wallInwardNormals(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<Wall>& walls) {
    std::vector<Vec3> inward(walls.size(), Vec3::Zero());
    std::vector<double> side(walls.size(), 0.0);
    const Index n = Index(pos.size());
    for (Index a = 0; a < n; ++a)
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const Wall& w = walls[L.wall[k]];
            side[L.wall[k]] += (pos[a] - L.wallFoot[k]).dot(w.normal);
        }
    for (size_t w = 0; w < walls.size(); ++w) {
        if (walls[w].shape == Wall::Shape::Plane) inward[w] = walls[w].normal;
        else if (side[w] != 0) inward[w] = side[w] > 0 ? walls[w].normal : Vec3(-walls[w].normal);
    }
    return inward;
}
}  // namespace msflow
