#include "NetworkHomogenization.hpp"

#include <algorithm>
#include <cmath>

namespace msflow {

namespace {
// A permeameter along the axis: balls in contact with walls facing the axis hold the imposed field (the
// plates); walls along it stay free (no flux across them, the natural condition of the minimisation).
// Without such walls, the balls within two radii of the cloud's bounding faces normal to the axis hold it.
std::vector<unsigned char> plateSpheres(const SphereLinks& L, const std::vector<Vec3>& pos, const std::vector<double>& radius,
                                        const std::vector<Wall>& walls, int axis) {
    const Index n = Index(pos.size());
    std::vector<unsigned char> held(n, 0);
    bool plates = false;
    for (const auto& w : walls) plates = plates || std::abs(w.normal[axis]) > 0.5;
    if (plates) {
        for (Index a = 0; a < n; ++a)
            for (Index k = L.wallStart[a]; k < L.wallStart[a + 1]; ++k)
                if (L.wallDistance[k] < 1.1 * radius[a] && std::abs(L.wallOutward[k][axis]) > 0.5) held[a] = 1;
        return held;
    }
    double lo = pos[0][axis], hi = pos[0][axis];
    for (const auto& x : pos) {
        lo = std::min(lo, x[axis]);
        hi = std::max(hi, x[axis]);
    }
    for (Index a = 0; a < n; ++a) held[a] = pos[a][axis] - lo < 2 * radius[a] || hi - pos[a][axis] < 2 * radius[a];
    return held;
}
}  // namespace

HomogenizationResult homogenizeNetwork(const SphereLinks& L, const std::vector<double>& w, const std::vector<Vec3>& pos,
                                       const std::vector<double>& radius, const std::vector<Wall>& walls) {
    HomogenizationResult out;
    const Index n = Index(pos.size());
    if (n < 8) return out;
    std::vector<double> diag(n, 0.0);
    for (Index a = 0; a < n; ++a)
        for (Index k = L.start[a]; k < L.start[a + 1]; ++k) diag[a] += w[k];
    std::vector<unsigned char> held;

    // Laplacian restricted to the free spheres (held ones are zero in the fluctuation phi).
    auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
#pragma omp parallel for schedule(static)
        for (Index a = 0; a < n; ++a) {
            if (held[a] || diag[a] == 0) {
                y[a] = 0;
                continue;
            }
            double s = 0;
            for (Index k = L.start[a]; k < L.start[a + 1]; ++k) s += w[k] * (x[a] - x[L.other[k]]);
            y[a] = s;
        }
    };
    // Sums in the caller's order of the spheres (SpatialOrder.hpp).
    auto dot = [&](const std::vector<double>& x, const std::vector<double>& y) {
        double s = 0;
        forEachInCallerOrder(L.byCaller, n, [&](Index a) { s += x[a] * y[a]; });
        return s;
    };
    double meanField = 0, relaxed = 0;
    std::vector<double> phi(n), r(n), z(n), p(n), q(n);
    for (int axis = 0; axis < 3; ++axis) {
        held = plateSpheres(L, pos, radius, walls, axis);
        long freeCount = 0;
        for (Index a = 0; a < n; ++a) freeCount += (!held[a] && diag[a] > 0) ? 1 : 0;
        out.freeSpheres = std::max(out.freeSpheres, freeCount);
        // Residual of phi = 0: r = -L(x_axis) on the free spheres.
        double e0 = 0;
        forEachInCallerOrder(L.byCaller, n, [&](Index a) {
            double s = 0;
            for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
                const double dx = pos[L.other[k]][axis] - pos[a][axis];
                s += w[k] * dx;
                e0 += 0.5 * w[k] * dx * dx;  // each link is visited from both ends
            }
            r[a] = (held[a] || diag[a] == 0) ? 0 : s;
            phi[a] = 0;
        });
        for (Index a = 0; a < n; ++a) z[a] = diag[a] > 0 ? r[a] / diag[a] : 0;
        p = z;
        double rz = dot(r, z);
        const double stop = 1e-20 * std::max(rz, 1e-300);
        for (int it = 0; it < 20000 && rz > stop; ++it) {
            apply(p, q);
            const double alpha = rz / dot(p, q);
            for (Index a = 0; a < n; ++a) {
                phi[a] += alpha * p[a];
                r[a] -= alpha * q[a];
                z[a] = diag[a] > 0 ? r[a] / diag[a] : 0;
            }
            const double next = dot(r, z);
            for (Index a = 0; a < n; ++a) p[a] = z[a] + (next / rz) * p[a];
            rz = next;
            ++out.iterations;
        }
        double e = 0;
        forEachInCallerOrder(L.byCaller, n, [&](Index a) {
            for (Index k = L.start[a]; k < L.start[a + 1]; ++k) {
                const Index b = L.other[k];
                const double dp = pos[b][axis] - pos[a][axis] + phi[b] - phi[a];
                e += 0.5 * w[k] * dp * dp;
            }
        });
        meanField += e0;
        relaxed += e;
    }
    out.ratio = meanField > 0 ? std::clamp(relaxed / meanField, 1e-3, 1.0) : 1.0;
    return out;
}

}  // namespace msflow
