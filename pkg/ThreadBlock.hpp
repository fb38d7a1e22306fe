// The calling thread's block of a loop inside an OpenMP parallel region: thread t of T takes items
// [n t / T, n (t + 1) / T). Joining per-thread results in thread order then gives the serial order, which is
// what keeps the core's results the same for any thread count.
#pragma once
#include "Types.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace msflow {

struct ThreadBlock {
    int thread, threads;
    Index lo, hi;
};

inline ThreadBlock threadBlock(Index n) {
#ifdef _OPENMP
    const int t = omp_get_thread_num(), count = omp_get_num_threads();
#else
    const int t = 0, count = 1;
#endif
    return {t, count, n * t / count, n * (t + 1) / count};
}

}  // namespace msflow
