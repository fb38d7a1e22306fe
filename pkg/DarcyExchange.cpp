#include "DarcyExchange.hpp"
#include "ThreadBlock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace msflow {

namespace {
// Centres closer than this only occur in pathological overlaps; the clamp keeps conductances finite.
double conductanceLength(double d, double rA, double rB) { return std::max(d, 0.5 * (rA + rB)); }
double pairWeight(double d, double rA, double rB) { return pi * rA * rB / conductanceLength(d, rA, rB); }

}  // namespace

void applyDarcyOperator(const DarcyNetwork& net, const SphereLinks& L, const std::vector<double>& y, std::vector<double>& out) {
    const Index n = Index(y.size());
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        double s = 0;
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) s += net.conductance[k] * (y[a] - y[L.other[k]]);
        for (Index g = net.ghostStart[a]; g < net.ghostStart[a + 1]; ++g) {
            const DarcyNetwork::Ghost& gh = net.ghost[g];
            s += gh.conductance * (y[a] - gh.sign * y[gh.other]);
        }
        out[a] = net.rate[a] * s;
    }
}

double storageProduct(const DarcyNetwork& net, const SphereLinks& L, const std::vector<double>& x, const std::vector<double>& y) {
    double s = 0;
    forEachOwnedInCallerOrder(L.part(), L.byCaller, Index(net.rate.size()), [&](Index a) { s += x[a] * y[a] / net.rate[a]; });
    return L.part().sum(s);
}

void linkWeights(const SphereLinks& L, const std::vector<double>& radius, std::vector<double>& weight) {
    weight.resize(L.other.size());
    const Index n = Index(radius.size());
    for (Index a = 0; a < n; ++a)
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
            weight[k] = L.link[k] ? pairWeight(L.distance[k], radius[a], radius[L.other[k]]) : 0.0;
}

void buildDarcyNetwork(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<double>& radius,
                       const std::vector<double>& rho, const std::vector<Wall>& walls, const std::vector<double>& modulus, const Parameters& params,
                       double disorderFactor, DarcyNetwork& net) {
    const Index n = Index(pos.size());
    // Geometric weights w = pi r_A r_B / d of the links (held in the conductance slots until the correction is
    // known) and of the wall images; conductances are k/(rho_w g) x correction x w.
    net.conductance.resize(L.other.size());
    net.sphereMoment.resize(n);
    double* c = net.conductance.data();
    // One pass per sphere: the link weights, then the mirror images of the spheres that cut walls. Each thread
    // takes a contiguous block of spheres and collects its images, so that joining the blocks in thread order
    // gives the serial order whatever the thread count.
    net.ghostStart.assign(n + 1, 0);
    const bool useMask = L.wallMaskValid;
#pragma omp parallel
    {
        const ThreadBlock block = threadBlock(n);
        const Index lo = block.lo, hi = block.hi;
#pragma omp single
        net.threadGhosts.resize(block.threads);
        std::vector<DarcyNetwork::Ghost>& mine = net.threadGhosts[block.thread];
        mine.clear();
        for (Index a = lo; a < hi; ++a) {
            const Index before = Index(mine.size());
            const Vec3 pa = pos[a];
            const double ra = radius[a], rhoA = rho[a];
            double moment = 0;
            for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
                const double d = L.distance[k];
                // Candidates that are no link carry nothing (w = 0), as in the exchange below.
                const double w = L.link[k] ? pairWeight(d, ra, radius[L.other[k]]) : 0.0;
                c[k] = w;
                moment += w * d * d;
            }
            for (Index kw = L.wallStart[a]; kw < L.wallStart[a + 1]; ++kw) {
                const Index wi = L.wall[kw];
                const Wall& w = walls[wi];
                const Vec3 nOut = L.wallOutward[kw];
                const Vec3 onPlane = L.wallFoot[kw];
                const double held = w.drained ? 2 * w.drainedPressure : 0.0, sign = w.drained ? -1.0 : 1.0;
                auto addImage = [&](Index b) {
                    const Vec3& pb = pos[b];
                    const double rb = radius[b];
                    const double lb = (onPlane - pb).dot(nOut);
                    const double d = (pa - (pb + 2 * lb * nOut)).norm();
                    if (d >= std::max(rhoA + rb, rho[b] + ra)) return;
                    const double cw = pairWeight(d, ra, rb);
                    moment += cw * d * d;
                    // A closed wall reflects the field evenly: the self-image carries no flux.
                    if (!w.drained && b == a) return;
                    mine.push_back({b, cw, held, sign});
                };
                addImage(a);
                if (useMask) {
                    const unsigned long long bit = 1ull << wi;
                    for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
                        if (L.wallMask[L.other[k]] & bit) addImage(L.other[k]);
                } else {
                    for (Index k = L.start[a]; k < L.start[a + 1]; ++k)
                        if (L.cutsWall(L.other[k], wi)) addImage(L.other[k]);
                }
            }
            net.sphereMoment[a] = moment;
            net.ghostStart[a + 1] = Index(mine.size()) - before;  // a count until the prefix sum below
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index a = 0; a < n; ++a) net.ghostStart[a + 1] += net.ghostStart[a];
            net.ghost.resize(size_t(net.ghostStart[n]));
        }
        std::copy(mine.begin(), mine.end(), net.ghost.begin() + net.ghostStart[lo]);
    }
    // The sums of the volumes and moments in the caller's sphere order, whatever the thread count and layout.
    double volume = 0, moment = 0;  // over the cell
    forEachOwnedInCallerOrder(L.part(), L.byCaller, n, [&](Index a) {
        volume += sphereVolume(rho[a]);
        moment += net.sphereMoment[a];
    });
    if (!L.part().whole()) {
        std::vector<double> sums{volume, moment};
        L.part().sum(sums);
        volume = sums[0], moment = sums[1];
    }
    // Mean-field consistency: the operator (1/V_A) sum_B w_AB (p_B - p_A) of a smooth field is div grad p
    // only if sum_B w_AB d_AB^2 = 6 V_A; images make spheres at walls count like interior ones.
    net.meanFieldCorrection = (params.networkCorrection && moment > 0) ? 6 * volume / moment : 1.0;
    net.correction = net.meanFieldCorrection * (params.networkCorrection ? disorderFactor : 1.0);
    const double kappa = params.darcyMobility() * net.correction;
    net.rate.resize(n);
    double maxExtent = 0;
    const Partition& part = L.part();
