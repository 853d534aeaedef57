// SPDX-License-Identifier: MIT
#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_armed{false};
std::atomic<std::size_t> g_news{0};
std::atomic<std::size_t> g_mallocs{0};
// Thread mode: only the armed thread counts (initial-exec TLS of the executable: no allocation).
thread_local bool t_armed = false;
std::atomic<std::size_t> g_threadNews{0};
std::atomic<std::size_t> g_threadMallocs{0};

void noteNew() {
    if (g_armed.load(std::memory_order_relaxed)) {
        g_news.fetch_add(1, std::memory_order_relaxed);
    }
    if (t_armed) g_threadNews.fetch_add(1, std::memory_order_relaxed);
}
[[maybe_unused]] void noteMalloc() {
    if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
    if (t_armed) g_threadMallocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace alloc_count {
Scope::Scope() {
    g_news = 0;
    g_mallocs = 0;
    g_armed = true;
}
Scope::~Scope() { g_armed = false; }
Counts Scope::counts() const { return Counts{g_news.load(), g_mallocs.load()}; }
void armThisThread() {
    g_threadNews = 0;
    g_threadMallocs = 0;
    t_armed = true;
}
Counts disarmThisThread() {
    t_armed = false;
    return Counts{g_threadNews.load(), g_threadMallocs.load()};
}
}  // namespace alloc_count

#if defined(__SANITIZE_ADDRESS__)
bool alloc_count::mallocCountingActive() { return false; }
#else
// Interpose C malloc process-wide by forwarding to glibc's exported implementations.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
    noteMalloc();
    return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
    noteMalloc();
    return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
    noteMalloc();
    return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}
bool alloc_count::mallocCountingActive() { return true; }
#endif

// Global operator new/delete, every form. Allocation failure aborts: tests never recover from it.
namespace {
void* allocate(std::size_t size) {
    noteNew();
    void* p = std::malloc(size == 0 ? 1 : size);
    if (p == nullptr) std::abort();
    return p;
}
void* allocateAligned(std::size_t size, std::align_val_t align) {
    noteNew();
    void* p = std::aligned_alloc(static_cast<std::size_t>(align),
                                 (size + static_cast<std::size_t>(align) - 1) & ~(static_cast<std::size_t>(align) - 1));
    if (p == nullptr) std::abort();
    return p;
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new(std::size_t size, std::align_val_t a) { return allocateAligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocateAligned(size, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
