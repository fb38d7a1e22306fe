#include "BackgroundStep.hpp"

#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace msflow {

BackgroundStep::~BackgroundStep() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_one();
    if (thread_.joinable()) thread_.join();
}

void BackgroundStep::start(std::vector<Vec3> pos, std::vector<Vec3> wallPos, double dt, int threads) {
    if (threads < 1) throw std::invalid_argument("threads: must be >= 1, got " + std::to_string(threads));
    {
        std::lock_guard<std::mutex> lock(mutex_);
        // An uncollected error would be lost by the next update.
        if (job_ || error_) throw std::runtime_error("startStep: the previous update is running or its error not collected: finish it first");
        pos_ = std::move(pos);
        wallPos_ = std::move(wallPos);
        dt_ = dt;
        threads_ = threads;
        job_ = true;
    }
    // One worker for the core's lifetime: starting a thread per update would cost about as much as a
    // small update.
    if (!thread_.joinable()) thread_ = std::thread(&BackgroundStep::work, this);
    wake_.notify_one();
}

void BackgroundStep::finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return !job_; });
    if (error_) {
        std::exception_ptr e = error_;
        error_ = nullptr;
        std::rethrow_exception(e);
    }
}

bool BackgroundStep::running() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return job_;
}

bool BackgroundStep::pending() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return job_ || error_;
}

void BackgroundStep::work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        wake_.wait(lock, [this] { return job_ || stop_; });
        if (stop_) return;
        lock.unlock();
        std::exception_ptr error;
        try {
#ifdef _OPENMP
            omp_set_num_threads(threads_);  // this thread's own OpenMP setting
#endif
            core_.step(pos_, wallPos_, dt_);
        } catch (...) {
            error = std::current_exception();
        }
        lock.lock();
        error_ = error;
        job_ = false;
        done_.notify_all();
    }
}

}  // namespace msflow
