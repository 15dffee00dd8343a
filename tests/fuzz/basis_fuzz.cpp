// The .etb basis file on arbitrary bytes: parseBasis from memory as given,
// and again with the trailing CRC-32 made to match (otherwise nearly every
// mutation stops at the checksum and the checks after it are never
// reached), and readBasisFile on the same bytes as a file, which must give
// the same answer. An accepted basis is matched against the CMU skeleton.

#include <cmath>
#include <cstring>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/bvh.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

// Larger than any valid file (m = 90, float64: about 200 KB).
constexpr std::size_t kMaxFixedInput = 1 << 20;

void checkBasis(const EigenBasis &basis)
{
    FUZZ_CHECK(basis.size() >= 3 && basis.size() <= kMaxPostureParams && basis.size() % 3 == 0, "m = %d",
               basis.size());
    FUZZ_CHECK(basis.kept() >= 1 && basis.kept() <= basis.size(), "l = %d", basis.kept());
    for (int i = 0; i < basis.jointCount(); ++i) {
        const std::size_t n = strnlen(basis.jointName(i), kMaxJointNameLength);
        FUZZ_CHECK(n >= 1 && n < kMaxJointNameLength, "joint %d: name of %zu bytes", i, n);
    }
    FUZZ_CHECK(basis.mean().allFinite() && basis.eigenvalues().allFinite() && basis.eigenvectors().allFinite() &&
                   basis.dynamics().allFinite() && basis.innovation().allFinite(),
               "non-finite basis");
    FUZZ_CHECK(std::isfinite(basis.frameRate()) && basis.frameRate() > 0, "frame rate %g", basis.frameRate());
}

// Parses data both ways and checks they agree; returns whether it loaded.
bool parseBothWays(const std::uint8_t *data, std::size_t size)
{
    static EigenBasis fromMemory, fromFile;
    const char *path = fuzz::writeScratch("basis.etb", data, size);
    const Status memory = parseBasis(data, size, path, fromMemory);
    const Status file = readBasisFile(path, fromFile);
    FUZZ_CHECK(memory.code() == file.code() && std::strcmp(memory.message(), file.message()) == 0,
               "memory '%s' but file '%s'", memory.message(), file.message());
    if (!memory) {
        fuzz::checkFailure(memory);
        FUZZ_CHECK(fromMemory.size() == 0, "a rejected basis is left with m = %d", fromMemory.size());
        return false;
    }
    checkBasis(fromMemory);
    FUZZ_CHECK(fromMemory.signature() == fromFile.signature(), "signatures differ");

    static BvhReader cmu;
    static const bool ready = cmu.open(EIGENTRACK_DATA_DIR "/cmu/131_01.bvh").isOk();
    FUZZ_CHECK(ready, "the CMU skeleton does not load");
    const Expected<PostureLayout> layout = fromMemory.layoutFor(cmu.skeleton());
    if (!layout) fuzz::checkFailure(layout.status());
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static std::uint8_t fixed[kMaxFixedInput];
    (void)parseBothWays(data, size);
    if (size < 4 || size > kMaxFixedInput) return 0;
    std::memcpy(fixed, data, size);
    const std::uint32_t crc = crc32Update(0, fixed, size - 4);
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    if (std::memcmp(fixed, data, size) != 0) (void)parseBothWays(fixed, size);
    return 0;
}
