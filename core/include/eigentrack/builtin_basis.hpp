#pragma once
// The posture eigenbasis compiled into every build: CMU subject 131's
// skeleton, trained on 131_02 and 131_03 at 30 frames/s (data/basis/cmu.etb,
// provenance in docs/training.md). The tools and eigentrackd use it when no
// basis file is given and the tracked skeleton has its joints.

#include "eigentrack/eigen_basis.hpp"

namespace eigentrack {

const BasisTables &builtinBasisTables();

}  // namespace eigentrack