#pragma omp parallel for schedule(static) reduction(max : maxExtent)
    for (Index a = 0; a < n; ++a) {
        net.rate[a] = modulus[a] / sphereVolume(rho[a]);
        double sumC = 0;
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) sumC += (c[k] *= kappa);
        for (Index g = net.ghostStart[a]; g < net.ghostStart[a + 1]; ++g) sumC += (net.ghost[g].conductance *= kappa);
        // Gershgorin: every eigenvalue of K lies below max_A 2 (M_A/V_A) sum of the sphere's conductances.
        if (part.owns(a)) maxExtent = std::max(maxExtent, 2 * net.rate[a] * sumC);
    }
    maxExtent = part.max(maxExtent);  // every core then takes the same sub-steps
    net.stableStep = maxExtent > 0 ? 2 / maxExtent : std::numeric_limits<double>::infinity();
}

long exchangeFluid(const DarcyNetwork& net, const SphereLinks& L, double dt, bool substepping,
                   std::vector<double>& p, std::vector<double>& scratch) {
    if (!(dt > 0) || !std::isfinite(net.stableStep)) return 0;
    long steps = 1;
    // Half the guaranteed-stable bound keeps lambda h <= 1 for every mode: each decays without oscillating.
    if (substepping) steps = std::max<long>(1, long(std::ceil(dt / (0.5 * net.stableStep))));
    const double h = dt / double(steps);
    const Index n = Index(p.size());
    scratch.resize(n);
    for (long s = 0; s < steps; ++s) {
        L.part().refresh(p);  // a halo sphere's flow lacks the neighbours beyond the halo: its owner's pressure
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a) {
            double flow = 0;
            for (Index k = L.start[a]; k < L.start[a + 1]; ++k) flow += net.conductance[k] * (p[L.other[k]] - p[a]);
            for (Index g = net.ghostStart[a]; g < net.ghostStart[a + 1]; ++g) {
                const DarcyNetwork::Ghost& gh = net.ghost[g];
                flow += gh.conductance * (gh.held + gh.sign * p[gh.other] - p[a]);
            }
            scratch[a] = p[a] + h * net.rate[a] * flow;
        }
        p.swap(scratch);
    }
    return steps;
}

double criticalDarcyStep(const DarcyNetwork& net, const SphereLinks& L, int maxIterations) {
    const Index n = Index(net.rate.size());
    // (a core holding part of a cell iterates with the others even without balls of its own)
    if ((n == 0 && L.part().whole()) || !std::isfinite(net.stableStep)) return std::numeric_limits<double>::infinity();
    const Partition& part = L.part();
    auto dot = [&](const std::vector<double>& x, const std::vector<double>& y) { return storageProduct(net, L, x, y); };
    std::vector<double> y(n), ky(n);
    unsigned long long state = 0x9E3779B97F4A7C15ull;
    forEachInCallerOrder(L.byCaller, n, [&](Index a) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        y[a] = double(state >> 11) / double(1ull << 53) - 0.5;
    });
    double lambda = 0;
    for (int it = 0; it < maxIterations; ++it) {
        const double norm = std::sqrt(dot(y, y));
        if (!(norm > 0)) break;
        for (auto& v : y) v /= norm;
        part.refresh(y);  // the halo's rows (its own random start, then K y, which a halo sphere cannot form) from their owners
        applyDarcyOperator(net, L, y, ky);
        const double next = dot(y, ky);
        y.swap(ky);
        if (it > 20 && std::abs(next - lambda) <= 1e-9 * std::abs(next)) {
            lambda = next;
            break;
        }
        lambda = next;
    }
    return lambda > 0 ? 2 / lambda : std::numeric_limits<double>::infinity();
}

double fluidContent(const DarcyNetwork& net, const SphereLinks& L, const std::vector<double>& p) {
    double s = 0;
    forEachOwnedInCallerOrder(L.part(), L.byCaller, Index(p.size()), [&](Index a) { s += p[a] / net.rate[a]; });
    return L.part().sum(s);
}

}  // namespace msflow
