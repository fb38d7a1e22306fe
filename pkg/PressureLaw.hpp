// Pressure laws: the modulus M that turns a volumetric strain of a measurement sphere into a change of its
// pore pressure, dp = -M d(eps_v) (compression, d(eps_v) < 0, raises the pressure). The same M converts a
// fluid volume exchanged by Darcy flow into pressure (storage V/M). A new law is one new class here.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "Parameters.hpp"
#include "Types.hpp"

namespace msflow {

class PressureLaw {
public:
    virtual ~PressureLaw() = default;
    virtual std::string name() const = 0;
    // Per-sphere modulus [Pa] from the fluid modulus and the sphere's solid fraction.
    virtual void moduli(double fluidModulus, const std::vector<double>& solidFraction, std::vector<double>& modulus) const = 0;
    virtual bool needsSolidFraction() const = 0;
};

// The paper: u = Ew eps_v, whatever the porosity.
class PaperPressureLaw : public PressureLaw {
public:
    std::string name() const override { return "paper"; }
    void moduli(double fluidModulus, const std::vector<double>& phi, std::vector<double>& m) const override;
    bool needsSolidFraction() const override { return false; }
};

// Fluid filling the pores: u = (K_f / n) eps_v, with n the porosity of the measurement sphere (the law
// YADE's FlowEngine uses, and the one that gives Skempton's B = 1 / (1 + n K_skel / K_f)).
class PorosityPressureLaw : public PressureLaw {
public:
    std::string name() const override { return "porosity"; }
    void moduli(double fluidModulus, const std::vector<double>& phi, std::vector<double>& m) const override;
    bool needsSolidFraction() const override { return true; }
};

std::unique_ptr<PressureLaw> makePressureLaw(PressureLawKind kind);

// p -= M * d(eps_v) for every sphere.
void applyUndrainedTerm(const std::vector<double>& modulus, const std::vector<double>& volumetricIncrement,
                        std::vector<double>& pressure);

}  // namespace msflow
