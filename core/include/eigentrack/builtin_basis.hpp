#pragma once
// The posture eigenbases compiled into every build, one per bundled
// skeleton (provenance in docs/training.md):
//   0  CMU subject 131, trained on 131_02 and 131_03 (data/basis/cmu.etb)
//   1  Bandai dataset 1, trained on its training split (data/basis/bandai.etb)
// both at 30 frames/s. The tools and eigentrackd use the first that fits the
// tracked skeleton when no basis file is given (chooseBasis).

#include "eigentrack/eigen_basis.hpp"

namespace eigentrack {

inline constexpr int kBuiltinBases = 2;

// index in [0, kBuiltinBases); anything else gives the first.
const BasisTables &builtinBasisTables(int index);
// "CMU 131", "Bandai dataset 1": for messages.
const char *builtinBasisName(int index);

}  // namespace eigentrack
