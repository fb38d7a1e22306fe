// Physical and numerical parameters of one fluid core, with the checks that turn bad input into a
// std::invalid_argument naming the parameter (the binding maps it to Python's ValueError).
#pragma once
#include <limits>
#include <string>

#include "SphereRadius.hpp"

namespace msflow {

// The paper's Table 1 values (py/msflow/paper.py names them for Python).
inline constexpr double kPaperFluidModulus = 2.0 * 3162277.6601683795;  // Ew [Pa], 2.0x10^6.5
inline constexpr double kPaperPermeability = 1e-3;                      // k [m/s]

enum class ForceModel { Consistent, Paper, Work };
enum class PressureLawKind { Paper, Porosity };
// How Darcy exchange advances an update: explicit sub-steps (DarcyExchange.hpp) or one implicit step (ImplicitDarcy.hpp).
enum class DarcyScheme { Explicit, Implicit };

struct Parameters {
    double fluidModulus = kPaperFluidModulus;         // Ew [Pa]
    double permeability = kPaperPermeability;         // bulk (hydraulic) permeability k [m/s]
    double fluidDensity = 1000.0;                     // rho_w [kg/m3]
    double gravity = 9.81;                            // g [m/s2], converts k [m/s] into k/(rho_w g)
    double sphereFactor = 2.0;                        // measurement-sphere radius / ball radius (the paper's 2)
    SphereRadiusRule sphereRadius = SphereRadiusRule::Packing;  // how f sizes each sphere (SphereRadius.hpp)
    double skin = 0.1;                                // neighbour-list skin, in units of the mean ball radius
    bool darcy = true;                                // exchange fluid between spheres (false: undrained spheres)
    bool substepping = true;                          // split the explicit Darcy step below its stability limit
    DarcyScheme darcyScheme = DarcyScheme::Explicit;
    bool networkCorrection = true;                    // scale conductances so the network has permeability k
    bool wallImages = false;                          // plane walls enter the fits as mirror images (Membership.hpp)
    bool drainedGap = false;                          // images across drained walls stay out of the strain (StrainFit.hpp)
    bool cellVolumeConstraint = true;                 // a closed cell's mean pressure follows its volume (CellVolumeConstraint.hpp)
    // The lowest excess pore pressure the fluid takes, cavitation pressure - back pressure [Pa] (Cavitation.hpp);
    // -infinity: no cavitation.
    double minimumPressure = -std::numeric_limits<double>::infinity();
    ForceModel forceModel = ForceModel::Consistent;
    PressureLawKind pressureLaw = PressureLawKind::Paper;

    // Throws std::invalid_argument("<name>: ...") for the first bad value.
    void validate() const;

    // k / (rho_w g): Darcy's law as flux = kappa * area * pressure difference / length [m2/(Pa s)].
    bool cavitates() const { return minimumPressure > -std::numeric_limits<double>::infinity(); }

    double darcyMobility() const { return permeability / (fluidDensity * gravity); }
};

ForceModel forceModelFromName(const std::string& name);
PressureLawKind pressureLawFromName(const std::string& name);
std::string forceModelName(ForceModel m);
std::string pressureLawName(PressureLawKind p);
DarcyScheme darcySchemeFromName(const std::string& name);
std::string darcySchemeName(DarcyScheme d);

}  // namespace msflow
