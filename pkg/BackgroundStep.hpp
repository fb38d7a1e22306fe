// One fluid update on a thread of its own, so that the caller can go on with work that does not move the
// bodies (in YADE: the collider and the contact forces of the same DEM step) and collect the update later.
// The results are those of FluidCore::step with the same input, bit for bit.
#pragma once
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "FluidCore.hpp"

namespace msflow {

class BackgroundStep {
public:
    explicit BackgroundStep(FluidCore& core) : core_(core) {}
    ~BackgroundStep();
    BackgroundStep(const BackgroundStep&) = delete;
    BackgroundStep& operator=(const BackgroundStep&) = delete;

    // Starts core.step(pos, wallPos, dt) on `threads` OpenMP threads of the worker; the core must not be
    // touched until finish(). Throws if the previous update has not been collected by finish().
    void start(std::vector<Vec3> pos, std::vector<Vec3> wallPos, double dt, int threads);
    // Waits for the running update (if any) and rethrows what it threw.
    void finish();
    bool running() const;
    // Running, or ended with an error that finish() has not rethrown yet: finish() is still owed.
    bool pending() const;

private:
    void work();
    FluidCore& core_;
    std::thread thread_;
    mutable std::mutex mutex_;
    std::condition_variable wake_, done_;
    bool job_ = false, stop_ = false;
    std::vector<Vec3> pos_, wallPos_;
    double dt_ = 0;
    int threads_ = 1;
    std::exception_ptr error_;
};

}  // namespace msflow
