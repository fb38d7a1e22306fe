#include "WettedArea.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace msflow {

Polygon clipByHalfSpace(const Polygon& poly, const Vec3& point, const Vec3& inward) {
    Polygon out;
    const size_t n = poly.size();
    if (n == 0) return out;
    // Points within a hair of the plane count as inside, so coplanar neighbours do not eat each other.
    double scale = 0;
    for (const auto& v : poly) scale = std::max(scale, (v - point).norm());
    const double tol = 1e-9 * std::max(scale, 1e-300);
    out.reserve(n + 2);
    for (size_t i = 0; i < n; ++i) {
        const Vec3& a = poly[i];
        const Vec3& b = poly[(i + 1) % n];
        const double da = (a - point).dot(inward), db = (b - point).dot(inward);
        const bool ina = da >= -tol, inb = db >= -tol;
        if (ina) out.push_back(a);
        if (ina != inb) out.push_back(a + (da / (da - db)) * (b - a));
    }
    return out;
}

double polygonArea(const Polygon& poly) {
    Vec3 s = Vec3::Zero();
    for (size_t i = 1; i + 1 < poly.size(); ++i) s += (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]);
    return 0.5 * s.norm();
}

void computeWettedAreas(const std::vector<Wall>& walls, const std::vector<Vec3>& inward, const std::vector<Vec3>& pos,
                        const std::vector<double>& radius, std::vector<double>& area, const Partition& part) {
    area.assign(walls.size(), 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
    double rMax = 0;
    for (size_t i = 0; i < pos.size(); ++i) {
        lo = lo.cwiseMin(pos[i]);
        hi = hi.cwiseMax(pos[i]);
        rMax = std::max(rMax, radius[i]);
    }
    if (!part.whole()) {  // the box of every core's balls, as maxima: extrema are exact in any order
        std::vector<double> extent{-lo[0], -lo[1], -lo[2], hi[0], hi[1], hi[2], rMax};
        part.max(extent);
        lo = Vec3(-extent[0], -extent[1], -extent[2]), hi = Vec3(extent[3], extent[4], extent[5]), rMax = extent[6];
    }
    if (!(hi[0] > -inf)) return;  // no balls
    // A ball reaches r beyond its centre; one more radius keeps walls standing slightly off the balls
    // inside the box, so that only the walls themselves clip a closed cell.
    lo.array() -= 2 * rMax;
    hi.array() += 2 * rMax;
    const double span = (hi - lo).norm();
    for (size_t w = 0; w < walls.size(); ++w) {
        const Wall& wall = walls[w];
        if (wall.givenArea > 0) {
            area[w] = wall.givenArea;
            continue;
        }
        Polygon poly;
        if (wall.shape == Wall::Shape::Facet) {
            poly = {wall.vertex(0), wall.vertex(1), wall.vertex(2)};
        } else {
            const Vec3& n = wall.normal;
            const Vec3 c = 0.5 * (lo + hi);
            const Vec3 centre = c - (c - wall.planePoint()).dot(n) * n;
            const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
            const double h = 2 * span;
            poly = {centre + h * (t1 + t2), centre + h * (-t1 + t2), centre + h * (-t1 - t2), centre + h * (t1 - t2)};
        }
        for (int axis = 0; axis < 3 && !poly.empty(); ++axis) {
            poly = clipByHalfSpace(poly, lo, Vec3::Unit(axis));
            poly = clipByHalfSpace(poly, hi, -Vec3::Unit(axis));
        }
        for (size_t o = 0; o < walls.size() && !poly.empty(); ++o)
            if (o != w && inward[o].squaredNorm() > 0) poly = clipByHalfSpace(poly, walls[o].planePoint(), inward[o]);
        area[w] = polygonArea(poly);
    }
}

CellGeometry closedCellGeometry(const std::vector<Wall>& walls, const Vec3& x0) {
    CellGeometry g;
    const size_t nw = walls.size();
    g.area.assign(nw, 0.0);
    g.inward.resize(nw);
    double reach = 0;
    for (size_t w = 0; w < nw; ++w) {
        const Vec3 p = walls[w].planePoint();
        const double side = (x0 - p).dot(walls[w].normal);
        if (walls[w].shape == Wall::Shape::Plane && side <= 0)
            throw std::invalid_argument("walls: the cell's interior point lies outside plane wall " + std::to_string(w));
        g.inward[w] = side >= 0 ? walls[w].normal : Vec3(-walls[w].normal);
        reach = std::max(reach, (walls[w].closestPoint(x0) - x0).norm());
        if (walls[w].shape == Wall::Shape::Facet)
            for (int k = 0; k < 3; ++k) reach = std::max(reach, (walls[w].vertex(k) - x0).norm());
    }
    const double h = 4 * reach + 1e-300;
    for (size_t w = 0; w < nw; ++w) {
        const Wall& wall = walls[w];
        Polygon poly;
        Vec3 centre = x0, t1 = Vec3::Zero(), t2 = Vec3::Zero();
        if (wall.shape == Wall::Shape::Facet) {
            poly = {wall.vertex(0), wall.vertex(1), wall.vertex(2)};
        } else {
            const Vec3& n = wall.normal;
            centre = x0 - (x0 - wall.planePoint()).dot(n) * n;
            t1 = n.unitOrthogonal();
            t2 = n.cross(t1);
            poly = {centre + h * (t1 + t2), centre + h * (-t1 + t2), centre + h * (-t1 - t2), centre + h * (t1 - t2)};
        }
        for (size_t o = 0; o < nw && !poly.empty(); ++o)
            if (o != w) poly = clipByHalfSpace(poly, walls[o].planePoint(), g.inward[o]);
        // A plane still reaching the edge of its clipping square is not closed off by the other walls.
        if (wall.shape == Wall::Shape::Plane)
            for (const auto& v : poly)
                if (std::max(std::abs(t1.dot(v - centre)), std::abs(t2.dot(v - centre))) > 0.999 * h)
                    throw std::invalid_argument("walls: the cell is open (plane wall " + std::to_string(w) + " is not bounded by the others)");
        g.area[w] = polygonArea(poly);
        g.volume += g.area[w] * (x0 - wall.planePoint()).dot(g.inward[w]) / 3.0;
    }
    return g;
}
}  // namespace msflow
