#include "Membership.hpp"
#include "ThreadBlock.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

namespace {
// Either ball cuts the other's sphere.
double linkCutoff(double rA, double rhoA, double rB, double rhoB) { return std::max(rhoA + rB, rhoB + rA); }

}  // namespace

CandidateChange Membership::update(const std::vector<Vec3>& pos, const std::vector<Vec3>& disp, const std::vector<double>& radius,
                        const std::vector<double>& rho, const std::vector<Wall>& walls, const std::vector<Vec3>& wallDisp,
                        double minSkin, double maxSkin) {
    // The candidates are kept for the positions membership is judged at, half way through the increment: kept
    // for the end positions, they would miss the partners of a ball that jumped farther than the skin.
    const Index n = Index(pos.size());
    midPos_.resize(n);
    for (Index i = 0; i < n; ++i) midPos_[i] = pos[i] - 0.5 * disp[i];
    midWalls_ = walls;
    for (size_t w = 0; w < walls.size(); ++w) midWalls_[w].position = walls[w].position - 0.5 * wallDisp[w];
    const CandidateChange change = candidates_.update(midPos_, radius, rho, midWalls_, minSkin, maxSkin, links_.start, links_.other);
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
    if (mirrors_) refreshMirrors(radius, rho);
    else links_.mirrorStart.clear(), links_.mirrorBall.clear(), links_.mirrorMask.clear(), links_.wallMirrored.clear();
    return change;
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
    const std::vector<Index>& candWallStart = candidates_.wallStart();
    const std::vector<Index>& candWall = candidates_.wall();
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
            if (candWallStart[a + 1] > candWallStart[a]) {
                const double rho = sphereRadius[a];
                const Vec3 xMid = pos[a] - 0.5 * disp[a];
                for (Index c = candWallStart[a]; c < candWallStart[a + 1]; ++c) {
                    const Index wi = candWall[c];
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

// Judged at mid-increment like the members. An image across planes the ball lies inside of is never
// nearer to A than the ball is (for planes whose normals are parallel or perpendicular, as a box's), so the
// images are looked for among A's members and A itself.
void Membership::refreshMirrors(const std::vector<double>& radius, const std::vector<double>& rho) {
    SphereLinks& L = links_;
    const Index n = Index(midPos_.size());
    L.wallMirrored.assign(L.wall.size(), 0);
    L.mirrorStart.assign(n + 1, 0);
    auto visit = [&](Index a, auto&& take) {
        unsigned planes = 0;
        const Index entries = std::min<Index>(L.wallStart[a + 1] - L.wallStart[a], 8);
        const Vec3& xa = midPos_[a];
        Vec3 foot[8];  // the planes at mid-increment, through the sphere centre's foot point
        for (Index j = 0; j < entries; ++j) {
            const Wall& w = midWalls_[L.wall[L.wallStart[a] + j]];
            if (w.shape != Wall::Shape::Plane) continue;
            planes |= 1u << j;
            foot[j] = w.closestPoint(xa);
        }
        if (!planes) return planes;
        auto plane = [&](Index k) -> const Vec3& { return foot[k - L.wallStart[a]]; };
        // Images across several planes only where their reflections commute (normals parallel or
        // perpendicular, as a box's): elsewhere the order of the reflections would matter.
        auto commuting = [&](unsigned mask) {
            for (Index i = 0; i < entries; ++i)
                for (Index j = i + 1; j < entries; ++j)
                    if (((mask >> i) & 1u) && ((mask >> j) & 1u)) {
                        const double c = std::abs(L.wallOutward[L.wallStart[a] + i].dot(L.wallOutward[L.wallStart[a] + j]));
                        if (c > 1e-9 && c < 1 - 1e-9) return false;
                    }
            return true;
        };
        auto consider = [&](Index b) {
            const Vec3& xb = midPos_[b];
            for (unsigned mask = planes; mask; mask = (mask - 1) & planes) {
                if ((mask & (mask - 1)) && !commuting(mask)) continue;
                bool inside = true;
                for (Index j = 0; j < entries && inside; ++j)
                    if ((mask >> j) & 1u) inside = (plane(L.wallStart[a] + j) - xb).dot(L.wallOutward[L.wallStart[a] + j]) > 0;
                if (inside && (xa - imageAcross(L, a, mask, xb, plane)).norm() < rho[a] + radius[b]) take(b, mask);
            }
        };
        consider(a);
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
            if (L.member[k]) consider(L.other[k]);
        return planes;
    };
    // Each thread takes a contiguous block of spheres and collects its images; joining the blocks in thread
    // order gives the serial order whatever the thread count (as refreshWalls does).
#pragma omp parallel
    {
        const ThreadBlock block = threadBlock(n);
        const Index lo = block.lo, hi = block.hi;
#pragma omp single
        threadMirrors_.resize(block.threads);
        MirrorEntries& mine = threadMirrors_[block.thread];
        mine.ball.clear();
        mine.mask.clear();
        for (Index a = lo; a < hi; ++a) {
            const Index before = Index(mine.ball.size());
            const unsigned planes = visit(a, [&](Index b, unsigned mask) {
                mine.ball.push_back(b);
                mine.mask.push_back((unsigned char)mask);
            });
            for (Index j = 0; j < 8; ++j)
                if ((planes >> j) & 1u) L.wallMirrored[L.wallStart[a] + j] = 1;
            L.mirrorStart[a + 1] = Index(mine.ball.size()) - before;  // a count until the prefix sum below
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index a = 0; a < n; ++a) L.mirrorStart[a + 1] += L.mirrorStart[a];
            L.mirrorBall.resize(size_t(L.mirrorStart[n]));
            L.mirrorMask.resize(size_t(L.mirrorStart[n]));
        }
        std::copy(mine.ball.begin(), mine.ball.end(), L.mirrorBall.begin() + L.mirrorStart[lo]);
        std::copy(mine.mask.begin(), mine.mask.end(), L.mirrorMask.begin() + L.mirrorStart[lo]);
    }
}

namespace {
// Rows of a CSR table in the caller's order of its spheres: copy(k, into) copies entry k of the internal table.
template <class Copy>
void reorderRows(const std::vector<Index>& start, const SpatialOrder& order, std::vector<Index>& newStart, Copy&& copy) {
    newStart.clear();
    if (start.empty()) return;
    const Index n = order.size();
    newStart.assign(size_t(n) + 1, 0);
    for (Index j = 0; j < n; ++j) {
        const Index a = order.innerOf()[size_t(j)];
        newStart[size_t(j) + 1] = newStart[size_t(j)] + start[size_t(a) + 1] - start[size_t(a)];
    }
    for (Index j = 0; j < n; ++j) {
        const Index a = order.innerOf()[size_t(j)];
        for (Index k = start[size_t(a)], to = newStart[size_t(j)]; k < start[size_t(a) + 1]; ++k, ++to) copy(k, to);
    }
}
}  // namespace

SphereLinks linksInCallerOrder(const SphereLinks& L, const SpatialOrder& order) {
    SphereLinks out;
    const size_t m = L.other.size(), nw = L.wall.size(), nm = L.mirrorBall.size();
    const std::vector<Index>& caller = order.callerOf();
    out.other.resize(m), out.distance.resize(m), out.link.resize(m), out.member.resize(m);
    reorderRows(L.start, order, out.start, [&](Index k, Index to) {
        out.other[to] = caller[size_t(L.other[k])];
        out.distance[to] = L.distance[k];
        out.link[to] = L.link[k];
        out.member[to] = L.member[k];
    });
    out.memberCount = L.memberCount;
    out.linkCount = L.linkCount;
    out.wall.resize(nw), out.wallDistance.resize(nw), out.wallFoot.resize(nw), out.wallOutward.resize(nw);
    if (!L.wallMirrored.empty()) out.wallMirrored.resize(nw);
    reorderRows(L.wallStart, order, out.wallStart, [&](Index k, Index to) {
        out.wall[to] = L.wall[k];
        out.wallDistance[to] = L.wallDistance[k];
        out.wallFoot[to] = L.wallFoot[k];
        out.wallOutward[to] = L.wallOutward[k];
        if (!L.wallMirrored.empty()) out.wallMirrored[to] = L.wallMirrored[k];
    });
    if (L.mirrors()) {
        out.mirrorBall.resize(nm), out.mirrorMask.resize(nm);
        reorderRows(L.mirrorStart, order, out.mirrorStart, [&](Index k, Index to) {
            out.mirrorBall[to] = caller[size_t(L.mirrorBall[k])];
            out.mirrorMask[to] = L.mirrorMask[k];
        });
    }
    out.wallMaskValid = L.wallMaskValid;
    if (!L.wallMask.empty()) out.wallMask = order.toCaller(L.wallMask);
    return out;
}

std::vector<Vec3> wallInwardNormals(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<Wall>& walls) {
    std::vector<Vec3> inward(walls.size(), Vec3::Zero());
    std::vector<double> side(walls.size(), 0.0);
    const Index n = Index(pos.size());
    forEachOwnedInCallerOrder(L.part(), L.byCaller, n, [&](Index a) {
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            const Wall& w = walls[L.wall[k]];
            side[L.wall[k]] += (pos[a] - L.wallFoot[k]).dot(w.normal);
        }
    });
    L.part().sum(side);
    for (size_t w = 0; w < walls.size(); ++w) {
        if (walls[w].shape == Wall::Shape::Plane) inward[w] = walls[w].normal;
        else if (side[w] != 0) inward[w] = side[w] > 0 ? walls[w].normal : Vec3(-walls[w].normal);
    }
    return inward;
}
}  // namespace msflow
