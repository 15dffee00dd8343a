// BvhReader on arbitrary bytes: the HIERARCHY, the MOTION header and every
// frame, then what a skeleton from a file reaches next (pose, kinematics,
// the parameter layout, the default capsules).

#include <cmath>
#include <cstring>

#include "eigentrack/bvh.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/shape.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

void checkSkeleton(const Skeleton &skeleton)
{
    FUZZ_CHECK(skeleton.jointCount() >= 1 && skeleton.jointCount() <= kMaxJoints, "%d joints", skeleton.jointCount());
    FUZZ_CHECK(skeleton.channelCount() >= 1 && skeleton.channelCount() <= kMaxChannels, "%d channels",
               skeleton.channelCount());
    int channels = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        const std::size_t length = strnlen(joint.name, sizeof(joint.name));
        FUZZ_CHECK(length > 0 && length < sizeof(joint.name), "joint %d: name of %zu bytes", j, length);
        FUZZ_CHECK(skeleton.find(joint.name) == j, "joint %d: name '%s' found elsewhere", j, joint.name);
        FUZZ_CHECK(j == 0 ? joint.parent == -1 : joint.parent >= 0 && joint.parent < j, "joint %d: parent %d", j,
                   joint.parent);
        FUZZ_CHECK(joint.channelCount >= 0 && joint.channelCount <= kMaxChannelsPerJoint, "joint %d: %d channels", j,
                   joint.channelCount);
        FUZZ_CHECK(joint.firstChannel == channels, "joint %d: first channel %d, expected %d", j, joint.firstChannel,
                   channels);
        FUZZ_CHECK(joint.offset.allFinite() && joint.endSite.allFinite(), "joint %d: non-finite offset", j);
        channels += joint.channelCount;
    }
    FUZZ_CHECK(channels == skeleton.channelCount(), "channels %d != %d", channels, skeleton.channelCount());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static BvhReader reader;
    static double channels[kMaxChannels];
    static Pose pose;
    static WorldPose world;
    static BodyShape shape;

    const Status opened = reader.openMemory(reinterpret_cast<const char *>(data), size, "fuzz.bvh");
    if (!opened) {
        fuzz::checkFailure(opened);
        FUZZ_CHECK(!reader.isOpen(), "reader stays open after '%s'", opened.message());
        return 0;
    }
    const Skeleton &skeleton = reader.skeleton();
    checkSkeleton(skeleton);
    FUZZ_CHECK(reader.frameCount() >= 0, "frame count %d", reader.frameCount());
    FUZZ_CHECK(std::isfinite(reader.frameTime()) && reader.frameTime() > 0, "frame time %g", reader.frameTime());

    // Each frame takes a line of the input, so this ends within size frames.
    while (reader.framesRead() < reader.frameCount()) {
        const Status status = reader.readFrame(channels);
        if (!status) {
            fuzz::checkFailure(status);
            break;
        }
        for (int c = 0; c < skeleton.channelCount(); ++c)
            FUZZ_CHECK(std::isfinite(channels[c]), "frame %d channel %d = %g", reader.framesRead() - 1, c, channels[c]);
        poseFromChannels(skeleton, channels, pose);
        forwardKinematics(skeleton, pose, world);
    }
    if (reader.isOpen()) {
        const Status past = reader.readFrame(channels);
        FUZZ_CHECK(!past, "a frame beyond Frames: %d was read", reader.frameCount());
    }

    (void)ParameterLayout::create(skeleton);
    (void)defaultShape(skeleton, shape);
    (void)estimateMmPerUnit(skeleton);
    return 0;
}
