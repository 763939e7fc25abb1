// Include once, after a test replaces the global operator new/delete with a counting malloc/free
// pair: routes the nothrow forms (std::stable_sort's temporary buffer uses them) through the
// same pair, so no memory allocated by the sanitizer's operator new is released with free().
#pragma once

#include <cstdlib>
#include <new>

void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  ::operator delete(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  ::operator delete(p);
}
