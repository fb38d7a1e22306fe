#include "ImplicitDarcy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace msflow {

namespace {
// Between closed walls the exact step keeps sum V p / M, and a uniform shift of every pressure changes no flow
// (K of a constant is 0 without drained images): the shift that gives back the content removes the solve's
// residual from the one quantity that must not drift over millions of updates.
void restoreContent(const DarcyNetwork& net, const SphereLinks& L, double content, std::vector<double>& p, std::vector<double>& ones) {
    ones.assign(p.size(), 1.0);
    const double shift = (content - fluidContent(net, L, p)) / fluidContent(net, L, ones);
    for (double& x : p) x += shift;
}
}  // namespace

long exchangeFluidImplicit(const DarcyNetwork& net, const SphereLinks& L, double dt, std::vector<double>& p,
                           ImplicitDarcyScratch& s) {
    if (!(dt > 0) || !std::isfinite(net.stableStep)) return 0;
    const Index n = Index(p.size());
    const Partition& part = L.part();
    for (auto* v : {&s.rhs, &s.residual, &s.direction, &s.product, &s.diagonal}) v->resize(n);
    // The right-hand side p + dt R b (b: the drained walls' held pressures through their images) and the
    // diagonal of I + dt K (a drained wall's self-image counts twice: p_A - (-p_A)).
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        double held = 0, diagonal = 0;
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) diagonal += net.conductance[k];
        for (Index g = net.ghostStart[a]; g < net.ghostStart[a + 1]; ++g) {
            const DarcyNetwork::Ghost& gh = net.ghost[g];
            held += gh.conductance * gh.held;
            diagonal += gh.conductance * (gh.other == a ? 1 - gh.sign : 1.0);
        }
        s.rhs[a] = p[a] + dt * net.rate[a] * held;
        s.diagonal[a] = 1 + dt * net.rate[a] * diagonal;
    }
    const auto dot = [&](const std::vector<double>& x, const std::vector<double>& y) { return storageProduct(net, L, x, y); };
    // The old pressures start the solve: the slow modes, which conjugate gradients find last, change little in dt.
    s.start = p;
    part.refresh(p);
    applyDarcyOperator(net, L, p, s.product);
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) s.residual[a] = s.rhs[a] - p[a] - dt * s.product[a];
    // I + dt K has no eigenvalue below 1 in the storage-weighted product, so the error of an iterate is at most
    // the residual's norm: the solve stops when that is a kImplicitDarcyTolerance share of the change made so far
    // (the pressures' level can be far above the update's change, and the right-hand side far above both where a
    // drained wall holds a back pressure), or at round-off of the right-hand side.
    const double roundOff = 1e-14 * std::sqrt(dot(s.rhs, s.rhs));
    bool closed = true;  // no drained image: the fluid content is an invariant of the exact step
    for (const DarcyNetwork::Ghost& gh : net.ghost) closed = closed && gh.sign > 0;
    closed = part.max(closed ? 0.0 : 1.0) == 0.0;
    const double content = closed ? fluidContent(net, L, p) : 0.0;
    const long cap = std::max<long>(1000, 10 * long(n));
    long it = 0;
    double rz = 0;
    std::vector<double> sums(3);
    for (; it < cap; ++it) {
        // One pass in the caller's order (so that no layout or thread count changes a bit) for the three sums the
        // iteration needs: |r|^2, |p - start|^2 (the change so far) and <r, z>, z = r / diagonal.
        double rr = 0, cc = 0, next = 0;
        forEachOwnedInCallerOrder(part, L.byCaller, n, [&](Index a) {
            const double w = 1 / net.rate[a], r = s.residual[a], c = p[a] - s.start[a];
            rr += r * r * w;
            cc += c * c * w;
            next += r * r / s.diagonal[a] * w;
        });
        sums = {rr, cc, next};
        part.sum(sums);
        const double norm = std::sqrt(sums[0]);
        if (!(norm > kImplicitDarcyTolerance * std::sqrt(sums[1]) + roundOff)) {
            if (!std::isfinite(norm)) break;
            if (closed) restoreContent(net, L, content, p, s.product);
            part.refresh(p);
            return it;
        }
        const double beta = it == 0 ? 0.0 : sums[2] / rz;
        rz = sums[2];
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a) s.direction[a] = s.residual[a] / s.diagonal[a] + beta * s.direction[a];
        part.refresh(s.direction);
        applyDarcyOperator(net, L, s.direction, s.product);
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a) s.product[a] = s.direction[a] + dt * s.product[a];
        const double alpha = rz / dot(s.direction, s.product);
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a) {
            p[a] += alpha * s.direction[a];
            s.residual[a] -= alpha * s.product[a];
        }
    }
    throw std::runtime_error("implicit Darcy step: the conjugate-gradient solve did not converge in " + std::to_string(it) +
                             " iterations (dt " + std::to_string(dt) + " s): non-finite pressures or conductances?");
}

}  // namespace msflow
