// Walls as the fluid sees them: rigid bodies that only translate (as triaxial platens, servo-driven box
// walls and the facets of a servo-driven cylinder do). A wall is an infinite plane or a triangular facet,
// described relative to its body position so that the caller only has to pass body positions each update.
#pragma once
#include <array>
#include <vector>

#include "Types.hpp"

namespace msflow {

struct Wall {
    enum class Shape { Plane, Facet };
    Shape shape = Shape::Plane;
    Vec3 position = Vec3::Zero();     // current body position
    Vec3 normal = Vec3::UnitZ();      // unit normal; for a plane it points into the fluid domain
    Vec3 planeOffset = Vec3::Zero();  // plane: a point of the plane relative to the body position
    std::array<Vec3, 3> vertices{};   // facet: vertices relative to the body position
    double givenArea = 0;             // wetted area imposed by the caller [m2]; <= 0: computed
    bool drained = false;             // pore pressure held at drainedPressure on this wall
    double drainedPressure = 0;       // [Pa]

    Vec3 planePoint() const { return shape == Shape::Plane ? Vec3(position + planeOffset) : Vec3(position + vertices[0]); }
    Vec3 vertex(int i) const { return position + vertices[i]; }
    // Closest point of the wall to x (the foot of the perpendicular for a plane).
    Vec3 closestPoint(const Vec3& x) const { return closestPointAt(x, position); }
    // The same with the body at bodyPosition instead of position (no copy of the wall needed).
    Vec3 closestPointAt(const Vec3& x, const Vec3& bodyPosition) const;
};

Wall makePlane(const Vec3& point, const Vec3& normal);
Wall makeFacet(const Vec3& bodyPosition, const std::array<Vec3, 3>& absoluteVertices);

// Closest point of triangle (a, b, c) to p.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace msflow
