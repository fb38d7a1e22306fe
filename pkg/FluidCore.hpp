// One fluid update of the measurement-sphere method, stage by stage:
//   membership -> strain fit -> solid fraction -> undrained pressure term -> Darcy exchange -> pore forces
//   -> cell-volume constraint (a closed cell's uniform pressure correction, with its wall forces).
// With a pressure floor (cavitation) the constraint and then the floor come before the pore forces instead.
// Arrays in (ball centres, radii, wall body positions), arrays out (pressures, forces, strains, diagnostics),
// every per-ball array in the caller's order of the balls; inside, the balls are kept in an order of the core's
// own (SpatialOrder.hpp) that never changes a result.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "Cavitation.hpp"
#include "CellVolumeConstraint.hpp"
#include "DarcyExchange.hpp"
#include "ImplicitDarcy.hpp"
#include "NetworkHomogenization.hpp"
#include "Partition.hpp"
#include "PoreForce.hpp"
#include "PressureLaw.hpp"
#include "RelativeMotion.hpp"
#include "StrainFit.hpp"
#include "WettedArea.hpp"

namespace msflow {

// A non-finite pressure or force: the run must stop rather than feed NaNs to the DEM.
struct NumericalFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Diagnostics {
    long updates = 0;               // fluid updates done
    long membershipRebuilds = 0;    // full rebuilds of the candidate lists (CandidateLists.hpp)
    long membershipLocalRebuilds = 0;  // updates that searched again around a few fast balls only
    long refoundBalls = 0;          // balls those local rebuilds searched again, in total
    double skin = 0;                // the candidate lists' skin in use, in mean radii (it adapts: CandidateLists.hpp)
    long substeps = 0;              // Darcy sub-steps in the last update (1 for the implicit scheme)
    long darcyIterations = 0;       // the implicit scheme's conjugate-gradient iterations in the last update
    long degenerateSpheres = 0;     // spheres whose member set did not span 3D in the last update
    long sparseSpheres = 0;         // spheres that took their neighbours' strain in the last update (StrainFit.hpp)
    long cavitatedSpheres = 0;      // spheres held at the pressure floor with vapour after the last update (Cavitation.hpp)
    double stableStep = 0;          // bound of the explicit Darcy step in the last update [s]
    double networkCorrection = 1;   // conductance factor that gives the network the input permeability
    double meanFieldCorrection = 1; // its mean-field part
    double disorderRatio = 1;       // homogenized / mean-field conductivity of the network
    double lastDt = 0;              // time covered by the last update [s]
    double darcyStep = 0;           // length of each Darcy (sub-)step in the last update or exchange [s]
    double meanLinks = 0;           // Darcy neighbours per sphere
    double meanMembers = 0;         // ball members per sphere (the ball itself included)
    double meanWallMembers = 0;     // walls per sphere
    // Wall time of the stages of the last update [s] (forces: with the cell-volume constraint after them).
    double timeMembership = 0, timeStrainFit = 0, timePressure = 0, timeDarcy = 0, timeForces = 0;
    // The same summed over every update since the core was made [s] (benchmarks difference them).
    double totalMembership = 0, totalStrainFit = 0, totalPressure = 0, totalDarcy = 0, totalForces = 0;
};

class FluidCore {
public:
    // The widest the candidate lists' skin grows to [mean radii]: 1 lengthens the lists 2.4x at the default sphere.
    static constexpr double kWidestSkin = 1.0;
    explicit FluidCore(const Parameters& params = Parameters());

    void setParameters(const Parameters& params);
    const Parameters& parameters() const { return params_; }

    // New ball set: positions become the reference, pressures start at zero (excess pore pressure).
    void setBalls(const std::vector<Vec3>& pos, const std::vector<double>& radius);
    // Makes this core the holder of part of a cell (Partition.hpp): owned[i] (caller's order) marks the balls it
    // answers for, the others are its halo; exchange reaches the other cores, each of which calls this, and then
    // every update, at the same time. The owned balls' pressures, strains and forces, and the walls' forces (the
    // same on every core), are then the whole cell's; the halo's rows are not. The mean ball size and the sums
    // over the cell are every core's; the disorder ratio, which is not measured on part of a cell, must be the
    // whole cell's (setDisorderRatio) when networkCorrection is on. The diagnostics count the halo too. A new
    // setBalls makes the core whole again. Throws for the work force model (its forces read the halo spheres'
    // strain derivatives) and, later, from the fluid-stiffness products.
    void setPartition(const std::vector<unsigned char>& owned, std::shared_ptr<Exchange> exchange);
    bool partitioned() const { return !partition_->whole(); }
    // New wall set; their body positions become the reference.
    void setWalls(const std::vector<Wall>& walls);

    // One fluid update covering dt seconds, from the reference configuration to (pos, wallPos).
    void step(const std::vector<Vec3>& pos, const std::vector<Vec3>& wallPos, double dt);
    // Darcy exchange alone over dt on the network of the last update (positions unchanged).
    void exchange(double dt);

