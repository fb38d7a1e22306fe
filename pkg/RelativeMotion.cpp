#include "RelativeMotion.hpp"

#include <cmath>

namespace msflow {

namespace {
// A member set whose scatter has a pivot below this times its trace does not span 3D.
constexpr double kFlatTol = 1e-6;
// The reach taken for a ball whose members do not span 3D: its reference also moves with its linked spheres'
// gradients, whose members are not summed here, so twice a centred ball's reach is taken.
constexpr double kFlatReach = 4.0;

// The gradient of a ball whose members do not span 3D: the mean of its linked spheres' fitted gradients where
// those spheres are not sparse (zero when none is), as a sparse sphere borrows their strain.
Mat3 linkedGradient(const SphereLinks& L, const StrainFitResult& fit, Index a) {
    Mat3 sum = Mat3::Zero();
    long count = 0;
    for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
        const Index b = L.other[k];
        if (!L.link[k] || fit.sparse[b]) continue;
        sum += fit.gradient[b];
        ++count;
    }
    return count ? Mat3(sum / double(count)) : Mat3::Zero();
}
}  // namespace

void relativeMotion(const SphereLinks& L, const std::vector<Vec3>& refX, const std::vector<Vec3>& disp,
                    const StrainFitResult& fit, RelativeMotion& out) {
    const Index n = Index(refX.size());
    out.displacement.assign(n, Vec3::Zero());
    out.reach.assign(n, 1.0);
    const bool weighted = !fit.weight.empty();
#pragma omp parallel for schedule(static)
    for (Index a = 0; a < n; ++a) {
        // Sums about the ball's own reference position, which keeps their digits.
        double sw = 0;
        Vec3 sx = Vec3::Zero(), su = Vec3::Zero();
        Mat3 sxx = Mat3::Zero(), sux = Mat3::Zero();
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            if (!L.member[k]) continue;
            const Index b = L.other[k];
            const double w = weighted ? fit.weight[b] : 1.0;
            const Vec3 x = refX[b] - refX[a];
            sw += w;
            sx += w * x;
            su += w * disp[b];
            sxx += w * x * x.transpose();
            sux += w * disp[b] * x.transpose();
        }
        if (sw == 0) continue;
        const Vec3 centroid = sx / sw, mean = su / sw;
        bool flat = false;
        const Mat3 inverse = scatterInverse(sxx - sw * centroid * centroid.transpose(), kFlatTol, flat);
        if (flat) {
            out.displacement[a] = disp[a] - (mean - linkedGradient(L, fit, a) * centroid);
            out.reach[a] = kFlatReach;
            continue;
        }
        const Mat3 gradient = (sux - sw * mean * centroid.transpose()) * inverse;
        out.displacement[a] = disp[a] - (mean - gradient * centroid);  // the members' affine motion at the ball
        // The reference is sum_b c_b u_b with c_b = w_b (1 / sw - (x_b - centroid)^T S^-1 centroid).
        const Vec3 lever = inverse * centroid;
        double reach = 1.0;
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
            if (!L.member[k]) continue;
            const Index b = L.other[k];
            const double w = weighted ? fit.weight[b] : 1.0;
            reach += std::abs(w * (1.0 / sw - (refX[b] - refX[a] - centroid).dot(lever)));
        }
        out.reach[a] = reach;
    }
}

}  // namespace msflow
