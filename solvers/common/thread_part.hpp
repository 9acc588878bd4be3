// A thread's own part of an output gathered per thread (a std::vector<std::vector<T>> with one
// vector per thread), taken out of the shared array for the length of a parallel region.
//
// Why: the array holds the threads' vector headers side by side, two or three to a cache line, and
// every push_back (or resize) writes its header's end pointer. Appending through a reference into
// the array therefore makes the cores pass that line back and forth at every element (false
// sharing). Measured 2026-12-25, sph sedov 32^3 with individual steps, two threads: the pass of the
// opening kicks took 0.24 s against 0.25 s on one thread, and 0.17 s with its vector taken out.
// Swapping keeps the vector's storage and capacity, so nothing is allocated or copied.
//
// The part is back in its slot when the object goes out of scope; code that reads other threads'
// parts inside the same region (after a barrier) must give them back first (put_back).
#pragma once
#include <vector>

namespace hb {

template <class T>
class ThreadPart {
 public:
  explicit ThreadPart(std::vector<T>& slot) : slot_(&slot) { v_.swap(slot); }
  ~ThreadPart() { put_back(); }
  ThreadPart(const ThreadPart&) = delete;
  ThreadPart& operator=(const ThreadPart&) = delete;

  std::vector<T>& get() { return v_; }
  // the part back in its slot now (then get() is empty); a second call does nothing
  void put_back() {
    if (slot_) v_.swap(*slot_);
    slot_ = nullptr;
  }

 private:
  std::vector<T>* slot_;
  std::vector<T> v_;
};

}  // namespace hb
