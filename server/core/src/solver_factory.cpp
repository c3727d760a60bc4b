#include "sph/solver.h"
#include "sph/solver_dfsph_bender2015.h"
#include "sph/solver_muller2003.h"
#include "sph/solver_pbf_macklin2013.h"
#include "sph/solver_wcsph_becker2007.h"

namespace sph {

std::unique_ptr<Solver> make_solver(SolverKind kind) {
  switch (kind) {
    case SolverKind::kMuller2003:
      return std::make_unique<SolverMuller2003>();
    case SolverKind::kWcsphBecker2007:
      return std::make_unique<SolverWcsphBecker2007>();
    case SolverKind::kDfsphBender2015:
      return std::make_unique<SolverDfsphBender2015>();
    case SolverKind::kPbfMacklin2013:
      return std::make_unique<SolverPbfMacklin2013>();
  }
  return nullptr;
}

}  // namespace sph
