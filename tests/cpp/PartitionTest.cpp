// A cell split over cores that each hold their part and a halo (Partition.hpp), against one core holding the
// whole cell. The cores run in threads of this process and meet through a shared board: the same collective
// steps an MPI decomposition makes, with no MPI.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <random>
#include <thread>

#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {

// Where the cores meet: a barrier, one value per ball of the cell (by its index in the whole cell), one slot
// per core.
class Board {
public:
    Board(int cores, size_t balls) : global(balls, 0.0), slots(size_t(cores)), cores_(cores) {}
    void wait() {
        std::unique_lock<std::mutex> lock(mutex_);
        const long generation = generation_;
        if (++arrived_ == cores_) {
            arrived_ = 0;
            ++generation_;
            changed_.notify_all();
            return;
        }
        // A core that failed never arrives: the others give up rather than hang the test run.
        if (!changed_.wait_for(lock, std::chrono::seconds(60), [&] { return generation_ != generation; }))
            throw std::runtime_error("board: a core did not reach the collective step");
    }
    std::vector<double> global;
    std::vector<std::vector<double>> slots;

private:
    int cores_;
    int arrived_ = 0;
    long generation_ = 0;
    std::mutex mutex_;
    std::condition_variable changed_;
};

class ThreadExchange : public Exchange {
public:
    ThreadExchange(Board& board, int rank, std::vector<Index> cellIndex, std::vector<unsigned char> owned)
        : board_(board), rank_(rank), cellIndex_(std::move(cellIndex)), owned_(std::move(owned)) {}
    void refresh(std::vector<double>& v) override {
        for (size_t i = 0; i < v.size(); ++i)
            if (owned_[i]) board_.global[size_t(cellIndex_[i])] = v[i];
        board_.wait();
        for (size_t i = 0; i < v.size(); ++i)
            if (!owned_[i]) v[i] = board_.global[size_t(cellIndex_[i])];
        board_.wait();
        ++refreshes;
    }
    void sum(std::vector<double>& v) override {
        reduce(v, [](double a, double b) { return a + b; });
    }
    void max(std::vector<double>& v) override {
        reduce(v, [](double a, double b) { return std::max(a, b); });
    }
    long refreshes = 0;

private:
    void reduce(std::vector<double>& v, const std::function<double(double, double)>& op) {
        board_.slots[size_t(rank_)] = v;
        board_.wait();
        std::vector<double> out = board_.slots[0];  // in rank order: every core adds alike
        for (size_t r = 1; r < board_.slots.size(); ++r)
            for (size_t k = 0; k < out.size(); ++k) out[k] = op(out[k], board_.slots[r][k]);
        board_.wait();
        v = out;
    }
    Board& board_;
    int rank_;
    std::vector<Index> cellIndex_;
    std::vector<unsigned char> owned_;
};

struct Case {
    const char* name;
    double spread;  // relative spread of the radii
    int cores;
    ForceModel force;
    PressureLawKind law;
    bool images;
    bool cavitation;
    double haloRadii;  // the halo's width in (rho_max + r_max); below 1 it is too thin
    bool implicit = false;  // the implicit Darcy scheme (ImplicitDarcy.hpp)
};

// One run of the whole cell, kept per update for the parts to be compared with.
struct Trajectory {
    std::vector<std::vector<Vec3>> pos, wallPos;
    std::vector<std::vector<double>> pressure, strain;
    std::vector<std::vector<Vec3>> ballForce, wallForce;
    double disorderRatio = 1, criticalStep = 0, fluidContent = 0;
    long substeps = 0, sparse = 0, cavitated = 0;
    Index sparseNearMiddle = -1;  // the sphere nearest the middle that borrowed its neighbours' strain at the first update
};

Index middleSparse(const BoxScene& s, const std::vector<unsigned char>& sparse) {
    const double middle = 0.5 * (s.lo[0] + s.hi[0]);
    Index best = -1;
    for (size_t i = 0; i < sparse.size(); ++i)
        if (sparse[i] && (best < 0 || std::abs(s.packing.positions[i][0] - middle) < std::abs(s.packing.positions[size_t(best)][0] - middle)))
            best = Index(i);
    return best;
}

Parameters parametersOf(const Case& c) {
    Parameters p = paperParameters();
    p.forceModel = c.force;
    p.pressureLaw = c.law;
    p.wallImages = c.images;
    if (c.cavitation) p.minimumPressure = -30.0;
    if (c.implicit) p.darcyScheme = DarcyScheme::Implicit;
    return p;
}

constexpr int kUpdates = 8;
constexpr double kDt = 5e-5;  // several Darcy sub-steps per update

