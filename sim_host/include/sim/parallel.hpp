// SPDX-License-Identifier: MIT
#pragma once
// Independent indexed jobs on worker threads. Each job writes only the result slots of its own
// index, so the results, read in index order afterwards, do not depend on the thread count or
// on which thread ran which index.
#include <cstddef>
#include <functional>
#include <string>

namespace sim {

/// Threads used for `count` jobs: `jobs` (0: hardware concurrency), at least 1, at most count.
[[nodiscard]] int workerCount(int jobs, std::size_t count);

/// Runs job(i, error) for every i in [0, count) on workerCount(jobs, count) threads (the calling
/// thread is one of them). A job returns false, with a one-line error, to stop the hand-out of
/// further indices; runIndexed then returns false with the error of the lowest failed index.
[[nodiscard]] bool runIndexed(std::size_t count, int jobs,
                              const std::function<bool(std::size_t index, std::string& error)>& job,
                              std::string& error);

/// The same for jobs that cannot fail.
void runIndexed(std::size_t count, int jobs, const std::function<void(std::size_t index)>& job);

}  // namespace sim
