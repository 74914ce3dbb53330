#include "firmware/support/heap_monitor.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UVP_HEAP_MONITOR_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define UVP_HEAP_MONITOR_SANITIZER 1
#endif
#endif

namespace {
std::atomic<std::uint64_t> g_total{0};
std::atomic<std::uint64_t> g_at_init{0};
std::atomic<bool> g_initialised{false};
// initial-exec TLS: no lazy allocation on first access from inside malloc.
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_count = 0;

inline void countOne() {
  g_total.fetch_add(1, std::memory_order_relaxed);
  ++t_count;
}
}  // namespace

namespace uvp::heap {
std::uint64_t totalAllocations() { return g_total.load(std::memory_order_relaxed); }
std::uint64_t threadAllocations() { return t_count; }
void markInitialised() {
  g_at_init.store(g_total.load(std::memory_order_relaxed), std::memory_order_relaxed);
  g_initialised.store(true, std::memory_order_release);
}
std::uint64_t allocationsSinceInit() {
  if (!g_initialised.load(std::memory_order_acquire)) return 0;
  return g_total.load(std::memory_order_relaxed) - g_at_init.load(std::memory_order_relaxed);
}
}  // namespace uvp::heap

#ifdef UVP_HEAP_MONITOR_SANITIZER
// The sanitizer runtime calls this for every allocation it serves (malloc and new alike).
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t),
    void (*free_hook)(const volatile void*));
namespace {
void onMalloc(const volatile void*, std::size_t) { countOne(); }
void onFree(const volatile void*) {}
struct HookInstaller {
  HookInstaller() { __sanitizer_install_malloc_and_free_hooks(onMalloc, onFree); }
};
const HookInstaller g_hook_installer;
}  // namespace
#else
// Deviation (coding rules: no free-store use): this file *implements* the allocator hooks so
// that everything else can be proven not to use them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  countOne();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  countOne();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  countOne();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  countOne();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  countOne();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  countOne();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}  // extern "C"

namespace {
void* allocateOrDie(std::size_t n) {
  countOne();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();  // no exceptions in firmware: out of memory is fatal
  return p;
}
void* allocateAlignedOrDie(std::size_t n, std::size_t alignment) {
  countOne();
  void* p = __libc_memalign(alignment, n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return allocateOrDie(n); }
void* operator new[](std::size_t n) { return allocateOrDie(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocateOrDie(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocateOrDie(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return allocateAlignedOrDie(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return allocateAlignedOrDie(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif
