#include "FluidCore.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "NetworkHomogenization.hpp"
#include "SolidFraction.hpp"
#include "WettedArea.hpp"

namespace msflow {

namespace {
double secondsSince(std::chrono::steady_clock::time_point& t) {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
}

void requireSize(size_t got, size_t want, const char* name) {
    if (got != want) {
        std::ostringstream s;
        s << name << ": expected " << want << " entries, got " << got;
        throw std::invalid_argument(s.str());
    }
}
void requireFinite(const std::vector<Vec3>& v, const char* name) {
    for (size_t i = 0; i < v.size(); ++i)
        if (!v[i].allFinite()) throw std::invalid_argument(std::string(name) + ": entry " + std::to_string(i) + " is not finite");
}
}  // namespace

FluidCore::FluidCore(const Parameters& params) {
    membership_.setPartition(partition_.get());
    setParameters(params);
}

void FluidCore::setParameters(const Parameters& params) {
    params.validate();
    if (partitioned() && params.forceModel == ForceModel::Work)
        throw std::invalid_argument("forceModel: 'work' reads the halo spheres' strain derivatives, which a core holding part of a cell lacks");
    if (params.sphereFactor != params_.sphereFactor || params.sphereRadius != params_.sphereRadius || params.skin != params_.skin)
        membership_.invalidate();
    params_ = params;
    layoutSphereRadii(order_.toCaller(radius_));
    law_ = makePressureLaw(params.pressureLaw);
    forceModel_ = makePoreForceModel(params.forceModel);
    membership_.setMirrors(params.wallImages);
    if (!params_.cavitates()) std::fill(cavitation_.vapour.begin(), cavitation_.vapour.end(), 0.0);
    haveNetwork_ = false;
}

void FluidCore::setBalls(const std::vector<Vec3>& pos, const std::vector<double>& radius) {
    requireSize(radius.size(), pos.size(), "radii");
    requireFinite(pos, "positions");
    double cubes = 0;
    for (size_t i = 0; i < radius.size(); ++i) {
        if (!std::isfinite(radius[i]) || radius[i] <= 0)
            throw std::invalid_argument("radii: entry " + std::to_string(i) + " must be finite and > 0, got " + std::to_string(radius[i]));
        cubes += radius[i] * radius[i] * radius[i];
    }
    *partition_ = Partition();
    cellRadii_ = radiusStats(radius);
    ballVolumeSum_ = cubes;
    volumeConstraint_ = CellVolumeConstraint();
    meanRadius_ = cellRadii_.mean();
    // A sphere's members lie in its own row of cells and the rows beside it.
    order_.build(pos, 2 * params_.sphereFactor * meanRadius_, spatialOrder_);
    membership_.setOrder(order_);
    radius_ = order_.toInner(radius);
    layoutSphereRadii(radius);
    refPos_ = order_.toInner(pos);
    const size_t n = pos.size();
    pressure_.assign(n, 0.0);
    cumulativeStrain_.assign(n, 0.0);
    cavitation_.vapour.assign(n, 0.0);
    ballForce_.assign(n, Vec3::Zero());
    fit_ = StrainFitResult();
    fitWeights(radius, fit_.weight, fit_.wallWeight);  // in the caller's order: its mean is a sum over the balls
    if (!fit_.weight.empty()) fit_.weight = order_.toInner(fit_.weight);
    homogenized_ = false;
    homogenization_ = HomogenizationResult();
    membership_.invalidate();
    haveNetwork_ = false;
}

std::vector<unsigned char> FluidCore::drainedGapWalls() const {
    std::vector<unsigned char> flags;
    if (params_.drainedGap) markDrainedWalls(walls_, flags);
    return flags;
}

StrainFitResult FluidCore::fitInputs() const {
    StrainFitResult fit;
    fit.weight = fit_.weight;
    fit.wallWeight = fit_.wallWeight;
    fit.drainedWall = drainedGapWalls();
    fit.wantCurrent = forceModel_->needsStrainDerivative();
    return fit;
}

void FluidCore::layoutSphereRadii(const std::vector<double>& callerRadius) {
    std::vector<double> rho;
    measurementRadii(callerRadius, params_.sphereFactor, params_.sphereRadius, cellRadii_, rho);
    sphereRadius_ = order_.toInner(rho);
}

void FluidCore::setPartition(const std::vector<unsigned char>& owned, std::shared_ptr<Exchange> exchange) {
    requireSize(owned.size(), radius_.size(), "owned");
    if (!exchange) throw std::invalid_argument("exchange: a core that holds part of a cell needs one to reach the others");
    if (params_.forceModel == ForceModel::Work)
        throw std::invalid_argument("forceModel: 'work' reads the halo spheres' strain derivatives, which a core holding part of a cell lacks");
    partition_->owned = order_.toInner(owned);
    partition_->exchange = std::move(exchange);
    partition_->innerOf = order_.innerOf();
    takeCellRadii(owned);
    membership_.invalidate();
    haveNetwork_ = false;
}

void FluidCore::takeCellRadii(const std::vector<unsigned char>& owned) {
    // Sums in the caller's order over the owned balls, then over the cores.
    const std::vector<double> radius = order_.toCaller(radius_);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> extremes{-inf, 0.0};  // -smallest, largest
    for (size_t j = 0; j < radius.size(); ++j)
        if (owned[j]) extremes = {std::max(extremes[0], -radius[j]), std::max(extremes[1], radius[j])};
    partition_->max(extremes);
    std::vector<double> weight;
    fitWeights(radius, extremes[1], weight);
    std::vector<double> sums{0.0, 0.0, 0.0, 0.0};  // count, sum r, sum r^3, sum of the fit's weights
    for (size_t j = 0; j < radius.size(); ++j)
        if (owned[j]) sums = {sums[0] + 1, sums[1] + radius[j], sums[2] + radius[j] * radius[j] * radius[j], sums[3] + weight[j]};
    partition_->sum(sums);
    cellRadii_ = RadiusStats{sums[0], sums[1], -extremes[0], extremes[1]};
    meanRadius_ = cellRadii_.mean();
    ballVolumeSum_ = sums[2];
    layoutSphereRadii(radius);
    fit_.wallWeight = sums[0] > 0 ? sums[3] / sums[0] : 1.0;
    fit_.weight = fit_.wallWeight == 1.0 ? std::vector<double>() : order_.toInner(weight);
}

void FluidCore::setWalls(const std::vector<Wall>& walls) {
    walls_ = walls;
    refWallPos_.resize(walls.size());
    for (size_t w = 0; w < walls.size(); ++w) refWallPos_[w] = walls[w].position;
    wallForce_.assign(walls.size(), Vec3::Zero());
    wettedArea_.assign(walls.size(), 0.0);
    volumeConstraint_ = CellVolumeConstraint();
    membership_.invalidate();
    haveNetwork_ = false;
}

void FluidCore::setPressures(const std::vector<double>& p) {
    requireSize(p.size(), radius_.size(), "pressures");
    for (size_t i = 0; i < p.size(); ++i)
        if (!std::isfinite(p[i])) throw std::invalid_argument("pressures: entry " + std::to_string(i) + " is not finite");
    pressure_ = order_.toInner(p);
}

void FluidCore::setDisorderRatio(double ratio) {
    if (!std::isfinite(ratio) || ratio <= 0 || ratio > 1)
        throw std::invalid_argument("disorderRatio: must be in (0, 1], got " + std::to_string(ratio));
    homogenization_.ratio = ratio;
    homogenized_ = true;
}

void FluidCore::setCellVolume(double volume) {
    if (!std::isnan(volume) && !(std::isfinite(volume) && volume > 0))
        throw std::invalid_argument("cellVolume: must be > 0 (or NaN: none recorded), got " + std::to_string(volume));
    volumeConstraint_.volume = volume;
}

void FluidCore::setVapour(const std::vector<double>& v) {
    requireSize(v.size(), radius_.size(), "vapour");
    for (double x : v)
        if (!(std::isfinite(x) && x >= 0)) throw std::invalid_argument("vapour: must be finite and >= 0, got " + std::to_string(x));
    cavitation_.vapour = order_.toInner(v);
}

void FluidCore::setVolumetricStrains(const std::vector<double>& e) {
    requireSize(e.size(), radius_.size(), "volumetricStrains");
    cumulativeStrain_ = order_.toInner(e);
}

void FluidCore::setReference(const std::vector<Vec3>& pos, const std::vector<Vec3>& wallPos) {
    requireSize(pos.size(), radius_.size(), "positions");
    requireSize(wallPos.size(), walls_.size(), "wallPositions");
    requireFinite(pos, "positions");
    requireFinite(wallPos, "wallPositions");
    refPos_ = order_.toInner(pos);
    refWallPos_ = wallPos;
    for (size_t w = 0; w < walls_.size(); ++w) walls_[w].position = wallPos[w];
    membership_.invalidate();
}

void FluidCore::step(const std::vector<Vec3>& callerPos, const std::vector<Vec3>& wallPos, double dt) {
    requireSize(callerPos.size(), radius_.size(), "positions");
    requireSize(wallPos.size(), walls_.size(), "wallPositions");
    requireFinite(callerPos, "positions");
    requireFinite(wallPos, "wallPositions");
    if (!std::isfinite(dt) || dt < 0) throw std::invalid_argument("dt: must be finite and >= 0, got " + std::to_string(dt));
    order_.toInner(callerPos, pos_);
    const std::vector<Vec3>& pos = pos_;
    const Index n = Index(pos.size());
    disp_.resize(n);
    refX_.resize(n);
    for (Index i = 0; i < n; ++i) {
        disp_[i] = pos[i] - refPos_[i];
        refX_[i] = pos[i] - disp_[i];  // the reference position as every stage computes it (pos - disp)
    }
    wallDisp_.resize(walls_.size());
    for (size_t w = 0; w < walls_.size(); ++w) {
        wallDisp_[w] = wallPos[w] - refWallPos_[w];
        walls_[w].position = wallPos[w];
    }

    auto clock = std::chrono::steady_clock::now();
    const CandidateChange candidates =
        membership_.update(pos, disp_, radius_, sphereRadius_, walls_, wallDisp_, params_.skin * meanRadius_,
                           std::max(params_.skin, kWidestSkin) * meanRadius_);
    diag_.membershipRebuilds += candidates.rebuilt;
    diag_.membershipLocalRebuilds += candidates.refound > 0;
    diag_.refoundBalls += candidates.refound;
    diag_.skin = meanRadius_ > 0 ? membership_.skin() / meanRadius_ : params_.skin;
    const SphereLinks& L = membership_.links();
    diag_.timeMembership = secondsSince(clock);
    fit_.wantCurrent = forceModel_->needsStrainDerivative();
    fit_.drainedWall = drainedGapWalls();
    fitStrainIncrementsFromReference(L, refX_, disp_, wallDisp_, fit_);
    if (partitioned()) {
        // A sparse sphere borrows its neighbours' strain: the halo's is their owners'.
        partition_->refresh(fit_.volumetricIncrement);
        partition_->refresh(fit_.sparse);
        borrowSparseIncrements(L, fit_);
    }
    diag_.timeStrainFit = secondsSince(clock);
    computeSolidFractions(L, radius_, sphereRadius_, solidFraction_);
    law_->moduli(params_.fluidModulus, solidFraction_, modulus_);
    applyUndrainedTerm(modulus_, fit_.volumetricIncrement, pressure_);
    diag_.timePressure = secondsSince(clock);

    diag_.substeps = 0;
    haveNetwork_ = params_.darcy && params_.permeability > 0;
    if (haveNetwork_) {
        if (params_.networkCorrection && !homogenized_) {
            if (partitioned())
                throw std::invalid_argument("disorderRatio: a core holding part of a cell cannot measure it: set the whole cell's, "
                                            "or turn networkCorrection off");
            // Disorder changes slowly with the packing: measured once per ball set (see recalibrate()).
            std::vector<double> w;
            linkWeights(L, radius_, w);
            homogenization_ = homogenizeNetwork(L, w, pos, radius_, walls_);
            homogenized_ = true;
        }
        buildDarcyNetwork(L, pos, radius_, sphereRadius_, walls_, modulus_, params_, 1.0 / homogenization_.ratio, network_);
        exchangeByScheme(dt);
    } else {
        diag_.darcyIterations = 0;
        diag_.darcyStep = 0;
    }
    const bool constrained = params_.cellVolumeConstraint && params_.forceModel == ForceModel::Consistent;
    diag_.cavitatedSpheres = 0;
    if (params_.cavitates()) {
        // The cell's volume change goes to the fluid before the floor splits it into liquid and vapour, and the
        // forces then see the pressures the fluid holds (without a floor the shift comes after them: it moves
        // no ball force, only the walls').
        if (constrained)
            volumeConstraint_.applyToPressures(params_, walls_, pos, L.byCaller, radius_, ballVolumeSum_, fit_.volumetricIncrement,
                                               solidFraction_, pressure_, *partition_);
        diag_.cavitatedSpheres = cavitation_.apply(params_.minimumPressure, pressure_);
    }
    diag_.timeDarcy = secondsSince(clock);

    partition_->refresh(pressure_);  // the owned balls' forces read the halo spheres' pressures
    wallInward_ = wallInwardNormals(L, pos, walls_);
    if (forceModel_->needsWettedAreas()) computeWettedAreas(walls_, wallInward_, pos, radius_, wettedArea_, *partition_);
    const PoreForceInput in{L, pos, disp_, refX_, radius_, walls_, wallInward_, pressure_, fit_, solidFraction_, sphereRadius_, wallDisp_};
    forceModel_->compute(in, wettedArea_, ballForce_, wallForce_);
    if (constrained && !params_.cavitates())
        volumeConstraint_.apply(params_, walls_, pos, L.byCaller, radius_, ballVolumeSum_, fit_.volumetricIncrement, solidFraction_,
                                pressure_, wallForce_, *partition_);
    diag_.timeForces = secondsSince(clock);

    for (Index i = 0; i < n; ++i) cumulativeStrain_[i] += fit_.volumetricIncrement[i];
    refPos_ = pos;
    refWallPos_ = wallPos;

    ++diag_.updates;
    diag_.totalMembership += diag_.timeMembership;
    diag_.totalStrainFit += diag_.timeStrainFit;
    diag_.totalPressure += diag_.timePressure;
    diag_.totalDarcy += diag_.timeDarcy;
    diag_.totalForces += diag_.timeForces;
    diag_.degenerateSpheres = fit_.degenerateCount;
    diag_.sparseSpheres = fit_.sparseCount;
    diag_.stableStep = haveNetwork_ ? network_.stableStep : 0;
    diag_.networkCorrection = haveNetwork_ ? network_.correction : 1;
    diag_.meanFieldCorrection = haveNetwork_ ? network_.meanFieldCorrection : 1;
    diag_.disorderRatio = homogenization_.ratio;
    diag_.lastDt = dt;
    diag_.meanLinks = n ? double(L.linkCount) / double(n) : 0;
    diag_.meanMembers = n ? 1.0 + double(L.memberCount) / double(n) : 0;
    diag_.meanWallMembers = n ? double(L.wall.size()) / double(n) : 0;
    checkFinite();
}

RelativeMotion FluidCore::relativeMotion() const {
    if (diag_.updates == 0 || disp_.size() != radius_.size() || fit_.gradient.size() != radius_.size())
        throw std::logic_error("relativeMotion: no update of this ball set yet: call step() first");
    RelativeMotion inner;
    msflow::relativeMotion(membership_.links(), refX_, disp_, fit_, inner);
    return RelativeMotion{order_.toCaller(inner.displacement), order_.toCaller(inner.reach)};
}

void FluidCore::exchange(double dt) {
    if (!std::isfinite(dt) || dt < 0) throw std::invalid_argument("dt: must be finite and >= 0, got " + std::to_string(dt));
    if (!haveNetwork_) throw std::runtime_error("exchange: no Darcy network: call step() first, with darcy on and permeability > 0");
    exchangeByScheme(dt);
    if (params_.cavitates()) diag_.cavitatedSpheres = cavitation_.apply(params_.minimumPressure, pressure_);
    checkFinite();
}

void FluidCore::exchangeByScheme(double dt) {
    const SphereLinks& L = membership_.links();
    if (params_.darcyScheme == DarcyScheme::Implicit) {
        diag_.darcyIterations = exchangeFluidImplicit(network_, L, dt, pressure_, implicitScratch_);
        diag_.substeps = diag_.darcyIterations ? 1 : 0;
    } else {
        diag_.darcyIterations = 0;
        diag_.substeps = exchangeFluid(network_, L, dt, params_.substepping, pressure_, scratch_);
    }
    diag_.darcyStep = diag_.substeps ? dt / double(diag_.substeps) : 0;
}

double FluidCore::criticalStep() const {
    if (!haveNetwork_) throw std::runtime_error("criticalStep: no Darcy network: call step() first, with darcy on and permeability > 0");
    return criticalDarcyStep(network_, membership_.links());
}

CellGeometry FluidCore::cellGeometry(const std::vector<Vec3>& wallPos, const Vec3& x0) const {
    requireSize(wallPos.size(), walls_.size(), "wallPositions");
    requireFinite(wallPos, "wallPositions");
    std::vector<Wall> moved = walls_;
    for (size_t w = 0; w < moved.size(); ++w) moved[w].position = wallPos[w];
    return closedCellGeometry(moved, x0);
}

double FluidCore::fluidContent() const {
    if (!haveNetwork_) throw std::runtime_error("fluidContent: no Darcy network: call step() first, with darcy on and permeability > 0");
    return msflow::fluidContent(network_, membership_.links(), pressure_);
}

void FluidCore::checkFinite() const {
    // A halo sphere's rows are not its own (Partition.hpp): its owner checks them.
    const auto finite = [&](Index i) { return !partition_->owns(i) || (std::isfinite(pressure_[i]) && ballForce_[i].allFinite()); };
    const Index n = Index(pressure_.size());
    Index bad = 0;
    while (bad < n && finite(bad)) ++bad;
    if (bad < n) {
        for (Index j = 0; j < n; ++j)  // the caller's first, whatever the layout
            if (!finite(order_.innerOf()[j])) {
                bad = order_.innerOf()[j];
                break;
            }
        const Index i = bad;
        std::ostringstream s;
        s << "msflow: non-finite pore " << (std::isfinite(pressure_[i]) ? "force" : "pressure") << " in measurement sphere "
          << order_.callerOf()[i] << " after update " << diag_.updates << ". Likely cause: ";
        if (haveNetwork_ && params_.darcyScheme == DarcyScheme::Explicit && diag_.darcyStep > network_.stableStep)
            s << "the Darcy step (" << diag_.darcyStep << " s) exceeds its stability bound (" << network_.stableStep
              << " s): turn sub-stepping on or shorten the fluid step";
        else if (!fit_.degenerate.empty() && fit_.degenerate[i])
            s << "a degenerate member set (fewer than four non-coplanar balls and walls in the sphere)";
        else
            s << "a diverging or non-finite DEM state (check the DEM time step and the ball positions)";
        throw NumericalFailure(s.str());
    }
    for (size_t w = 0; w < wallForce_.size(); ++w)
        if (!wallForce_[w].allFinite())
            throw NumericalFailure("msflow: non-finite pore force on wall " + std::to_string(w) + " after update " + std::to_string(diag_.updates));
}

}  // namespace msflow
