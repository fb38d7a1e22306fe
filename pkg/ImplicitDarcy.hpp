// Darcy exchange by one backward-Euler step over the whole update: (I + dt K) p' = p + dt R b, K the network
// operator of DarcyExchange.hpp (R = M_A / V_A, b the drained walls' held terms), solved by conjugate gradients
// in the storage-weighted product <x, y> = sum x y / R_A, in which K is self-adjoint, with the diagonal as
// preconditioner.
//
// Why: the explicit update's sub-steps grow as Ew k, so that at water's modulus a drained scene spends most of an
// update in them, while its physics is the slow modes (drainage across the specimen). Backward Euler is stable at
// any step and takes a mode of decay rate lambda down by 1 / (1 + lambda dt): the stiffest (a sphere against its
// neighbours) all but vanish, which super-steps (Runge-Kutta-Legendre) did not do, and under a load spread over
// the update its fixed point is the steady state at any interval, which the sub-steps reach only at intervals
// short against the mode (doc/method.md, "Stability and sub-stepping"). It is first order in dt for the slow
// modes.
#pragma once
#include <vector>

#include "DarcyExchange.hpp"

namespace msflow {

struct ImplicitDarcyScratch {
    std::vector<double> start, rhs, residual, direction, product, diagonal;
};

// Error of the solve, in the storage-weighted norm, relative to the update's change, at which it stops (far below
// backward Euler's own error in time). Between closed walls a uniform shift then restores the fluid content
// sum V_A p_A / M_A to round-off.
inline constexpr double kImplicitDarcyTolerance = 1e-6;

// Advances the pressures by dt in one backward-Euler step. Returns the conjugate-gradient iterations taken (0 if
// nothing flows). Throws std::runtime_error if the solve does not converge within its iteration cap (the system
// is symmetric positive definite, so only non-finite input makes it fail). On a core holding part of a cell the
// halo's rows are refreshed before every product and the sums are the cell's, as in exchangeFluid.
long exchangeFluidImplicit(const DarcyNetwork& net, const SphereLinks& links, double dt, std::vector<double>& pressure,
                           ImplicitDarcyScratch& scratch);

}  // namespace msflow
