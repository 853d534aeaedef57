// SPDX-License-Identifier: MIT
#pragma once
// Counts heap allocations made while a Scope is alive. The global operator new/delete (every
// form) are replaced in alloc_counter.cpp; C malloc/calloc/realloc are interposed too, except
// under AddressSanitizer, which owns malloc (there mallocCountingActive() is false).
#include <cstddef>

namespace alloc_count {

struct Counts {
    std::size_t news = 0;     ///< operator new / new[] calls, any form
    std::size_t mallocs = 0;  ///< malloc / calloc / realloc calls
    [[nodiscard]] std::size_t total() const { return news + mallocs; }
};

/// Arms the counter for its lifetime (not nestable). Read counts() before or after it closes.
class Scope {
public:
    Scope();
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    [[nodiscard]] Counts counts() const;
};

/// Counts only the calling thread's allocations from armThisThread() to disarmThisThread(), for
/// code whose other threads allocate on their own (a middleware's receive threads). One thread
/// at a time; independent of Scope.
void armThisThread();
[[nodiscard]] Counts disarmThisThread();

/// True when C malloc is being counted (false under ASan, which cannot be interposed).
[[nodiscard]] bool mallocCountingActive();

}  // namespace alloc_count
