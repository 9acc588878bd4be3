// A vector whose resize leaves new elements of a trivial type uninitialised: for per-entry scratch that
// every element of is written before it is read. std::vector's resize zero-fills, which for the
// first tick of an interval's stored pair amounts (8 M entries, 384 MB, at sedov_thesis 64^3) wrote
// every page once before the fluxes wrote it again (0.19 of the tick's 1.1 CPU s of fluxes).
#pragma once
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace hb {

template <class T, class Base = std::allocator<T>>
struct DefaultInitAllocator : Base {
  using Base::Base;
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U, typename std::allocator_traits<Base>::template rebind_alloc<U>>;
  };
  // value-initialisation (what resize asks for) becomes default-initialisation
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    std::allocator_traits<Base>::construct(static_cast<Base&>(*this), p, std::forward<Args>(args)...);
  }
};

template <class T>
using ScratchVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace hb