Trajectory wholeCell(const BoxScene& s, const Parameters& params) {
    Trajectory t;
    FluidCore core = coreOn(s, params);
    std::vector<Vec3> pos = s.packing.positions, wallPos = wallPositions(s.walls);
    std::mt19937_64 gen(9);
    std::normal_distribution<double> noise(0, 3e-4 * 0.005);
    const Vec3 centre = 0.5 * (s.lo + s.hi);
    for (int u = 0; u < kUpdates; ++u) {
        // The cell shrinks (the constraint and the walls see it) and the balls jostle (the fits and Darcy do).
        for (auto& x : pos) {
            x = centre + (1 - 3e-5) * (x - centre);
            for (int k = 0; k < 3; ++k) x[k] += noise(gen);
        }
        for (auto& x : wallPos) x = centre + (1 - 3e-5) * (x - centre);
        core.step(pos, wallPos, kDt);
        t.pos.push_back(pos);
        t.wallPos.push_back(wallPos);
        t.pressure.push_back(core.pressures());
        t.strain.push_back(core.volumetricStrains());
        t.ballForce.push_back(core.ballForces());
        t.wallForce.push_back(core.wallForces());
        t.substeps = core.diagnostics().substeps;
        t.sparse = std::max(t.sparse, core.diagnostics().sparseSpheres);
        t.cavitated = std::max(t.cavitated, core.diagnostics().cavitatedSpheres);
        if (u == 0) t.sparseNearMiddle = middleSparse(s, core.sparse());
    }
    t.disorderRatio = core.disorderRatio();
    t.criticalStep = core.criticalStep();
    t.fluidContent = core.fluidContent();
    return t;
}

// The balls of part c (slabs along x of the initial positions, between cuts) and its halo: every other ball
// within width of an owned one (the balls move by far less than the 2 % margin the cases give it).
void partOf(const BoxScene& s, int c, const std::vector<double>& cuts, double width, std::vector<Index>& cellIndex,
            std::vector<unsigned char>& owned) {
    const std::vector<Vec3>& x = s.packing.positions;
    const int cores = int(cuts.size()) + 1;
    const double lo = c == 0 ? s.lo[0] : cuts[size_t(c - 1)], hi = c == cores - 1 ? s.hi[0] : cuts[size_t(c)];
    auto mine = [&](size_t i) { return x[i][0] >= lo && (x[i][0] < hi || c == cores - 1); };
    for (size_t i = 0; i < x.size(); ++i) {
        bool keep = mine(i);
        for (size_t j = 0; j < x.size() && !keep; ++j) keep = mine(j) && (x[i] - x[j]).norm() < width;
        if (!keep) continue;
        cellIndex.push_back(Index(i));
        owned.push_back(mine(i));
    }
}

struct PartResult {
    std::vector<Index> cellIndex;
    std::vector<unsigned char> owned;
    std::vector<std::vector<double>> pressure, strain;
    std::vector<std::vector<Vec3>> ballForce, wallForce;
    double criticalStep = 0, fluidContent = 0;
    long refreshes = 0;
    std::string error;
};

// Equal slabs; with two cores, cut just before a sparse sphere if there is one, so that it borrows the strain of
// halo spheres whose own members reach beyond the halo.
std::vector<double> cutsOf(const BoxScene& s, const Trajectory& whole, int cores) {
    std::vector<double> cuts;
    for (int c = 1; c < cores; ++c) cuts.push_back(s.lo[0] + (s.hi[0] - s.lo[0]) * c / cores);
    if (cores == 2 && whole.sparseNearMiddle >= 0) cuts[0] = s.packing.positions[size_t(whole.sparseNearMiddle)][0] - 1e-4;
    return cuts;
}

std::vector<PartResult> runParts(const BoxScene& s, const Parameters& params, const Trajectory& whole, int cores, double width) {
    std::vector<PartResult> parts{size_t(cores)};
    const std::vector<double> cuts = cutsOf(s, whole, cores);
    for (int c = 0; c < cores; ++c) partOf(s, c, cuts, width, parts[size_t(c)].cellIndex, parts[size_t(c)].owned);
    Board board(cores, s.packing.positions.size());
    std::vector<std::thread> threads;
    for (int c = 0; c < cores; ++c)
        threads.emplace_back([&, c] {
            PartResult& part = parts[size_t(c)];
            try {
                auto local = [&](const std::vector<Vec3>& cell) {
                    std::vector<Vec3> out;
                    for (Index i : part.cellIndex) out.push_back(cell[size_t(i)]);
                    return out;
                };
                std::vector<double> radius;
                for (Index i : part.cellIndex) radius.push_back(s.packing.radii[size_t(i)]);
                auto exchange = std::make_shared<ThreadExchange>(board, c, part.cellIndex, part.owned);
                FluidCore core(params);
                core.setBalls(local(s.packing.positions), radius);
                core.setWalls(s.walls);
                core.setPartition(part.owned, exchange);
                core.setDisorderRatio(whole.disorderRatio);  // measured on the whole cell at its first update
                for (int u = 0; u < kUpdates; ++u) {
                    core.step(local(whole.pos[size_t(u)]), whole.wallPos[size_t(u)], kDt);
                    part.pressure.push_back(core.pressures());
                    part.strain.push_back(core.volumetricStrains());
                    part.ballForce.push_back(core.ballForces());
                    part.wallForce.push_back(core.wallForces());
                }
                part.criticalStep = core.criticalStep();
                part.fluidContent = core.fluidContent();
                part.refreshes = exchange->refreshes;
            } catch (const std::exception& e) {
                part.error = e.what();
            }
        });
    for (auto& t : threads) t.join();
    return parts;
}

