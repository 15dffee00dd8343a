#pragma once
// Forced (-include, see ../eigen_nomalloc.cmake) into every translation unit
// of the Eigen allocation check, ahead of any Eigen header. Eigen reports a
// heap allocation under EIGEN_RUNTIME_NO_MALLOC through eigen_assert, which
// NDEBUG removes from a release build; this eigen_assert instead records the
// failure in every build type and lets the program go on, so the test can
// report the place. It also turns on Eigen's other checks (index ranges,
// sizes) in the code compiled with it.

namespace eigentrack_eigen_check {

struct AssertRecord {
    int failures = 0;
    const char *expression = nullptr;  // the first failure's
    const char *file = nullptr;
    int line = 0;
};

inline AssertRecord gAsserts;

inline void recordAssertFailure(const char *expression, const char *file, int line)
{
    if (gAsserts.failures++ == 0) {
        gAsserts.expression = expression;
        gAsserts.file = file;
        gAsserts.line = line;
    }
}

}  // namespace eigentrack_eigen_check

#define eigen_assert(x) \
    ((x) ? static_cast<void>(0) : ::eigentrack_eigen_check::recordAssertFailure(#x, __FILE__, __LINE__))
