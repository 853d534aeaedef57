// SPDX-License-Identifier: MIT
#include "sim/parallel.hpp"

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

namespace sim {

int workerCount(int jobs, std::size_t count) {
    std::size_t n = jobs > 0 ? static_cast<std::size_t>(jobs) : std::thread::hardware_concurrency();
    n = n < count ? n : count;
    return n < 1 ? 1 : static_cast<int>(n);
}

bool runIndexed(std::size_t count, int jobs, const std::function<bool(std::size_t, std::string&)>& job,
                std::string& error) {
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex failureMutex;
    std::size_t failedIndex = count;
    auto worker = [&]() {
        for (;;) {
            const std::size_t i = next.fetch_add(1);
            if (i >= count || failed.load()) {
                return;
            }
            std::string jobError;
            if (!job(i, jobError)) {
                const std::lock_guard<std::mutex> lock(failureMutex);
                if (i < failedIndex) {
                    failedIndex = i;
                    error = jobError;
                }
                failed = true;
                return;
            }
        }
    };
    const int threads = workerCount(jobs, count);
    std::vector<std::thread> pool;
    for (int k = 1; k < threads; ++k) {
        pool.emplace_back(worker);
    }
    worker();
    for (auto& th : pool) {
        th.join();
    }
    return !failed.load();
}

void runIndexed(std::size_t count, int jobs, const std::function<void(std::size_t)>& job) {
    std::string unused;
    (void)runIndexed(
        count, jobs,
        [&](std::size_t i, std::string&) {
            job(i);
            return true;
        },
        unused);
}

}  // namespace sim