struct Differences {
    double pressure = 0, strain = 0, ballForce = 0, wallForce = 0;
};

// The largest difference of the owned balls' (and every core's walls') results from the whole cell's, relative
// to the whole cell's largest value of each quantity.
Differences compare(const Trajectory& whole, const std::vector<PartResult>& parts) {
    Differences d;
    for (int u = 0; u < kUpdates; ++u) {
        double pScale = 0, eScale = 0, fScale = 0, wScale = 0;
        for (double p : whole.pressure[size_t(u)]) pScale = std::max(pScale, std::abs(p));
        for (double e : whole.strain[size_t(u)]) eScale = std::max(eScale, std::abs(e));
        for (const Vec3& f : whole.ballForce[size_t(u)]) fScale = std::max(fScale, f.norm());
        for (const Vec3& f : whole.wallForce[size_t(u)]) wScale = std::max(wScale, f.norm());
        for (const PartResult& part : parts)
            for (size_t i = 0; i < part.cellIndex.size(); ++i) {
                if (!part.owned[i]) continue;
                const size_t j = size_t(part.cellIndex[i]);
                d.pressure = std::max(d.pressure, std::abs(part.pressure[size_t(u)][i] - whole.pressure[size_t(u)][j]) / pScale);
                d.strain = std::max(d.strain, std::abs(part.strain[size_t(u)][i] - whole.strain[size_t(u)][j]) / eScale);
                d.ballForce = std::max(d.ballForce, (part.ballForce[size_t(u)][i] - whole.ballForce[size_t(u)][j]).norm() / fScale);
            }
        for (const PartResult& part : parts)
            for (size_t w = 0; w < whole.wallForce[size_t(u)].size(); ++w)
                d.wallForce = std::max(d.wallForce, (part.wallForce[size_t(u)][w] - whole.wallForce[size_t(u)][w]).norm() / wScale);
    }
    return d;
}

BoxScene sceneOf(const Case& c) {
    BoxScene s = boxScene(900, 0.005, 0.58, Vec3(1.5, 1, 1), 17, c.spread);
    s.walls[5].drained = true;  // the top: images or the drained layer, held pressure
    s.walls[5].drainedPressure = 200;
    return s;
}

double haloWidth(const BoxScene& s, const Parameters& p, double fraction) {
    std::vector<double> rho;
    measurementRadii(s.packing.radii, p.sphereFactor, p.sphereRadius, rho);
    double rhoMax = 0, rMax = 0;
    for (size_t i = 0; i < rho.size(); ++i) rhoMax = std::max(rhoMax, rho[i]), rMax = std::max(rMax, s.packing.radii[i]);
    return fraction * (rhoMax + rMax);
}

