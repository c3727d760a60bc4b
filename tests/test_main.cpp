// main() of the test programs that run the core's OpenMP loops: the process start-up every
// program of ours has (passive OpenMP waiting, sph/runtime/openmp_startup.h), then GoogleTest.
#include <gtest/gtest.h>

#include "sph/runtime/openmp_startup.h"

int main(int argc, char** argv) {
  sph::runtime::prefer_passive_openmp(argv);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
