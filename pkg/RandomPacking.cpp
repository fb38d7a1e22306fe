#include "RandomPacking.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "CellGrid.hpp"

namespace msflow {

namespace {
// splitmix64: the same stream on every platform, unlike std::uniform_real_distribution.
struct Random {
    std::uint64_t state;
    double uniform() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return double(z >> 11) / double(1ull << 53);
    }
};
}  // namespace

Packing relaxedPacking(Index n, const Vec3& lo, const Vec3& hi, double radius, double spread, std::uint64_t seed, int iterations) {
    if (n < 0) throw std::invalid_argument("n: must be >= 0");
    if (!(radius > 0) || !std::isfinite(radius)) throw std::invalid_argument("radius: must be finite and > 0");
    if (!(spread >= 0 && spread < 1)) throw std::invalid_argument("spread: must be in [0, 1)");
    if (!((hi - lo).minCoeff() > 2 * radius * (1 + spread))) throw std::invalid_argument("box: must be wider than a ball");
    Random rng{seed};
    Packing p;
    p.radii.resize(n);
    p.positions.resize(n);
    for (Index i = 0; i < n; ++i) {
        p.radii[i] = radius * (1 + spread * (2 * rng.uniform() - 1));
        for (int k = 0; k < 3; ++k) p.positions[i][k] = lo[k] + p.radii[i] + (hi[k] - lo[k] - 2 * p.radii[i]) * rng.uniform();
    }
    const double rMax = radius * (1 + spread);
    CellGrid grid;
    std::vector<Vec3> shift(n);
    for (int it = 0; it < iterations; ++it) {
        grid.build(p.positions, 2 * rMax);
        double worst = 0;
#pragma omp parallel for schedule(static) reduction(max : worst)
        for (Index a = 0; a < n; ++a) {
            Vec3 s = Vec3::Zero();
            grid.forEachNear(p.positions[a], [&](Index b) {
                if (b == a) return;
                const Vec3 d = p.positions[a] - p.positions[b];
                const double dist = d.norm(), overlap = p.radii[a] + p.radii[b] - dist;
                if (overlap <= 0 || dist == 0) return;
                worst = std::max(worst, overlap);
                s += (0.5 * overlap / dist) * d;  // each ball of the pair takes half the overlap
            });
            shift[a] = s;
        }
        for (Index a = 0; a < n; ++a) {
            p.positions[a] += shift[a];
            for (int k = 0; k < 3; ++k) p.positions[a][k] = std::clamp(p.positions[a][k], lo[k] + p.radii[a], hi[k] - p.radii[a]);
        }
        p.maxOverlap = worst / radius;
        if (p.maxOverlap < 1e-3) break;
    }
    return p;
}

}  // namespace msflow
