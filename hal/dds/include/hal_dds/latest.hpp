// SPDX-License-Identifier: MIT
#pragma once
// Hand-over of plain data between a middleware thread and the loop thread without ever making
// the loop thread wait: the writer takes a mutex for a copy; the reader only tries it, and when
// the writer holds it keeps the copy it already has (one tick older, its age still known).
#include <cstdint>
#include <mutex>
#include <type_traits>

namespace hal::dds {

template <class T>
class Latest {
    static_assert(std::is_trivially_copyable_v<T>, "plain data only: copies must not allocate");

public:
    /// Writer side (any thread but the loop's): the newest value replaces the last.
    void put(const T& value) {
        const std::lock_guard<std::mutex> lock(mutex_);
        value_ = value;
        ++version_;
    }

    /// Reader side (the loop thread): never blocks. Returns false while nothing was ever put.
    [[nodiscard]] bool tryTake(T& out) {
        std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
        if (lock.owns_lock()) {
            cached_ = value_;
            cachedVersion_ = version_;
        }
        out = cached_;
        return cachedVersion_ != 0;
    }

private:
    mutable std::mutex mutex_;
    T value_{};
    std::uint64_t version_ = 0;
    T cached_{};
    std::uint64_t cachedVersion_ = 0;
};

}  // namespace hal::dds
