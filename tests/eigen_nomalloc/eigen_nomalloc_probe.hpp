#pragma once

namespace eigentrack::test {

// Builds a dynamic Eigen vector of `size` ones inside the core library (one
// heap allocation) and returns its sum.
int allocateEigenVectorInTheCore(int size);

}  // namespace eigentrack::test