class PartitionedCell : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(PartitionedCell, OwnedBallsGetTheWholeCellsUpdate) {
    const Case& c = GetParam();
    const BoxScene s = sceneOf(c);
    const Parameters params = parametersOf(c);
    const Trajectory whole = wholeCell(s, params);
    const std::vector<PartResult> parts = runParts(s, params, whole, c.cores, haloWidth(s, params, c.haloRadii));
    size_t halo = 0;
    for (const PartResult& part : parts) {
        size_t own = 0;
        for (unsigned char o : part.owned) own += o;
        halo += part.owned.size() - own;
        EXPECT_EQ(part.error, "") << "a core of " << own << " balls and a halo of " << part.owned.size() - own;
    }
    if (HasFailure()) return;
    const Differences d = compare(whole, parts);
    std::printf("%s: %d cores, halo %zu balls of %zu, %ld sub-steps, %ld sparse and %ld cavitated spheres, %ld refreshes per core: "
                "largest relative difference over %d updates: pressure %.1e, strain %.1e, ball force %.1e, wall force %.1e; critical "
                "step %.2e (whole %.2e), fluid content %.3e (whole %.3e)\n",
                c.name, c.cores, halo, s.packing.radii.size(), whole.substeps, whole.sparse, whole.cavitated, parts[0].refreshes, kUpdates, d.pressure,
                d.strain, d.ballForce, d.wallForce, parts[0].criticalStep, whole.criticalStep, parts[0].fluidContent, whole.fluidContent);
    EXPECT_GT(whole.substeps, c.implicit ? 0 : 1);
    // Sums over the cell add in another order: round-off, 1e-16 per term, grown by the Darcy sub-steps (or by the
    // implicit solve's iterations, which stop at a residual of 1e-12).
    EXPECT_LT(d.pressure, 1e-10);
    EXPECT_LT(d.strain, 1e-10);
    EXPECT_LT(d.ballForce, 1e-10);
    EXPECT_LT(d.wallForce, 1e-10);
    for (const PartResult& part : parts) {
        EXPECT_NEAR(part.fluidContent, whole.fluidContent, 1e-10 * std::abs(whole.fluidContent));
        // The power iteration starts from another vector on a split cell; its stopping test (1e-9 between
        // iterates) bounds the estimate's own error only loosely.
        EXPECT_NEAR(part.criticalStep, whole.criticalStep, 1e-4 * whole.criticalStep);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Cells, PartitionedCell,
    ::testing::Values(Case{"graded consistent images", 0.4, 3, ForceModel::Consistent, PressureLawKind::Paper, true, false, 1.02},
                      Case{"equal paper-force porosity", 0.0, 2, ForceModel::Paper, PressureLawKind::Porosity, false, false, 1.02},
                      Case{"graded cavitating", 0.3, 2, ForceModel::Consistent, PressureLawKind::Porosity, false, true, 1.02},
                      Case{"graded implicit Darcy", 0.4, 3, ForceModel::Consistent, PressureLawKind::Paper, true, false, 1.02, true}),
    [](const ::testing::TestParamInfo<Case>& info) {
        std::string name = info.param.name;
        for (char& ch : name)
            if (ch == ' ' || ch == '-') ch = '_';
        return name;
    });

// The halo's width is a requirement, not a margin: 0.9 of it and the owned spheres near the cut miss links.
TEST(PartitionedCell, AHaloTooThinGivesAnotherUpdate) {
    const Case c{"thin", 0.0, 2, ForceModel::Consistent, PressureLawKind::Paper, false, false, 0.9};
    const BoxScene s = sceneOf(c);
    const Parameters params = parametersOf(c);
    const Trajectory whole = wholeCell(s, params);
    const std::vector<PartResult> parts = runParts(s, params, whole, c.cores, haloWidth(s, params, c.haloRadii));
    for (const PartResult& part : parts) ASSERT_EQ(part.error, "");
    const Differences d = compare(whole, parts);
    std::printf("halo 0.9 as wide: pressure %.1e, ball force %.1e\n", d.pressure, d.ballForce);
    EXPECT_GT(d.pressure, 1e-3);
    EXPECT_GT(d.ballForce, 1e-3);
}

TEST(PartitionedCell, RefusesWhatItCannotDoOnPartOfACell) {
    const BoxScene s = boxScene(200, 0.005, 0.58, Vec3(1, 1, 1), 3);
    Board board(1, s.packing.radii.size());
    std::vector<Index> all;
    for (size_t i = 0; i < s.packing.radii.size(); ++i) all.push_back(Index(i));
    const std::vector<unsigned char> owned(all.size(), 1);
    auto exchange = std::make_shared<ThreadExchange>(board, 0, all, owned);
    FluidCore core(paperParameters());
    core.setBalls(s.packing.positions, s.packing.radii);
    core.setWalls(s.walls);
    EXPECT_THROW(core.setPartition(std::vector<unsigned char>(3, 1), exchange), std::invalid_argument);
    EXPECT_THROW(core.setPartition(owned, nullptr), std::invalid_argument);
    core.setPartition(owned, exchange);
    EXPECT_TRUE(core.partitioned());
    // The disorder ratio is a whole-cell measurement.
    EXPECT_THROW(core.step(s.packing.positions, wallPositions(s.walls), 1e-5), std::invalid_argument);
    Parameters work = paperParameters();
    work.forceModel = ForceModel::Work;
    EXPECT_THROW(core.setParameters(work), std::invalid_argument);
    core.setDisorderRatio(0.8);
    core.step(s.packing.positions, wallPositions(s.walls), 1e-5);
    EXPECT_THROW(core.fluidStiffnessProduct(std::vector<Vec3>(all.size(), Vec3::UnitX())), std::logic_error);
    EXPECT_THROW(core.wallFluidStiffness(), std::logic_error);
    core.setBalls(s.packing.positions, s.packing.radii);  // whole again
    EXPECT_FALSE(core.partitioned());
}
