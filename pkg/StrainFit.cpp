#include "StrainFit.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace msflow {

namespace {
constexpr double kDegenerateTol = 1e-6;

// Running sums of a member set in coordinates local to the sphere's reference centre.
struct MomentSums {
    double n = 0;
    Vec3 sx = Vec3::Zero(), su = Vec3::Zero();
    Mat3 sxx = Mat3::Zero(), sux = Mat3::Zero();
    void add(const Vec3& x, const Vec3& u) {
        n += 1;
        sx += x;
        su += u;
        sxx.noalias() += x * x.transpose();
        sux.noalias() += u * x.transpose();
    }
};

// Gradient G minimising sum |u~ - G x~|^2 about the centroids; returns the scatter inverse used.
Mat3 solveGradient(const MomentSums& s, Mat3& gradient, Vec3& centroid, Vec3& meanDisp, bool& degenerate) {
    centroid = s.sx / s.n;
    meanDisp = s.su / s.n;
    const Mat3 scatter = s.sxx - s.n * centroid * centroid.transpose();
    const Mat3 cross = s.sux - s.n * meanDisp * centroid.transpose();
    const Mat3 inv = scatterInverse(scatter, kDegenerateTol, degenerate);
    gradient.noalias() = cross * inv;
    return inv;
}
}  // namespace

Mat3 scatterInverse(const Mat3& m, double relTol, bool& degenerate) {
    const double tr = m.trace();
    degenerate = true;
    if (!(tr > 0)) return Mat3::Zero();
    const double tol = relTol * tr;
    // Cholesky pivots: all above tol means the set spans 3D comfortably.
    const double p0 = m(0, 0);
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

void fitStrainIncrements(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<Vec3>& disp,
                         const std::vector<Vec3>& wallDisp, StrainFitResult& out) {
    const Index n = Index(pos.size());
    out.gradient.resize(n);
    out.volumetricIncrement.resize(n);
    out.ballInverse.resize(n);
    out.ballCentroid.resize(n);
    out.degenerate.resize(n);
    long degenerateCount = 0;
#pragma omp parallel for schedule(static) reduction(+ : degenerateCount)
    for (Index a = 0; a < n; ++a) {
        const Vec3 origin = pos[a] - disp[a];  // reference centre of the sphere
        MomentSums s;
        s.add(Vec3::Zero(), disp[a]);
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            if (!L.member[k]) continue;
            const Index b = L.other[k];
            s.add(pos[b] - disp[b] - origin, disp[b]);
        }
        Mat3 g;
        Vec3 centroid, meanDisp;
        bool degenerate;
        out.ballInverse[a] = solveGradient(s, g, centroid, meanDisp, degenerate);
        out.ballCentroid[a] = centroid;
        if (L.wallStart[a + 1] > L.wallStart[a]) {
            for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k) {
                const Vec3& nrm = L.wallOutward[k];
                const Vec3& dw = wallDisp[L.wall[k]];
                const Vec3 x = L.wallFoot[k] - dw - origin;
                const Vec3 fitted = meanDisp + g * (x - centroid);
                s.add(x, nrm.dot(dw) * nrm + fitted - nrm.dot(fitted) * nrm);
            }
            solveGradient(s, g, centroid, meanDisp, degenerate);
        }
        out.degenerate[a] = degenerate;
        degenerateCount += degenerate ? 1 : 0;
        out.gradient[a] = g;
        out.volumetricIncrement[a] = g.trace();
    }
    out.degenerateCount = degenerateCount;
}

}  // namespace msflow
