// The update on the worker thread: the results of FluidCore::step, bit for bit, on 1 and 2 OpenMP threads;
// its exception comes back at finish(), once, even when the update ended long before; a second start while
// one runs, or before a failed one is collected, is refused.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "BackgroundStep.hpp"
#include "Scenes.hpp"

using namespace msflow;
using namespace msflow::test;

namespace {

std::vector<std::vector<Vec3>> jiggles(const std::vector<Vec3>& pos, int count, std::uint64_t seed) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> d(0.0, 2e-6);
    std::vector<std::vector<Vec3>> out;
    for (int k = 1; k <= count; ++k) {
        std::vector<Vec3> p = pos;
        for (auto& x : p) x += double(k) * Vec3(d(gen), d(gen), d(gen));
        out.push_back(p);
    }
    return out;
}

}  // namespace

TEST(BackgroundStep, GivesTheResultsOfStepBitForBit) {
    const BoxScene s = boxScene(400, 0.005, 0.55, Vec3(1, 2, 1), 3);
    const auto moves = jiggles(s.packing.positions, 4, 5);
    for (int threads : {1, 2}) {
        FluidCore inTurn(paperParameters()), behind(paperParameters());
        for (FluidCore* c : {&inTurn, &behind}) {
            c->setBalls(s.packing.positions, s.packing.radii);
            c->setWalls(s.walls);
        }
        BackgroundStep worker(behind);
        for (const auto& m : moves) {
            inTurn.step(m, wallPositions(s.walls), 1e-5);
            worker.start(m, wallPositions(s.walls), 1e-5, threads);
            worker.finish();
            EXPECT_FALSE(worker.running());
        }
        EXPECT_EQ(inTurn.pressures(), behind.pressures());
        EXPECT_EQ(inTurn.volumetricStrains(), behind.volumetricStrains());
        for (size_t i = 0; i < inTurn.ballForces().size(); ++i) EXPECT_EQ(inTurn.ballForces()[i], behind.ballForces()[i]);
        for (size_t w = 0; w < inTurn.wallForces().size(); ++w) EXPECT_EQ(inTurn.wallForces()[w], behind.wallForces()[w]);
    }
}

// A small box, and its positions with a NaN that the core's step rejects.
class BackgroundStepError : public ::testing::Test {
protected:
    void SetUp() override {
        core.setBalls(s.packing.positions, s.packing.radii);
        core.setWalls(s.walls);
        bad = s.packing.positions;
        bad[3][0] = std::nan("");
    }
    const BoxScene s = boxScene(200, 0.005, 0.55, Vec3(1, 1, 1), 4);
    FluidCore core{paperParameters()};
    BackgroundStep worker{core};
    std::vector<Vec3> bad;
};

TEST_F(BackgroundStepError, RethrowsTheUpdatesErrorOnceAndRefusesASecondStart) {
    worker.start(bad, wallPositions(s.walls), 1e-5, 1);
    // Owed either way: the failing update still runs, or its error waits for finish(). (Whether a good update
    // has ended before a second start depends on timing, so that refusal is not tested here.)
    EXPECT_THROW(worker.start(s.packing.positions, wallPositions(s.walls), 1e-5, 1), std::runtime_error);
    EXPECT_TRUE(worker.pending());
    EXPECT_THROW(worker.finish(), std::invalid_argument);
    EXPECT_FALSE(worker.pending());
    EXPECT_NO_THROW(worker.finish());
    EXPECT_EQ(core.diagnostics().updates, 0);
    worker.start(s.packing.positions, wallPositions(s.walls), 1e-5, 1);
    EXPECT_NO_THROW(worker.finish());
    EXPECT_EQ(core.diagnostics().updates, 1);  // the refused start ran nothing
}

TEST_F(BackgroundStepError, KeepsTheErrorOfAnUpdateThatEndedBeforeItWasCollected) {
    worker.start(bad, wallPositions(s.walls), 1e-5, 1);
    while (worker.running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_TRUE(worker.pending());
    EXPECT_THROW(worker.start(s.packing.positions, wallPositions(s.walls), 1e-5, 1), std::runtime_error);
    EXPECT_THROW(worker.finish(), std::invalid_argument);
    EXPECT_FALSE(worker.pending());
    EXPECT_NO_THROW(worker.start(s.packing.positions, wallPositions(s.walls), 1e-5, 1));
    EXPECT_NO_THROW(worker.finish());
}
