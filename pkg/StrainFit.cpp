#include "StrainFit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace msflow {

namespace {
constexpr double kDegenerateTol = 1e-6;
// Fewest points (balls, walls, the sphere's own ball) for a fit of its own: the twelve unknowns of a
// displacement gradient and a translation need four points, six give them a 50% redundancy. Counted twice:
// as points, and as the weighted set's effective number (sum w)^2 / sum w^2 (Kish's), which is the count
// itself for equal weights and about one when a single coarse member carries the weight.
constexpr double kMinFitPoints = 6;
// Least shape factor det S / (tr S / 3)^3 of a set that fits on its own (1 for points spread alike in
// every direction, 0 for a flat set): below it the thinnest direction is resolved by so few or so
// close-to-planar points that a fitted gradient along it amplifies their noise ~ (tr S / 3) / lambda_min.
constexpr double kMinShape = 0.01;

double shapeFactor(const Mat3& scatter) {
    const double third = scatter.trace() / 3;
    return third > 0 ? scatter.determinant() / (third * third * third) : 0.0;
}

// Weighted running sums of a member set in coordinates local to the sphere's reference centre (n is the sum
// of the weights, points the count of members). Every product is formed as (w x_i) x_j, so a weight of
// exactly 1 leaves the sums as unweighted ones to the last bit. The scatter sum x x^T is symmetric: only its
// upper triangle is accumulated (x_i x_j = x_j x_i exactly, so the full matrix is the same to the last bit).
struct MomentSums {
    double n = 0, points = 0, squares = 0;
    double sx0 = 0, sx1 = 0, sx2 = 0, su0 = 0, su1 = 0, su2 = 0;
    double xx00 = 0, xx01 = 0, xx02 = 0, xx11 = 0, xx12 = 0, xx22 = 0;
    double ux[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // row-major u_i x_j
    double uu00 = 0, uu01 = 0, uu02 = 0, uu11 = 0, uu12 = 0, uu22 = 0;
    void add(const Vec3& x, const Vec3& u, double w) {
        const double x0 = x[0], x1 = x[1], x2 = x[2], u0 = u[0], u1 = u[1], u2 = u[2];
        const double wx0 = w * x0, wx1 = w * x1, wx2 = w * x2, wu0 = w * u0, wu1 = w * u1, wu2 = w * u2;
        n += w;
        points += 1;
        squares += w * w;
        sx0 += wx0;
        sx1 += wx1;
        sx2 += wx2;
        su0 += wu0;
        su1 += wu1;
        su2 += wu2;
        xx00 += wx0 * x0;
        xx01 += wx0 * x1;
        xx02 += wx0 * x2;
        xx11 += wx1 * x1;
        xx12 += wx1 * x2;
        xx22 += wx2 * x2;
        ux[0] += wu0 * x0;
        ux[1] += wu0 * x1;
        ux[2] += wu0 * x2;
        ux[3] += wu1 * x0;
        ux[4] += wu1 * x1;
        ux[5] += wu1 * x2;
        ux[6] += wu2 * x0;
        ux[7] += wu2 * x1;
        ux[8] += wu2 * x2;
        uu00 += wu0 * u0;
        uu01 += wu0 * u1;
        uu02 += wu0 * u2;
        uu11 += wu1 * u1;
        uu12 += wu1 * u2;
        uu22 += wu2 * u2;
    }
    Vec3 sx() const { return Vec3(sx0, sx1, sx2); }
    Vec3 su() const { return Vec3(su0, su1, su2); }
    Mat3 sxx() const {
        Mat3 m;
        m << xx00, xx01, xx02, xx01, xx11, xx12, xx02, xx12, xx22;
        return m;
    }
    Mat3 sux() const {
        Mat3 m;
        m << ux[0], ux[1], ux[2], ux[3], ux[4], ux[5], ux[6], ux[7], ux[8];
        return m;
    }
    Mat3 suu() const {
        Mat3 m;
        m << uu00, uu01, uu02, uu01, uu11, uu12, uu02, uu12, uu22;
        return m;
    }
};

// Adds the member balls of sphere a to s (which holds the sphere's own ball). The 28 running sums are kept
// in pairs (GCC/Clang vector extensions: SSE2 on x86-64, scalar code elsewhere) so that they stay in
// registers; every lane does the scalar code's multiplications and additions in the scalar order, so the
// sums are the same to the last bit.
typedef double Pair __attribute__((vector_size(16)));
inline Pair pairOf(double a, double b) { return Pair{a, b}; }
inline Pair loadPair(const double* p) {
    Pair v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// Weighted: each member by weight[b]; otherwise all by 1 without the weights' loads and sums (equal balls:
// the same sums to the last bit, at the cost of the unweighted fit).
template <bool Weighted>
void accumulateMembers(const SphereLinks& L, Index a, const std::vector<Vec3>& ref, const std::vector<Vec3>& disp,
                       const double* weight, MomentSums& s) {
    const Index* other = L.other.data();
    const unsigned char* member = L.member.data();
    const Index k0 = L.start[a], k1 = L.start[a + 1];
    if (k1 == k0) return;
    const double* o = ref[a].data();
    const Pair o01 = loadPair(o);
    const double o2 = o[2];
    Pair sx01 = pairOf(s.sx0, s.sx1), sx2u0 = pairOf(s.sx2, s.su0), su12 = pairOf(s.su1, s.su2);
    Pair xx0 = pairOf(s.xx00, s.xx01), xx1 = pairOf(s.xx02, s.xx11), xx2 = pairOf(s.xx12, s.xx22);
    Pair ux0 = pairOf(s.ux[0], s.ux[1]), ux1 = pairOf(s.ux[3], s.ux[4]), ux2 = pairOf(s.ux[6], s.ux[7]);
    Pair ux3 = pairOf(s.ux[2], s.ux[5]), ux4 = pairOf(s.ux[8], 0.0);
    Pair uu0 = pairOf(s.uu00, s.uu01), uu1 = pairOf(s.uu02, s.uu11), uu2 = pairOf(s.uu12, s.uu22);
    long count = 0;
    double weights = 0, squares = 0;
    for (Index k = k0; k < k1; ++k) {
        // A candidate that is no member weighs 0 and adds exact zeros: no branch to mispredict.
        const Index b = other[k];
        const double w = member[k] ? (Weighted ? weight[b] : 1.0) : 0.0;
        count += member[k];
        if (Weighted) {
            weights += w;
            squares += w * w;
        }
        const double* r = ref[b].data();
        const double* u = disp[b].data();
        const Pair x01 = loadPair(r) - o01;  // (x0, x1)
        const double x2 = r[2] - o2;
        const Pair u12 = loadPair(u + 1);  // (u1, u2)
        const double u0 = u[0], u1 = u12[0], u2 = u12[1];
        const double x1 = x01[1];
        const Pair wx01 = w * x01, wu12 = w * u12;
        const double wx0 = wx01[0], wx1 = wx01[1], wx2 = w * x2, wu0 = w * u0, wu1 = wu12[0], wu2 = wu12[1];
        sx01 += wx01;
        sx2u0 += pairOf(wx2, wu0);
        su12 += wu12;
        xx0 += wx0 * x01;                          // x0 x0, x0 x1
        xx1 += pairOf(wx0, wx1) * pairOf(x2, x1);  // x0 x2, x1 x1
        xx2 += wx2 * pairOf(x1, x2);               // x1 x2, x2 x2
        ux0 += wu0 * x01;                          // u0 x0, u0 x1
        ux1 += wu1 * x01;                          // u1 x0, u1 x1
        ux2 += wu2 * x01;                          // u2 x0, u2 x1
        ux3 += pairOf(wu0, wu1) * x2;              // u0 x2, u1 x2
        ux4 += pairOf(wu2 * x2, 0.0);              // u2 x2
        uu0 += wu0 * pairOf(u0, u1);               // u0 u0, u0 u1
        uu1 += pairOf(wu0, wu1) * pairOf(u2, u1);  // u0 u2, u1 u1
        uu2 += wu2 * u12;                          // u1 u2, u2 u2
    }
    s.n += Weighted ? weights : double(count);
    s.squares += Weighted ? squares : double(count);
    s.points += double(count);
    s.sx0 = sx01[0], s.sx1 = sx01[1], s.sx2 = sx2u0[0], s.su0 = sx2u0[1], s.su1 = su12[0], s.su2 = su12[1];
    s.xx00 = xx0[0], s.xx01 = xx0[1], s.xx02 = xx1[0], s.xx11 = xx1[1], s.xx12 = xx2[0], s.xx22 = xx2[1];
    s.ux[0] = ux0[0], s.ux[1] = ux0[1], s.ux[3] = ux1[0], s.ux[4] = ux1[1], s.ux[6] = ux2[0], s.ux[7] = ux2[1];
    s.ux[2] = ux3[0], s.ux[5] = ux3[1], s.ux[8] = ux4[0];
    s.uu00 = uu0[0], s.uu01 = uu0[1], s.uu02 = uu1[0], s.uu11 = uu1[1], s.uu12 = uu2[0], s.uu22 = uu2[1];
}

// scatterInverse, with internal linkage so that it is inlined in the loop below (an exported function of a
// position-independent build may be interposed, so the compiler calls it through the PLT instead).
inline Mat3 scatterInverseInternal(const Mat3& m, double relTol, bool& degenerate) {
    const double tr = m.trace();
    degenerate = true;
    if (!(tr > 0)) return Mat3::Zero();
    const double tol = relTol * tr;
    // Cholesky pivots: all above tol means the set spans 3D comfortably.
    const double p0 = m(0, 0);
    // Fast path, the same pivots without the square roots (q1 = p1, q2 = p2 up to round-off of order
    // 1e-16 tr / q1 <= 1e-10 tr): clearly above tol, they decide as the exact test below would.
    if (p0 > tol) {
        const double margin = tol + 1e-8 * tr;
        const double q1 = m(1, 1) - m(1, 0) * m(1, 0) / p0;
        if (q1 > margin) {
            const double x = m(2, 1) - m(2, 0) * m(1, 0) / p0;
            const double q2 = m(2, 2) - m(2, 0) * m(2, 0) / p0 - x * x / q1;
            if (q2 > margin) {
                degenerate = false;
                return m.inverse();
            }
        }
    }
    if (p0 > tol) {
        const double l10 = m(1, 0) / std::sqrt(p0), l20 = m(2, 0) / std::sqrt(p0);
        const double p1 = m(1, 1) - l10 * l10;
        if (p1 > tol) {
            const double l21 = (m(2, 1) - l20 * l10) / std::sqrt(p1);
            const double p2 = m(2, 2) - l20 * l20 - l21 * l21;
            if (p2 > tol) {
                degenerate = false;
                return m.inverse();
            }
        }
    }
    Eigen::SelfAdjointEigenSolver<Mat3> eig;
    eig.computeDirect(m);
    const Vec3 lambda = eig.eigenvalues();
    const double cut = relTol * std::max(lambda.maxCoeff(), 0.0);
    Mat3 inv = Mat3::Zero();
    for (int i = 0; i < 3; ++i)
        if (lambda[i] > cut && lambda[i] > 0) inv.noalias() += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose() / lambda[i];
    return inv;
}

// Whether the image of mask's reflections crosses a wall flagged in drained (empty: none is).
inline bool acrossDrainedWall(const SphereLinks& L, Index a, unsigned mask, const std::vector<unsigned char>& drained) {
    if (drained.empty()) return false;
    bool found = false;
    forEachReflection(L, a, mask, [&](Index k) { found = found || drained[L.wall[k]]; });
    return found;
}

// The fit of one member set about its centroids: G minimises sum |u~ - G x~|^2.
struct SetFit {
    Vec3 centroid, meanDisp;
    Mat3 scatter, cross, inverse, gradient;  // S = sum x~ x~^T, C = sum u~ x~^T, S^-1 (pseudo), G = C S^-1
    bool degenerate;
};

__attribute__((always_inline)) inline void solveGradient(const MomentSums& s, SetFit& f) {
    f.centroid = s.sx() / s.n;
    f.meanDisp = s.su() / s.n;
    f.scatter = s.sxx() - s.n * f.centroid * f.centroid.transpose();
    f.cross = s.sux() - s.n * f.meanDisp * f.centroid.transpose();
    f.inverse = scatterInverseInternal(f.scatter, kDegenerateTol, f.degenerate);
    f.gradient.noalias() = f.cross * f.inverse;
}

// Volumetric strain of the increment: half the change of log det of the members' scatter matrix, i.e. of
// the log of the volume of their inertia ellipsoid. S1 = S0 + C + C^T + U (C = sum u~ x~^T, U = sum u~ u~^T),
// so det S1 / det S0 = det(I + S0^-1 (C + C^T + U)); its excess over 1 is summed as invariants (trace, second
// invariant, determinant) so that a small increment keeps its digits. An affine motion F gives log det F
// exactly, and, unlike the trace of the fitted gradient, the measure is a function of the members'
// positions alone: while a sphere keeps its members, its increments add up to the change between the first
// and the last configuration, so a rattler jiggling in its cage returns the strain to where it was instead
// of ratcheting it (doc/method.md). A degenerate set has no volume: the trace of its gradient is used.
__attribute__((always_inline)) inline double volumetricIncrement(const MomentSums& s, const SetFit& f) {
    if (f.degenerate) return f.gradient.trace();
    const Mat3 b = f.cross + f.cross.transpose() + s.suu() - s.n * f.meanDisp * f.meanDisp.transpose();
    Mat3 m;
    m.noalias() = f.inverse * b;
    const double tr = m.trace();
    const double trSquare = m.cwiseProduct(m.transpose()).sum();  // tr(m m)
    const double excess = tr + 0.5 * (tr * tr - trSquare) + f.inverse.determinant() * b.determinant();
    // A set that lost most of its volume in one increment (members collapsing onto a plane) has no
    // meaningful log: its gradient's trace stands in.
    return excess > -0.5 ? 0.5 * std::log1p(excess) : f.gradient.trace();
}
}  // namespace

Mat3 scatterInverse(const Mat3& m, double relTol, bool& degenerate) { return scatterInverseInternal(m, relTol, degenerate); }

void fitWeights(const std::vector<double>& radius, double largest, std::vector<double>& weight) {
    weight.resize(radius.size());
    for (size_t i = 0; i < radius.size(); ++i) {
        const double q = radius[i] / largest;  // exactly 1 where r is the largest
        weight[i] = q * q * q;
    }
}

void fitWeights(const std::vector<double>& radius, std::vector<double>& weight, double& wallWeight) {
    double largest = 0;
    for (double r : radius) largest = std::max(largest, r);
    fitWeights(radius, largest, weight);
    double sum = 0;
    for (double w : weight) sum += w;
    wallWeight = radius.empty() ? 1.0 : sum / double(radius.size());
    if (wallWeight == 1.0) weight.clear();  // all exactly 1 (equal balls): the fit's unweighted path, the same sums
}

void markDrainedWalls(const std::vector<Wall>& walls, std::vector<unsigned char>& flags) {
    flags.clear();
    if (std::none_of(walls.begin(), walls.end(), [](const Wall& w) { return w.drained; })) return;
    for (const Wall& w : walls) flags.push_back(w.drained);
}

void fitStrainIncrements(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<Vec3>& disp,
                         const std::vector<Vec3>& wallDisp, StrainFitResult& out) {
    std::vector<Vec3> ref(pos.size());
    for (size_t i = 0; i < pos.size(); ++i) ref[i] = pos[i] - disp[i];
    fitStrainIncrementsFromReference(L, ref, disp, wallDisp, out);
}

void fitStrainIncrementsFromReference(const SphereLinks& L, const std::vector<Vec3>& ref, const std::vector<Vec3>& disp,
                                      const std::vector<Vec3>& wallDisp, StrainFitResult& out) {
    const Index n = Index(ref.size());
    out.gradient.resize(n);
    out.volumetricIncrement.resize(n);
    out.ballInverse.resize(n);
    out.ballCentroid.resize(n);
    out.degenerate.resize(n);
    out.sparse.resize(n);
    out.currentInverse.resize(out.wantCurrent ? n : 0);
    out.currentCentroid.resize(out.wantCurrent ? n : 0);
    if (!out.weight.empty() && out.weight.size() != size_t(n)) throw std::invalid_argument("strain fit: one weight per ball");
    const double* weight = out.weight.empty() ? nullptr : out.weight.data();
    const bool mirrored = L.mirrors();
    long degenerateCount = 0, sparseCount = 0;
#pragma omp parallel for schedule(static) reduction(+ : degenerateCount, sparseCount)
    for (Index a = 0; a < n; ++a) {
        const Vec3 origin = ref[a];  // reference centre of the sphere
        MomentSums s;
        s.add(Vec3::Zero(), disp[a], weight ? weight[a] : 1.0);
        if (weight)
            accumulateMembers<true>(L, a, ref, disp, weight, s);
        else
            accumulateMembers<false>(L, a, ref, disp, weight, s);
        SetFit f;
        solveGradient(s, f);
        if (mirrored && L.mirrorStart[a + 1] > L.mirrorStart[a]) {
            // Images are points of the field like balls: the gradient fit takes them too. Those across a
            // drained wall go to the pressure-gradient fit alone (gradientOnly, from the first of them on).
            MomentSums gradientOnly;
            bool split = false;
            for (Index m = L.mirrorStart[a]; m < L.mirrorStart[a + 1]; ++m) {
                const Index b = L.mirrorBall[m];
                const unsigned mask = L.mirrorMask[m];
                auto dw = [&](Index k) -> const Vec3& { return wallDisp[L.wall[k]]; };
                const Vec3 x = imageAcross(L, a, mask, ref[b], [&](Index k) { return Vec3(L.wallFoot[k] - dw(k)); }) - origin;
                const Vec3 u = imageDisplacement(L, a, mask, disp[b], dw);
                const double w = weight ? weight[b] : 1.0;
                if (acrossDrainedWall(L, a, mask, out.drainedWall)) {
                    if (!split) gradientOnly = s;
                    split = true;
                    gradientOnly.add(x, u, w);
                    continue;
                }
                s.add(x, u, w);
                if (split) gradientOnly.add(x, u, w);
            }
            solveGradient(split ? gradientOnly : s, f);
            out.ballInverse[a] = f.inverse;
            out.ballCentroid[a] = f.centroid;
            if (split) solveGradient(s, f);
        } else {
            out.ballInverse[a] = f.inverse;
            out.ballCentroid[a] = f.centroid;
        }
        bool feet = false;  // a wall represented by its foot point (none when images stand for every wall)
        for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
            if (mirrored && L.wallMirrored[k]) continue;
            const Vec3& nrm = L.wallOutward[k];
            const Vec3& dw = wallDisp[L.wall[k]];
            const Vec3 x = L.wallFoot[k] - dw - origin;
            const Vec3 fitted = f.meanDisp + f.gradient * (x - f.centroid);
            s.add(x, nrm.dot(dw) * nrm + fitted - nrm.dot(fitted) * nrm, out.wallWeight);
            feet = true;
        }
        if (feet) solveGradient(s, f);
        out.degenerate[a] = f.degenerate;
        degenerateCount += f.degenerate ? 1 : 0;
        out.sparse[a] = f.degenerate || s.points < kMinFitPoints || s.n * s.n < kMinFitPoints * s.squares || shapeFactor(f.scatter) < kMinShape;
        sparseCount += out.sparse[a];
        out.gradient[a] = f.gradient;
        out.volumetricIncrement[a] = volumetricIncrement(s, f);
        if (out.wantCurrent) {
            const Mat3 current = f.scatter + f.cross + f.cross.transpose() + s.suu() - s.n * f.meanDisp * f.meanDisp.transpose();
            bool flat;
            out.currentInverse[a] = scatterInverseInternal(current, kDegenerateTol, flat);
            out.currentCentroid[a] = origin + f.centroid + f.meanDisp;
        }
    }
    out.degenerateCount = degenerateCount;
    out.sparseCount = sparseCount;
    if (sparseCount) borrowSparseIncrements(L, out);
}

void borrowSparseIncrements(const SphereLinks& L, StrainFitResult& out) {
    borrowFromNeighbours(L, out.sparse, out.volumetricIncrement, out.borrowed);
}

}  // namespace msflow
