// Compiled into the test's copy of the core library (not into the test), so
// that the test can prove the core's own translation units carry the
// EIGEN_RUNTIME_NO_MALLOC check and the recording eigen_assert.
#include "eigen_nomalloc_probe.hpp"

#include <Eigen/Core>

namespace eigentrack::test {

int allocateEigenVectorInTheCore(int size)
{
    Eigen::VectorXd v = Eigen::VectorXd::Constant(size, 1.0);
    return static_cast<int>(v.sum());
}

}  // namespace eigentrack::test
