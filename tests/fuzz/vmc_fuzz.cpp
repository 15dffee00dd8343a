// The VMC (OSC over UDP) encoder on what reaches it from outside: the
// skeleton of a BVH file (its joint names choose the humanoid bones, its
// tree the parents) and poses from its frames (eigentrackd starts from one
// and tracks from there). Each packet is sent to a local port nobody
// listens on and decoded here: it must be one well-formed OSC bundle with
// the bones the sender says it maps, and finite numbers.

#include <cmath>
#include <cstring>

#include "eigentrack/bvh.hpp"
#include "eigentrack/firmware/vmc_sender.hpp"
#include "eigentrack/kinematics.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

constexpr int kMaxSentFrames = 4;

struct OscReader {
    const std::uint8_t *p;
    std::size_t size;
    std::size_t at = 0;

    std::uint32_t u32()
    {
        FUZZ_CHECK(at + 4 <= size, "packet ends inside a 32-bit value at byte %zu", at);
        const std::uint32_t v = (std::uint32_t{p[at]} << 24) | (std::uint32_t{p[at + 1]} << 16) |
                                (std::uint32_t{p[at + 2]} << 8) | p[at + 3];
        at += 4;
        return v;
    }
    const char *string()
    {
        const char *text = reinterpret_cast<const char *>(p + at);
        const std::size_t n = strnlen(text, size - at);
        FUZZ_CHECK(at + n < size, "unterminated OSC string at byte %zu", at);
        const std::size_t padded = (n + 4) & ~std::size_t{3};
        FUZZ_CHECK(at + padded <= size, "OSC string padding past the end at byte %zu", at);
        for (std::size_t k = n; k < padded; ++k) FUZZ_CHECK(p[at + k] == 0, "non-zero padding at byte %zu", at + k);
        at += padded;
        return text;
    }
};

// Decodes one bundle; returns the number of /VMC/Ext/Bone/Pos messages.
int decodeBundle(const std::uint8_t *packet, int size)
{
    FUZZ_CHECK(size > 0 && size % 4 == 0, "packet of %d bytes", size);
    OscReader in{packet, static_cast<std::size_t>(size)};
    FUZZ_CHECK(std::strcmp(in.string(), "#bundle") == 0, "not a bundle");
    (void)in.u32();
    (void)in.u32();
    int bones = 0;
    while (in.at < in.size) {
        const std::uint32_t length = in.u32();
        FUZZ_CHECK(length % 4 == 0 && in.at + length <= in.size, "element of %u bytes at byte %zu", length, in.at);
        OscReader message{packet + in.at, length};
        const char *address = message.string();
        const char *tags = message.string();
        FUZZ_CHECK(tags[0] == ',', "type tags '%s'", tags);
        for (const char *t = tags + 1; *t; ++t) {
            if (*t == 's') {
                FUZZ_CHECK(message.string()[0] != '\0', "an empty bone name");
            } else if (*t == 'f') {
                const std::uint32_t bits = message.u32();
                float value;
                std::memcpy(&value, &bits, sizeof value);
                FUZZ_CHECK(std::isfinite(value), "%s: a non-finite float", address);
            } else {
                FUZZ_CHECK(*t == 'i', "type tag '%c'", *t);
                (void)message.u32();
            }
        }
        FUZZ_CHECK(message.at == length, "%s: %zu bytes of %u used", address, message.at, length);
        bones += std::strcmp(address, "/VMC/Ext/Bone/Pos") == 0;
        in.at += length;
    }
    return bones;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static BvhReader reader;
    static firmware::VmcSender sender;
    static double channels[kMaxChannels];
    static Pose pose;
    static WorldPose world;

    if (!reader.openMemory(reinterpret_cast<const char *>(data), size, "fuzz.bvh")) return 0;
    const Skeleton &skeleton = reader.skeleton();
    // Port 9 (discard): nobody listens, the packets go nowhere.
    const Status opened = sender.open("127.0.0.1", 9, skeleton, 0.01);
    if (!opened) {
        fuzz::checkFailure(opened);
        return 0;
    }
    FUZZ_CHECK(sender.mappedBones() >= 1 && sender.mappedBones() <= skeleton.jointCount(), "%d bones mapped",
               sender.mappedBones());

    pose = Pose::rest(skeleton);
    for (int frame = 0; frame <= kMaxSentFrames; ++frame) {
        forwardKinematics(skeleton, pose, world);
        const Status sent = sender.send(world, frame / 30.0);
        if (!sent) {
            fuzz::checkFailure(sent);
        } else if (sender.lastPacketSize() > 0) {  // 0: a position beyond a float, not sent
            const int bones = decodeBundle(sender.lastPacket(), sender.lastPacketSize());
            FUZZ_CHECK(bones == sender.mappedBones(), "%d bone messages for %d mapped bones", bones,
                       sender.mappedBones());
        }
        if (reader.framesRead() >= reader.frameCount() || !reader.readFrame(channels)) break;
        poseFromChannels(skeleton, channels, pose);
    }
    sender.sendNotTracking();
    sender.close();
    return 0;
}
