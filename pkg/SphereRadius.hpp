// The radius of every ball's measurement sphere. The paper's packings are monodisperse and its sphere is
// twice the ball's radius; it says nothing of graded packings. There, 2 r_A gives a fine ball a sphere that
// holds little more than its own contacts, so its strain fit rests on 2-5 members and its pressure on noise
// (doc/method.md, "Graded packings"). The 'packing' rule keeps the paper's shell of (f - 1) radii around the
// ball but measures it in the packing's mean radius: rho_A = r_A + (f - 1) r_mean. Both rules give f r
// exactly when all radii are equal. A new rule is one more case here.
#pragma once
#include <string>
#include <vector>

namespace msflow {

enum class SphereRadiusRule { Ball, Packing };

SphereRadiusRule sphereRadiusRuleFromName(const std::string& name);
std::string sphereRadiusRuleName(SphereRadiusRule rule);

// What the rules and the strain fit's weights read of the packing's radii: a core that holds part of a cell
// (Partition.hpp) takes the whole cell's.
struct RadiusStats {
    double count = 0, sum = 0, smallest = 0, largest = 0;
    double mean() const { return count > 0 ? sum / count : 0; }
};
RadiusStats radiusStats(const std::vector<double>& radius);

// rho_A for every ball from its radius r_A and sphereFactor f: 'ball' f r_A, 'packing' r_A + (f - 1) r_mean.
void measurementRadii(const std::vector<double>& radius, double sphereFactor, SphereRadiusRule rule, std::vector<double>& rho);
// The same with the mean and extremes of the cell the balls belong to.
void measurementRadii(const std::vector<double>& radius, double sphereFactor, SphereRadiusRule rule, const RadiusStats& cell,
                      std::vector<double>& rho);

}  // namespace msflow
