// A core that holds part of a cell: the balls it owns and, around them, a halo of copies of balls that other
// cores own (a domain decomposition, as yade.mpy's subdomains are). Its update of the owned spheres is the one
// a single core over the whole cell makes, to round-off, when
//   - the halo holds every ball within rho_max + r_max of an owned ball (every ball whose sphere an owned
//     sphere is linked with: its members and its Darcy neighbours, SphereLinks::link), and
//   - the cores meet at the update's collective steps, which every core reaches in the same order:
//       * refresh: the halo's rows of a per-sphere value the owned spheres read take their owners' values
//         (strain increments and sparse flags before a sparse sphere borrows its neighbours' strain,
//         pressures before each Darcy sub-step and before the forces). A halo sphere's own update lacks the
//         members beyond the halo, so its rows are never trusted otherwise;
//       * sum and max: a total over the cell (the network's mean-field correction and stability bound, the
//         cell-volume constraint, the walls' forces, wetted areas and inward sides, the mean ball size) is
//         taken over the owned spheres, then over the cores.
// The caller supplies the communication (MPI ranks, threads): the core knows none.
#pragma once
#include <memory>
#include <vector>

#include "SpatialOrder.hpp"
#include "Types.hpp"

namespace msflow {

class Exchange {
public:
    virtual ~Exchange() = default;
    // values[i], per ball in the caller's order of this core's balls: every halo ball's takes its owner's.
    virtual void refresh(std::vector<double>& values) = 0;
    // Element-wise over every core, in place.
    virtual void sum(std::vector<double>& values) = 0;
    virtual void max(std::vector<double>& values) = 0;
};

struct Partition {
    std::vector<unsigned char> owned;  // per ball in the core's order; empty: the core holds the whole cell
    std::shared_ptr<Exchange> exchange;  // null: the core holds the whole cell
    std::vector<Index> innerOf;  // the core's index of the caller's ball j (SpatialOrder::innerOf; empty: the same)

    bool whole() const { return !exchange; }
    bool owns(Index a) const { return owned.empty() || owned[size_t(a)]; }
    // A per-ball array in the core's order: the halo's rows from their owners (no-op for a whole cell).
    void refresh(std::vector<double>& inner) const;
    void refresh(std::vector<unsigned char>& inner) const;
    void sum(std::vector<double>& values) const {
        if (exchange) exchange->sum(values);
    }
    void max(std::vector<double>& values) const {
        if (exchange) exchange->max(values);
    }
    double sum(double value) const;
    double max(double value) const;
};

// The partition of a core that holds the whole cell (what stage functions take when given none).
const Partition& wholeCell();

// Calls f(a) for every owned ball a in the caller's order (a partial sum over the cell: reduce it with sum).
template <class F>
void forEachOwnedInCallerOrder(const Partition& part, const std::vector<Index>& byCaller, Index n, F&& f) {
    if (part.owned.empty()) {  // (the whole cell: no test per ball in its hot sums)
        forEachInCallerOrder(byCaller, n, f);
        return;
    }
    forEachInCallerOrder(byCaller, n, [&](Index a) {
        if (part.owned[size_t(a)]) f(a);
    });
}

}  // namespace msflow
