#include "CandidateLists.hpp"
#include "ThreadBlock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace msflow {

namespace {
// Appends the distinct balls found[0 .. m) to out, sorted by their keys (the caller's indices: SpatialOrder.hpp).
// A search finds a few tens of balls: each is put at its rank, the count of smaller keys, compared as 32-bit
// keys without a branch, which vectorises; this beats std::sort's partitioning and an insertion sort's
// mispredicted branches. Longer lists (a large ball among small ones) go to std::sort, whose cost grows as
// m log m.
void appendSorted(const std::vector<Index>& found, const std::vector<Index>& foundKey, size_t m, Index balls,
                  std::vector<unsigned>& key, std::vector<std::pair<Index, Index>>& pairs, std::vector<Index>& out) {
    const size_t at = out.size();
    out.resize(at + m);
    if (m > 64 || balls > Index(std::numeric_limits<unsigned>::max())) {
        pairs.resize(m);
        for (size_t i = 0; i < m; ++i) pairs[i] = {foundKey[i], found[i]};
        std::sort(pairs.begin(), pairs.end());
        for (size_t i = 0; i < m; ++i) out[at + i] = pairs[i].second;
        return;
    }
    key.resize(std::max(key.size(), m));
    for (size_t i = 0; i < m; ++i) key[i] = unsigned(foundKey[i]);
    for (size_t i = 0; i < m; ++i) {
        const unsigned v = key[i];
        size_t rank = 0;
        for (size_t j = 0; j < m; ++j) rank += key[j] < v;
        out[at + rank] = found[i];
    }
}
}  // namespace

// Appends, sorted by key, every ball b != a within the link cutoff plus margin of position x; returns how many.
Index CandidateLists::searchBalls(Index a, const Vec3& x, double ra, double rhoA, double margin, ThreadLists& t) const {
    const Slot* slot = slots_.data();
    // No partner lies beyond this reach: for a small ball of a graded packing it is well short of the largest.
    const double reach = std::max(rhoA + rMax_, rhoMax_ + ra) + margin;
    size_t found = 0;
    grid_.forEachRunWithin(x, reach, [&](Index first, Index end) {
        if (t.found.size() < found + size_t(end - first)) {
            t.found.resize(2 * (found + size_t(end - first)));
            t.foundKey.resize(t.found.size());
        }
        Index* out = t.found.data();
        Index* outKey = t.foundKey.data();
        for (Index k = first; k < end; ++k) {
            const Slot& b = slot[k];
            const double cut = std::max(rhoA + b.radius, b.rho + ra) + margin;  // the link cutoff, as Membership's
            // Written always, kept if it counts: about a third of the balls visited do, and a branch on it
            // would be mispredicted at every other ball.
            out[found] = b.index;
            outKey[found] = b.key;
            found += ((x - b.pos).squaredNorm() < cut * cut) & (b.index != a);
        }
    });
    appendSorted(t.found, t.foundKey, found, Index(slots_.size()), t.key, t.pairs, t.other);
    return Index(found);
}

namespace {
// Appends every wall whose closest point to x is nearer than reach.
void findWalls(const Vec3& x, double reach, const std::vector<Wall>& walls, std::vector<Index>& out) {
    for (Index w = 0; w < Index(walls.size()); ++w)
        if ((walls[w].closestPoint(x) - x).squaredNorm() < reach * reach) out.push_back(w);
}
}  // namespace

void CandidateLists::gridFor(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                             double margin) {
    rMax_ = pos.empty() ? 0 : *std::max_element(radius.begin(), radius.end());
    rhoMax_ = pos.empty() ? 0 : *std::max_element(rho.begin(), rho.end());
    grid_.build(pos, 0.5 * (rhoMax_ + rMax_ + margin));  // half the longest reach: see forEachRunWithin
    slots_.resize(pos.size());
    for (Index k = 0; k < grid_.points(); ++k) {
        const Index i = grid_.pointAt(k);
        slots_[k] = Slot{pos[i], radius[i], rho[i], i, keyOf(i)};
    }
}

bool CandidateLists::needsFullRebuild(const std::vector<Vec3>& pos, const std::vector<Wall>& walls) {
    fast_.clear();
    if (!valid_ || pos.size() != builtPos_.size() || walls.size() != builtWallPos_.size()) return true;
    const double half2 = 0.25 * skin_ * skin_;
    for (size_t w = 0; w < walls.size(); ++w)
        if ((walls[w].position - builtWallPos_[w]).squaredNorm() >= half2) return true;
    const Index n = Index(pos.size());
    isFast_.assign(n, 0);
    for (Index i = 0; i < n; ++i)
        if ((pos[i] - builtPos_[i]).squaredNorm() >= half2) {
            isFast_[i] = 1;
            fast_.push_back(i);
        }
    return double(fast_.size()) > kLocalShare * double(n);
}

CandidateChange CandidateLists::update(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                                       const std::vector<Wall>& walls, double minSkin, double maxSkin,
                                       std::vector<Index>& start, std::vector<Index>& other) {
    if (minSkin != minSkin_ || std::max(minSkin, maxSkin) != maxSkin_) {
        valid_ = false;
        minSkin_ = skin_ = minSkin;
        maxSkin_ = std::max(minSkin, maxSkin);
    }
    ++sinceRebuild_;
    CandidateChange change;
    if (needsFullRebuild(pos, walls)) {
        if (valid_) adaptSkin();  // a rebuild forced by motion, not by new balls, walls or settings
        sinceRebuild_ = 0;
        rebuildAll(pos, radius, rho, walls, start, other);
        change.rebuilt = true;
    } else if (!fast_.empty()) {
        rebuildAround(pos, radius, rho, walls, start, other);
        change.refound = Index(fast_.size());
    }
    return change;
}

void CandidateLists::adaptSkin() {
    if (sinceRebuild_ < kFewUpdates) skin_ = std::min(1.5 * skin_, maxSkin_);
    else if (sinceRebuild_ > kManyUpdates) skin_ = std::max(skin_ / 1.5, minSkin_);
}

void CandidateLists::rebuildAll(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                                const std::vector<Wall>& walls, std::vector<Index>& start, std::vector<Index>& other) {
    const Index n = Index(pos.size());
    gridFor(pos, radius, rho, skin_);
    start.assign(n + 1, 0);
    // The balls are searched in the grid's cell order, so that one search finds the cells the last one left in
    // the cache; each thread searches a block of slots into its own buffer, then copies each ball's list to
    // its place. The lists are sorted, so they do not depend on the thread count.
#pragma omp parallel
    {
        const ThreadBlock block = threadBlock(n);
#pragma omp single
        threadLists_.resize(block.threads);
        ThreadLists& mine = threadLists_[block.thread];
        mine.other.clear();
        for (Index k = block.lo; k < block.hi; ++k) {
            const Slot& s = slots_[k];
            start[s.index + 1] = searchBalls(s.index, s.pos, s.radius, s.rho, skin_, mine);
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index a = 0; a < n; ++a) start[a + 1] += start[a];
            other.resize(start[n]);
        }
        auto from = mine.other.begin();
        for (Index k = block.lo; k < block.hi; ++k) {
            const Index a = slots_[k].index, count = start[a + 1] - start[a];
            std::copy(from, from + count, other.begin() + start[a]);
            from += count;
        }
    }

    wallStart_.assign(n + 1, 0);
    wall_.clear();
    for (Index a = 0; a < n; ++a) {
        findWalls(pos[a], rho[a] + skin_, walls, wall_);
        wallStart_[a + 1] = Index(wall_.size());
    }
    builtPos_ = pos;
    builtWallPos_.resize(walls.size());
    for (size_t w = 0; w < walls.size(); ++w) builtWallPos_[w] = walls[w].position;
    valid_ = true;
}

