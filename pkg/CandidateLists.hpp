// Candidate lists of the measurement-sphere membership: for every ball, the balls and walls that may cut its
// sphere (or whose sphere it may cut) until its next rebuild, so that the exact membership of each update is
// a scan of short lists rather than a search (Membership.hpp).
//
// A full rebuild searches a cell grid with a skin s beyond the link cutoff and records every position. Until
// the next one, a pair left out can only come within the cutoff if one of its balls moved s/2 or more from
// where it was recorded. Such a fast ball alone is searched again (a local rebuild: a few fast balls,
// rattlers or a ball flying away, do not rebuild everyone's lists). Its search runs at 1.5 s with current
// positions, because a slow partner may since have moved up to s (s/2 either side of its record); the ball is
// recorded anew, and the lists stay symmetric and sorted, so the links are exactly those of a fresh search.
// Walls are covered the same way; a wall that moved s/2 makes a full rebuild.
//
// The skin adapts: full rebuilds closer than kFewUpdates updates apart (an agitated packing, a long update
// interval) widen it by half, up to the largest skin given; rebuilds more than kManyUpdates apart narrow it
// back towards the smallest. A wider skin only lengthens the lists, never changes the links.
#pragma once
#include <utility>
#include <vector>

#include "CellGrid.hpp"
#include "Walls.hpp"

namespace msflow {

struct CandidateChange {
    bool rebuilt = false;  // all lists searched again
    Index refound = 0;     // balls searched again by a local rebuild
};

class CandidateLists {
public:
    // Brings the lists up to date for these positions (walls at their current position). Ball candidates go to
    // start/other (CSR: sphere A's are other[start[A] .. start[A+1]), sorted by key, A excluded).
    CandidateChange update(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                           const std::vector<Wall>& walls, double minSkin, double maxSkin, std::vector<Index>& start,
                           std::vector<Index>& other);
    double skin() const { return skin_; }  // the skin in use [length]
    // The key each ball's lists are sorted by: its index in the caller's order (SpatialOrder::callerOf); empty,
    // the ball's own index.
    void setKeys(const std::vector<Index>& key) { key_ = key; }
    void invalidate() { valid_ = false; }
    // Candidate walls of sphere A: wall()[wallStart()[A] .. wallStart()[A+1]).
    const std::vector<Index>& wallStart() const { return wallStart_; }
    const std::vector<Index>& wall() const { return wall_; }
    // A local rebuild is done while at most this share of the balls is fast; more, and a full one is cheaper.
    static constexpr double kLocalShare = 0.25;
    static constexpr long kFewUpdates = 5, kManyUpdates = 200;

private:
    bool needsFullRebuild(const std::vector<Vec3>& pos, const std::vector<Wall>& walls);
    void rebuildAll(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                    const std::vector<Wall>& walls, std::vector<Index>& start, std::vector<Index>& other);
    void rebuildAround(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                       const std::vector<Wall>& walls, std::vector<Index>& start, std::vector<Index>& other);
    void searchFast(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho,
                    double margin);
    void joinAround(const std::vector<Vec3>& pos, const std::vector<double>& rho, const std::vector<Wall>& walls,
                    double margin, std::vector<Index>& start, std::vector<Index>& other);
    void gridFor(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<double>& rho, double margin);

    void adaptSkin();
    Index keyOf(Index b) const { return key_.empty() ? b : key_[size_t(b)]; }

    bool valid_ = false;
    double minSkin_ = 0, maxSkin_ = 0, skin_ = 0;
    double rMax_ = 0, rhoMax_ = 0;  // the largest ball and sphere radii at the last grid
    long sinceRebuild_ = 0;  // updates since the last full rebuild
    CellGrid grid_;
    struct Slot {  // a ball as the search reads it, in the grid's cell order
        Vec3 pos;
        double radius, rho;
        Index index, key;
    };
    std::vector<Slot> slots_;
    std::vector<Vec3> builtPos_, builtWallPos_;
    std::vector<Index> wallStart_, wall_;
    std::vector<Index> key_;
    std::vector<Index> fast_;            // balls that moved s/2 from their record, ascending
    std::vector<unsigned char> isFast_;
    // Scratch, kept so that rebuilding does not allocate: one buffer per thread, and the lists being built.
    struct ThreadLists {
        std::vector<Index> count, other;
        std::vector<std::pair<Index, Index>> added;  // (slow ball, fast ball it gains)
        std::vector<Index> found, foundKey;          // one search's balls before they are sorted, and their keys
        std::vector<unsigned> key;                   // those keys as the rank sort compares them
        std::vector<std::pair<Index, Index>> pairs;  // (key, ball) for a long list's std::sort
    };
    Index searchBalls(Index a, const Vec3& x, double ra, double rhoA, double margin, ThreadLists& t) const;
    std::vector<ThreadLists> threadLists_;
    std::vector<std::pair<Index, Index>> added_;  // all threads' (slow ball, fast ball), sorted
    std::vector<Index> newStart_, newOther_, newWallStart_, newWall_;
};

}  // namespace msflow
