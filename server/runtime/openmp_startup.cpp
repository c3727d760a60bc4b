#include "sph/runtime/openmp_startup.h"

#include <unistd.h>

#include <cstdlib>

namespace sph::runtime {

void prefer_passive_openmp(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) {
    return;
  }
  // Under valgrind the exec would leave the tool (children are not traced by default) and
  // the measurement would silently run natively: stay as we are.
  if (std::getenv("VALGRIND_LAUNCHER") != nullptr) return;
  setenv("OMP_WAIT_POLICY", "passive", 1);
  execv("/proc/self/exe", argv);  // returns only on failure
}

}  // namespace sph::runtime
