// Fixed-capacity vector: storage inside the object, never allocates.
//
// push_back() returns false when full (the caller decides what "full" means for its stream);
// indexing is checked only by assertion-free contract: callers keep i < size().
// T must be default-constructible; all N elements exist from construction (std::array).
// Not thread-safe.
#pragma once

#include <array>
#include <cstddef>

namespace uvp {

template <typename T, std::size_t N>
class StaticVector {
 public:
  static constexpr std::size_t kCapacity = N;

  // O(1). False when full; the vector is unchanged then.
  bool push_back(const T& value) {
    if (size_ >= N) return false;
    items_[size_++] = value;
    return true;
  }
  void pop_back() {
    if (size_ > 0) --size_;
  }
  void clear() { size_ = 0; }
  // Removes element i by moving the last one into its place (order not kept). O(1).
  void swapRemove(std::size_t i) {
    if (i >= size_) return;
    items_[i] = items_[size_ - 1];
    --size_;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ >= N; }
  static constexpr std::size_t capacity() { return N; }

  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  T& back() { return items_[size_ - 1]; }
  const T& back() const { return items_[size_ - 1]; }
  T* begin() { return items_.data(); }
  T* end() { return items_.data() + size_; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }
  T* data() { return items_.data(); }
  const T* data() const { return items_.data(); }

 private:
  std::array<T, N> items_{};
  std::size_t size_ = 0;
};

}  // namespace uvp
