// Darcy exchange between neighbouring measurement spheres (the paper's dQ_AB = k pi r^2 dt (P_B - P_A) /
// (rho_w g L_AB)), explicit in time, with drained walls held at their pressure by mirror images, and
// sub-stepped below its stability limit.
//
// Sphere A stores V_A / M_A of fluid per pascal (V_A its volume, M_A the pressure law's modulus), so that
// V_A dp_A / M_A = sum_B C_AB (p_B - p_A) dt and, with closed walls, sum_A V_A p_A / M_A is conserved.
#pragma once
#include <vector>

#include "Membership.hpp"
#include "Parameters.hpp"

namespace msflow {

struct DarcyNetwork {
    std::vector<double> conductance;  // C_AB [m3/(Pa s)], aligned with the sphere candidates (0 for a candidate that is no link)
    std::vector<double> rate;         // M_A / V_A [Pa/m3]
    // Mirror images across the walls a sphere cuts, CSR over spheres. The pair (A, B'), B' the image of B,
    // contributes C' (held + sign p_B - p_A): a closed wall reflects the pressure evenly (sign +1, no flux
    // through it), a drained one oddly about its pressure p_D (sign -1, held = 2 p_D).
    struct Ghost {
        Index other;         // B
        double conductance;  // C'
        double held;         // 2 p_D for a drained wall, else 0
        double sign;         // -1 drained, +1 closed
    };
    std::vector<Index> ghostStart;
    std::vector<Ghost> ghost;
    std::vector<std::vector<Ghost>> threadGhosts;  // scratch: each thread's images while the network is built
    std::vector<double> sphereMoment; // scratch: sum of w d^2 over each sphere's links and images [m3]
    double meanFieldCorrection = 1;   // 6 sum V / sum (w d^2): the mean-field part of the correction
    double correction = 1;  // conductance scale that gives the network the input permeability (1: as written)
    double stableStep = 0;  // Gershgorin bound of the explicit step [s]; infinite if nothing flows
};

// With networkCorrection, conductances are scaled by 6 sum V_A / sum (w d^2) over links and images
// (w d^2): the condition for the network operator to be k/(rho_w g) div grad p on smooth fields; the
// disorderFactor (1 / the homogenized ratio of NetworkHomogenization) makes up for what disorder loses.
void buildDarcyNetwork(const SphereLinks& links, const std::vector<Vec3>& pos, const std::vector<double>& radius,
                       const std::vector<double>& sphereRadius, const std::vector<Wall>& walls, const std::vector<double>& modulus, const Parameters& params,
                       double disorderFactor, DarcyNetwork& net);

// w_AB = pi r_A r_B / d_AB for every link (d clamped at half the radii's sum), 0 for candidates that are no link.
void linkWeights(const SphereLinks& links, const std::vector<double>& radius, std::vector<double>& weight);

// Advances the pressures by dt; splits dt into equal sub-steps no longer than half the stable bound when
// substepping, else takes one step (which may diverge: that is what the switch is for). Returns the count.
// On a core that holds part of the cell (SphereLinks::partition) the halo's pressures are refreshed from their
// owners before every sub-step, so that the owned spheres' flows are the whole cell's.
long exchangeFluid(const DarcyNetwork& net, const SphereLinks& links, double dt, bool substepping,
                   std::vector<double>& pressure, std::vector<double>& scratch);

// y -> K y, the positive semi-definite operator of the exchange, dp/dt = -K p + held terms (the halo's rows of y
// must be their owners'; the halo's rows of the result are not trusted).
void applyDarcyOperator(const DarcyNetwork& net, const SphereLinks& links, const std::vector<double>& y, std::vector<double>& out);

// <x, y> = sum_A x_A y_A / R_A (R_A = M_A / V_A) over the cell, in the caller's order: the product in which K is
// self-adjoint.
double storageProduct(const DarcyNetwork& net, const SphereLinks& links, const std::vector<double>& x, const std::vector<double>& y);

// Largest stable explicit step, 2 / lambda_max of the network operator, by power iteration. The Rayleigh
// quotient approaches lambda_max from below, so the figure errs at most slightly high.
double criticalDarcyStep(const DarcyNetwork& net, const SphereLinks& links, int maxIterations = 2000);

// sum_A V_A p_A / M_A [m3]: the fluid volume that Darcy exchange conserves between closed walls.
double fluidContent(const DarcyNetwork& net, const SphereLinks& links, const std::vector<double>& pressure);

}  // namespace msflow
