#include "Walls.hpp"

#include <cmath>
#include <stdexcept>

namespace msflow {

Wall makePlane(const Vec3& point, const Vec3& normal) {
    const double len = normal.norm();
    if (!std::isfinite(len) || len < 1e-300) throw std::invalid_argument("normals: a wall normal must be finite and non-zero");
    if (!point.allFinite()) throw std::invalid_argument("wall positions: must be finite");
    Wall w;
    w.shape = Wall::Shape::Plane;
    w.position = point;
    w.normal = normal / len;
    return w;
}

Wall makeFacet(const Vec3& bodyPosition, const std::array<Vec3, 3>& v) {
    for (const auto& x : v)
        if (!x.allFinite()) throw std::invalid_argument("vertices: facet vertices must be finite");
    if (!bodyPosition.allFinite()) throw std::invalid_argument("wall positions: must be finite");
    const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]);
    const double scale = std::max((v[1] - v[0]).squaredNorm(), (v[2] - v[0]).squaredNorm());
    if (!(n.norm() > 1e-12 * scale) || scale == 0) throw std::invalid_argument("vertices: a facet has zero area (its normal is undefined)");
    Wall w;
    w.shape = Wall::Shape::Facet;
    w.position = bodyPosition;
    w.normal = n.normalized();
    for (int i = 0; i < 3; ++i) w.vertices[i] = v[i] - bodyPosition;
    return w;
}

Vec3 Wall::closestPointAt(const Vec3& x, const Vec3& body) const {
    if (shape == Shape::Plane) {
        const Vec3 p = body + planeOffset;
        return x - (x - p).dot(normal) * normal;
    }
    return closestPointOnTriangle(x, Vec3(body + vertices[0]), Vec3(body + vertices[1]), Vec3(body + vertices[2]));
}

// Regions of the triangle by barycentric sign tests: a vertex, an edge, or the interior.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace msflow
