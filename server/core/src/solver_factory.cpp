#include "sph/solver.h"
#include "sph/solver_muller2003.h"

namespace sph {

std::unique_ptr<Solver> make_solver(SolverKind kind) {
  switch (kind) {
    case SolverKind::kMuller2003:
      return std::make_unique<SolverMuller2003>();
  }
  return nullptr;
}

}  // namespace sph
