#include "indexer/core/fftw_planner.h"

#include <fftw3.h>

namespace textile {

void MakeFftwPlannerThreadSafe() {
  // A function-local static: installed once, and callers on other threads wait until it is.
  static const bool installed = [] {
    fftw_make_planner_thread_safe();
    return true;
  }();
  (void)installed;
}

}  // namespace textile
