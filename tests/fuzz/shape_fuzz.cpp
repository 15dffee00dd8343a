// loadShape on arbitrary bytes (shape.json), resolved against the bundled
// CMU skeleton (even input sizes) or a Bandai-style one with 6-channel
// joints and End Sites (odd sizes). What it accepts must be finite capsules
// on real joints and must come back unchanged through saveShape.

#include <cmath>
#include <cstring>

#include "eigentrack/bvh.hpp"
#include "eigentrack/shape.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

// Bandai's joint names and layout (data/bandai), written out here.
const char kBandaiStyle[] =
    "HIERARCHY\nROOT joint_Root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Hips\n{\nOFFSET 0 95 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Spine\n{\nOFFSET 0 10 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Chest\n{\nOFFSET 0 20 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Neck\n{\nOFFSET 0 25 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Head\n{\nOFFSET 0 10 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "End Site\n{\nOFFSET 0 0 0\n}\n}\n}\n"
    "JOINT UpperArm_L\n{\nOFFSET 18 20 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT LowerArm_L\n{\nOFFSET 28 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Hand_L\n{\nOFFSET 25 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "End Site\n{\nOFFSET 0 0 0\n}\n}\n}\n}\n}\n}\n"
    "JOINT UpperLeg_L\n{\nOFFSET 9 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT LowerLeg_L\n{\nOFFSET 0 -42 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "End Site\n{\nOFFSET 0 -40 0\n}\n}\n}\n}\n}\n"
    "MOTION\nFrames: 0\nFrame Time: 0.0333333\n";

bool loadSkeleton(BvhReader &reader, const char *path, const char *text)
{
    const Status status = path != nullptr ? reader.open(path) : reader.openMemory(text, std::strlen(text), "bandai");
    if (!status) std::fprintf(stderr, "shape_fuzz: %s\n", status.message());
    return status.isOk();
}

void checkShape(const BodyShape &shape, const Skeleton &skeleton)
{
    FUZZ_CHECK(shape.count >= 1 && shape.count <= kMaxCapsules, "%d capsules", shape.count);
    FUZZ_CHECK(std::isfinite(shape.mmPerUnit) && shape.mmPerUnit > 0, "mm per unit %g", shape.mmPerUnit);
    for (int i = 0; i < shape.count; ++i) {
        const Capsule &c = shape.capsules[i];
        FUZZ_CHECK(c.joint >= 0 && c.joint < skeleton.jointCount(), "capsule %d on joint %d", i, c.joint);
        FUZZ_CHECK(c.a.allFinite() && c.b.allFinite(), "capsule %d: non-finite axis", i);
        FUZZ_CHECK(std::isfinite(c.radius) && c.radius > 0, "capsule %d: radius %g", i, c.radius);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static BvhReader cmu, bandai;
    static const bool ready =
        loadSkeleton(cmu, EIGENTRACK_DATA_DIR "/cmu/131_01.bvh", nullptr) && loadSkeleton(bandai, nullptr, kBandaiStyle);
    FUZZ_CHECK(ready, "the skeletons do not load");
    const Skeleton &skeleton = size % 2 == 0 ? cmu.skeleton() : bandai.skeleton();

    const char *path = fuzz::writeScratch("shape.json", data, size);
    const Expected<BodyShape> loaded = loadShape(path, skeleton);
    if (!loaded) {
        fuzz::checkFailure(loaded.status());
        return 0;
    }
    checkShape(*loaded, skeleton);

    const char *again = fuzz::scratchPath("shape-saved.json");
    const Status saved = saveShape(again, skeleton, *loaded);
    FUZZ_CHECK(saved.isOk(), "saveShape: %s", saved.message());
    const Expected<BodyShape> reloaded = loadShape(again, skeleton);
    FUZZ_CHECK(reloaded.isOk(), "the saved shape does not load: %s", reloaded.status().message());
    FUZZ_CHECK(reloaded->count == loaded->count && reloaded->mmPerUnit == loaded->mmPerUnit, "count or units changed");
    for (int i = 0; i < loaded->count; ++i) {
        const Capsule &a = loaded->capsules[i], &b = reloaded->capsules[i];
        FUZZ_CHECK(a.joint == b.joint && a.a == b.a && a.b == b.b && a.radius == b.radius,
                   "capsule %d changed through saveShape", i);
    }
    return 0;
}
