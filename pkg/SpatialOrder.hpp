// The core's own order of the balls: cell by cell in space, whatever order the caller numbers them in.
//
// A sphere's update reads its ~20 members' positions, radii and pressures. In the caller's order (YADE's ids,
// which makeCloud hands out at random places) the members of one sphere lie anywhere in memory, and once the
// arrays outgrow the cache (about 20,000 balls here) every read is a miss: the core's cost per ball grew 1.3x
// from 2,000 to 100,000 balls. Kept in cell order, neighbours are neighbours in memory too, and the cost per
// ball stays flat (doc/scaling.md).
//
// The layout must never show in the results: every per-sphere list is kept in the caller's order of its
// members (CandidateLists), and every sum over spheres runs in the caller's order (forEachInCallerOrder), so
// a core with the spatial order and one without give the same numbers to the last bit (SpatialOrderTest).
#pragma once
#include <vector>

#include "Types.hpp"

namespace msflow {

class SpatialOrder {
public:
    // Orders the balls by the cells of this size they lie in (rows along x, then y, then z); without
    // `spatial`, keeps the caller's order.
    void build(const std::vector<Vec3>& pos, double cellSize, bool spatial);
    Index size() const { return Index(callerOf_.size()); }
    // The caller's index of internal ball i, and the internal index of the caller's ball j.
    const std::vector<Index>& callerOf() const { return callerOf_; }
    const std::vector<Index>& innerOf() const { return innerOf_; }

    // A per-ball array from the caller's order to the core's, and back.
    template <class T>
    std::vector<T> toInner(const std::vector<T>& caller) const {
        return permuted(caller, callerOf_);
    }
    template <class T>
    std::vector<T> toCaller(const std::vector<T>& inner) const {
        return permuted(inner, innerOf_);
    }
    template <class T>
    void toInner(const std::vector<T>& caller, std::vector<T>& inner) const {
        inner.resize(caller.size());
        for (size_t i = 0; i < caller.size(); ++i) inner[i] = caller[size_t(callerOf_[i])];
    }

private:
    template <class T>
    static std::vector<T> permuted(const std::vector<T>& from, const std::vector<Index>& source) {
        std::vector<T> out(from.size());
        for (size_t i = 0; i < from.size(); ++i) out[i] = from[size_t(source[i])];
        return out;
    }
    std::vector<Index> callerOf_, innerOf_;
};

// Calls f(a) for every internal ball a in the caller's order (byCaller: SpatialOrder::innerOf; empty, the
// identity), so that a sum over spheres adds its terms as it would with no spatial order.
template <class F>
void forEachInCallerOrder(const std::vector<Index>& byCaller, Index n, F&& f) {
    if (byCaller.empty())
        for (Index a = 0; a < n; ++a) f(a);
    else
        for (Index a : byCaller) f(a);
}

}  // namespace msflow