void CandidateLists::rebuildAround(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                                   const std::vector<Wall>& walls, std::vector<Index>& start, std::vector<Index>& other) {
    const double margin = 1.5 * skin_;
    gridFor(pos, radius, rho, margin);
    searchFast(pos, radius, rho, margin);
    joinAround(pos, rho, walls, margin, start, other);
    for (Index f : fast_) builtPos_[f] = pos[f];
}

void CandidateLists::searchFast(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                                double margin) {
    const Index m = Index(fast_.size());
    // Each thread searches a block of the fast balls; joined in thread order, their lists are in fast_ order.
#pragma omp parallel
    {
        const ThreadBlock block = threadBlock(m);
#pragma omp single
        threadLists_.resize(block.threads);
        ThreadLists& mine = threadLists_[block.thread];
        mine.other.clear();
        mine.count.clear();
        mine.added.clear();
        for (Index j = block.lo; j < block.hi; ++j) {
            const Index f = fast_[j];
            const Index found = searchBalls(f, pos[f], radius[f], rho[f], margin, mine);
            mine.count.push_back(found);
            for (Index k = Index(mine.other.size()) - found; k < Index(mine.other.size()); ++k)
                if (!isFast_[mine.other[k]]) mine.added.emplace_back(mine.other[k], f);
        }
    }
    added_.clear();
    for (const ThreadLists& t : threadLists_) added_.insert(added_.end(), t.added.begin(), t.added.end());
    std::sort(added_.begin(), added_.end(), [&](const std::pair<Index, Index>& x, const std::pair<Index, Index>& y) {
        return x.first != y.first ? x.first < y.first : keyOf(x.second) < keyOf(y.second);
    });
}

void CandidateLists::joinAround(const std::vector<Vec3>& pos, const std::vector<double>& rho, const std::vector<Wall>& walls,
                                double margin, std::vector<Index>& start, std::vector<Index>& other) {
    // A fast ball takes its new list; a slow one keeps its list without the fast balls, merged with the fast
    // balls that found it (both sorted by key, so the result is sorted as a full rebuild's).
    const Index n = Index(pos.size()), m = Index(fast_.size());
    newStart_.assign(n + 1, 0);
    newOther_.clear();
    newOther_.reserve(other.size() + 2 * added_.size());
    newWallStart_.assign(n + 1, 0);
    newWall_.clear();
    size_t thread = 0, inThread = 0, offset = 0, next = 0;
    Index j = 0;
    for (Index a = 0; a < n; ++a) {
        if (j < m && fast_[j] == a) {
            while (inThread == threadLists_[thread].count.size()) thread++, inThread = 0, offset = 0;
            const ThreadLists& t = threadLists_[thread];
            const Index c = t.count[inThread++];
            newOther_.insert(newOther_.end(), t.other.begin() + offset, t.other.begin() + offset + c);
            offset += size_t(c);
            findWalls(pos[a], rho[a] + margin, walls, newWall_);
            ++j;
        } else {
            for (Index k = start[a]; k < start[a + 1]; ++k) {
                for (; next < added_.size() && added_[next].first == a && keyOf(added_[next].second) < keyOf(other[k]);
                     ++next)
                    newOther_.push_back(added_[next].second);
                if (!isFast_[other[k]]) newOther_.push_back(other[k]);
            }
            for (; next < added_.size() && added_[next].first == a; ++next) newOther_.push_back(added_[next].second);
            newWall_.insert(newWall_.end(), wall_.begin() + wallStart_[a], wall_.begin() + wallStart_[a + 1]);
        }
        newStart_[a + 1] = Index(newOther_.size());
        newWallStart_[a + 1] = Index(newWall_.size());
    }
    start.swap(newStart_);
    other.swap(newOther_);
    wallStart_.swap(newWallStart_);
    wall_.swap(newWall_);
}

}  // namespace msflow
