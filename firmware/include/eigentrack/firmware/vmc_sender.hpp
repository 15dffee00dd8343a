#pragma once
// The pose as a VMC protocol stream (Virtual Motion Capture, the OSC-over-
// UDP protocol that VSeeFace, VMagicMirror, Warudo, VirtualMotionCapture
// and others receive; default port 39539). Per frame, one OSC bundle:
//   /VMC/Ext/OK 1                          the model is loaded, tracking
//   /VMC/Ext/T <seconds>                   time since start
//   /VMC/Ext/Root/Pos "root" px py pz qx qy qz qw
//   /VMC/Ext/Bone/Pos <HumanBodyBones name> px py pz qx qy qz qw   per bone
// Positions are metres, in Unity's left-handed, Y-up frame (the BVH's X is
// mirrored). Bone rotations and positions are local to the nearest mapped
// ancestor, so that BVH joints with no humanoid bone (CMU's LHipJoint,
// lowerneck) fold into their child. BVH joint names map to humanoid bones
// through built-in tables for the Bandai, CMU (asf2bvh) and CMU-131 naming
// (docs/firmware.md); the table with the most matches is used.
//
// Sending is non-blocking (MSG_DONTWAIT): a full socket buffer drops the
// frame and counts it; nothing here ever waits.

#include <netinet/in.h>

#include <cstdint>

#include "eigentrack/kinematics.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack::firmware {

inline constexpr int kVmcDefaultPort = 39539;
inline constexpr int kMaxVmcPacket = 8192;

// The Unity HumanBodyBones name of a BVH joint under the naming `table`
// selects, or nullptr.
const char *humanoidBoneName(int table, const char *jointName);
// The table that maps the most joints of the skeleton, and how many.
int chooseBoneTable(const Skeleton &skeleton, int &mapped);

struct VmcStats {
    long long packets = 0;
    long long dropped = 0;  // EAGAIN/ENOBUFS: the socket buffer was full
    long long failed = 0;   // other send errors (no route, refused), and frames not sent because
                            // a position is beyond a float (lastError ERANGE)
    int lastError = 0;
};

class VmcSender {
public:
    VmcSender() = default;
    ~VmcSender() { close(); }
    VmcSender(const VmcSender &) = delete;
    VmcSender &operator=(const VmcSender &) = delete;

    // host is a numeric IPv4 address. metresPerUnit scales the skeleton's
    // units (BodyShape::mmPerUnit / 1000).
    Status open(const char *host, int port, const Skeleton &skeleton, double metresPerUnit);
    void close();
    bool isOpen() const { return socket_ >= 0; }

    // Encodes and sends one frame; never blocks. Fails only when the packet
    // does not fit kMaxVmcPacket (a skeleton problem, found at the first
    // frame); send errors, and frames with a position or rotation that a
    // float32 cannot carry (not sent), are counted in stats().
    Status send(const WorldPose &world, double seconds);
    // Just /VMC/Ext/OK 0: the receiver should know that tracking stopped.
    void sendNotTracking();

    const VmcStats &stats() const { return stats_; }
    int mappedBones() const { return mappedCount_; }
    const std::uint8_t *lastPacket() const { return packet_; }
    int lastPacketSize() const { return packetSize_; }  // 0 when the last frame was not sent

private:
    void transmit(int size);

    int socket_ = -1;
    sockaddr_in address_{};
    const Skeleton *skeleton_ = nullptr;
    double metresPerUnit_ = 0.01;
    int root_ = -1;
    const char *bone_[kMaxJoints] = {};
    int mappedParent_[kMaxJoints] = {};  // nearest ancestor with a bone, or the root; −1 for the root
    int mappedCount_ = 0;
    std::uint8_t packet_[kMaxVmcPacket] = {};
    int packetSize_ = 0;
    VmcStats stats_;
};

}  // namespace eigentrack::firmware
