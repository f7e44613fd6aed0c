// The C API's exception boundary: no C++ exception may cross an extern "C" function (it would
// unwind through a C caller's frames, which is undefined). Every entry runs its body here.
#pragma once

#include <exception>
#include <new>

#include "apvt/apvt.h"

namespace apvt {

/// Test hook: when set, called at the start of every guarded entry with the entry's name; a
/// test makes it throw to see the boundary hold. Null in every real use.
extern void (*api_fault_hook)(const char *entry);

/// Runs body() (returning apvt_status) with the exceptions mapped onto status codes.
template <class Body>
apvt_status guarded(const char *entry, Body &&body) noexcept {
  try {
    if (api_fault_hook) api_fault_hook(entry);
    return body();
  } catch (const std::bad_alloc &) {
    return APVT_ERR_NO_MEMORY;
  } catch (...) {
    return APVT_ERR_INTERNAL;
  }
}

}  // namespace apvt
