#include "Parameters.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace msflow {

namespace {
void requireFinitePositive(double value, const char* name, bool allowZero) {
    if (!std::isfinite(value)) throw std::invalid_argument(std::string(name) + ": must be finite, got " + std::to_string(value));
    if (value < 0 || (!allowZero && value == 0))
        throw std::invalid_argument(std::string(name) + (allowZero ? ": must be >= 0" : ": must be > 0") + ", got " + std::to_string(value));
}
}  // namespace

void Parameters::validate() const {
    requireFinitePositive(fluidModulus, "fluidModulus", false);
    requireFinitePositive(permeability, "permeability", true);
    requireFinitePositive(fluidDensity, "fluidDensity", false);
    requireFinitePositive(gravity, "gravity", false);
    requireFinitePositive(sphereFactor, "sphereFactor", false);
    if (sphereFactor < 1.0) throw std::invalid_argument("sphereFactor: a measurement sphere must contain its ball (>= 1), got " + std::to_string(sphereFactor));
    requireFinitePositive(skin, "skin", true);
    if (std::isnan(minimumPressure) || minimumPressure > 0 || minimumPressure == std::numeric_limits<double>::infinity())
        throw std::invalid_argument("minimumPressure: must be <= 0 (an excess pressure: cavitation pressure - back pressure), "
                                    "or -inf for none, got " + std::to_string(minimumPressure));
}

ForceModel forceModelFromName(const std::string& name) {
    if (name == "consistent") return ForceModel::Consistent;
    if (name == "paper") return ForceModel::Paper;
    if (name == "work") return ForceModel::Work;
    throw std::invalid_argument("forceModel: expected 'consistent', 'work' or 'paper', got '" + name + "'");
}

PressureLawKind pressureLawFromName(const std::string& name) {
    if (name == "paper") return PressureLawKind::Paper;
    if (name == "porosity") return PressureLawKind::Porosity;
    throw std::invalid_argument("pressureLaw: expected 'paper' or 'porosity', got '" + name + "'");
}

std::string forceModelName(ForceModel m) {
    return m == ForceModel::Consistent ? "consistent" : m == ForceModel::Work ? "work" : "paper";
}
std::string pressureLawName(PressureLawKind p) { return p == PressureLawKind::Paper ? "paper" : "porosity"; }

DarcyScheme darcySchemeFromName(const std::string& name) {
    if (name == "explicit") return DarcyScheme::Explicit;
    if (name == "implicit") return DarcyScheme::Implicit;
    throw std::invalid_argument("darcyScheme: expected 'explicit' or 'implicit', got '" + name + "'");
}
std::string darcySchemeName(DarcyScheme d) { return d == DarcyScheme::Explicit ? "explicit" : "implicit"; }

}  // namespace msflow