    std::vector<double> pressures() const { return order_.toCaller(pressure_); }
    void setPressures(const std::vector<double>& p);
    std::vector<Vec3> ballForces() const { return order_.toCaller(ballForce_); }
    const std::vector<Vec3>& wallForces() const { return wallForce_; }
    std::vector<double> volumetricIncrements() const { return order_.toCaller(fit_.volumetricIncrement); }
    std::vector<double> volumetricStrains() const { return order_.toCaller(cumulativeStrain_); }
    void setVolumetricStrains(const std::vector<double>& e);
    std::vector<double> solidFractions() const { return order_.toCaller(solidFraction_); }
    const std::vector<double>& wettedAreas() const { return wettedArea_; }
    // Per ball, its displacement over the last update relative to its measurement sphere's members' affine
    // motion [m], and that reference's reach (RelativeMotion.hpp): what a drag on the balls' motion through the
    // fluid acts on. The rows of a partitioned core's halo are not the cell's.
    RelativeMotion relativeMotion() const;
    std::vector<unsigned char> degenerate() const { return order_.toCaller(fit_.degenerate); }
    std::vector<unsigned char> sparse() const { return order_.toCaller(fit_.sparse); }
    // The closed cell's volume at the last update, the cell-volume constraint's state [m3] (NaN: none yet).
    double cellVolume() const { return volumeConstraint_.volume; }
    void setCellVolume(double volume);
    // Per sphere, the vapour of a cavitated fluid [Pa of its pressure below the floor] (Cavitation.hpp): state.
    std::vector<double> vapour() const { return order_.toCaller(cavitation_.vapour); }
    void setVapour(const std::vector<double>& v);
    std::vector<Vec3> referencePositions() const { return order_.toCaller(refPos_); }
    const std::vector<Vec3>& referenceWallPositions() const { return refWallPos_; }
    // Restores the reference configuration saved with a scene (for save / reload).
    void setReference(const std::vector<Vec3>& pos, const std::vector<Vec3>& wallPos);
    std::vector<double> radii() const { return order_.toCaller(radius_); }
    std::vector<double> sphereRadii() const { return order_.toCaller(sphereRadius_); }
    const std::vector<Wall>& walls() const { return walls_; }
    // The last update's links, in the caller's order of the balls (a copy).
    SphereLinks links() const { return linksInCallerOrder(membership_.links(), order_); }
    // Whether the next setBalls lays the balls out in space (the default) or keeps the caller's order: no
    // result depends on it, only the speed of large specimens does (SpatialOrderTest; benchmark_core.py).
    void setSpatialOrder(bool on) { spatialOrder_ = on; }
    // The layout the last setBalls chose.
    const SpatialOrder& layout() const { return order_; }

    const Diagnostics& diagnostics() const { return diag_; }
    // Measure the network's disorder correction again at the next update (it is measured once per ball set).
    void recalibrate() { homogenized_ = false; }
    // The measured disorder ratio is part of the state: restore it with the pressures to continue a run.
    double disorderRatio() const { return homogenization_.ratio; }
    void setDisorderRatio(double ratio);
    // K_f v [N per m of v]: the pore forces, as a stiffness (-dF/dx), that displacing the balls by v from the last
    // update's configuration, walls held, adds through the undrained pressure term (FluidSpring.cpp). No state
    // changes; the leapfrog step's bound reads the largest eigenvalue of this operator.
    std::vector<Vec3> fluidStiffnessProduct(const std::vector<Vec3>& v) const;
    // The walls' fluid stiffness, row-major (walls x walls) [N/m]: entry (w, j) is the outward pore force on wall w
    // per metre that wall j moves into the cell from the last update's configuration, the balls held (the
    // undrained term, the force model and the cell-volume constraint, linearised; FluidSpring.cpp). What a wall
    // servo faces within a step. No state changes.
    std::vector<double> wallFluidStiffness() const;
    // 2 / lambda_max of the last update's Darcy network [s] (infinite if nothing can flow).
    double criticalStep() const;
    // Fluid volume sum V_A p_A / M_A [m3] on the last network.
    double fluidContent() const;
    // The closed cell the walls bound at wallPos around interiorPoint: areas and volume (lumped models).
    CellGeometry cellGeometry(const std::vector<Vec3>& wallPos, const Vec3& interiorPoint) const;
    long ballCount() const { return long(radius_.size()); }
    long wallCount() const { return long(walls_.size()); }

private:
    void checkFinite() const;
    // Darcy exchange over dt by the parameters' scheme, with its counts in the diagnostics.
    void exchangeByScheme(double dt);
    void layoutSphereRadii(const std::vector<double>& callerRadius);  // with cellRadii_
    // The cell's radii, sphere radii and fit weights from every core's owned balls (setPartition).
    void takeCellRadii(const std::vector<unsigned char>& owned);
    // A strain fit's inputs as the update's own fit has them (weights, drained walls, what the force model needs).
    StrainFitResult fitInputs() const;
    // The strain fit's drained-wall flags: the drained walls with drainedGap, none without.
    std::vector<unsigned char> drainedGapWalls() const;
    Parameters params_;
    bool spatialOrder_ = true;
    SpatialOrder order_;
    std::unique_ptr<PressureLaw> law_;
    std::unique_ptr<PoreForceModel> forceModel_;
    std::vector<double> radius_, sphereRadius_;
    RadiusStats cellRadii_;  // the cell's (every core's, when partitioned)
    double meanRadius_ = 0;
    double ballVolumeSum_ = 0;  // sum r^3: the cell-volume constraint's weights and the cell's porosity
    std::vector<Vec3> pos_, refPos_, disp_, refX_;  // the core's order (order_), as every array below
    std::vector<Wall> walls_;
    std::vector<Vec3> refWallPos_, wallDisp_, wallInward_;
    std::vector<double> pressure_, scratch_, cumulativeStrain_, solidFraction_, modulus_, wettedArea_;
    std::vector<Vec3> ballForce_, wallForce_;
    std::unique_ptr<Partition> partition_ = std::make_unique<Partition>();  // the links point at it: it stays put when the core moves
    Membership membership_;
    StrainFitResult fit_;
    CellVolumeConstraint volumeConstraint_;
    Cavitation cavitation_;
    DarcyNetwork network_;
    ImplicitDarcyScratch implicitScratch_;
    bool haveNetwork_ = false;
    bool homogenized_ = false;
    HomogenizationResult homogenization_;
    Diagnostics diag_;
};

}  // namespace msflow
