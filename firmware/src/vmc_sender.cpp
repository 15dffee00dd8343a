#include "eigentrack/firmware/vmc_sender.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <strings.h>

#include <Eigen/Geometry>

#include "eigentrack/firmware/osc.hpp"

namespace eigentrack::firmware {

namespace {

struct BoneName {
    const char *joint;
    const char *bone;
};

// Bandai Namco Research Motion Dataset (and most game rigs).
const BoneName kBandai[] = {
    {"Hips", "Hips"}, {"Spine", "Spine"}, {"Chest", "Chest"}, {"Neck", "Neck"}, {"Head", "Head"},
    {"Shoulder_L", "LeftShoulder"}, {"UpperArm_L", "LeftUpperArm"}, {"LowerArm_L", "LeftLowerArm"},
    {"Hand_L", "LeftHand"}, {"Shoulder_R", "RightShoulder"}, {"UpperArm_R", "RightUpperArm"},
    {"LowerArm_R", "RightLowerArm"}, {"Hand_R", "RightHand"}, {"UpperLeg_L", "LeftUpperLeg"},
    {"LowerLeg_L", "LeftLowerLeg"}, {"Foot_L", "LeftFoot"}, {"Toes_L", "LeftToes"}, {"UpperLeg_R", "RightUpperLeg"},
    {"LowerLeg_R", "RightLowerLeg"}, {"Foot_R", "RightFoot"}, {"Toes_R", "RightToes"},
};

// CMU's asf2bvh conversion (the usual CMU BVH files).
const BoneName kCmu[] = {
    {"Hips", "Hips"}, {"LowerBack", "Spine"}, {"Spine", "Chest"}, {"Spine1", "UpperChest"}, {"Neck", "Neck"},
    {"Head", "Head"}, {"LeftShoulder", "LeftShoulder"}, {"LeftArm", "LeftUpperArm"},
    {"LeftForeArm", "LeftLowerArm"}, {"LeftHand", "LeftHand"}, {"RightShoulder", "RightShoulder"},
    {"RightArm", "RightUpperArm"}, {"RightForeArm", "RightLowerArm"}, {"RightHand", "RightHand"},
    {"LeftUpLeg", "LeftUpperLeg"}, {"LeftLeg", "LeftLowerLeg"}, {"LeftFoot", "LeftFoot"},
    {"LeftToeBase", "LeftToes"}, {"RightUpLeg", "RightUpperLeg"}, {"RightLeg", "RightLowerLeg"},
    {"RightFoot", "RightFoot"}, {"RightToeBase", "RightToes"},
};

// CMU subject 131's files (data/cmu): collar, shoulder, elbow, wrist.
const BoneName kCmu131[] = {
    {"Hips", "Hips"}, {"lowerback", "Spine"}, {"Chest", "Chest"}, {"Chest2", "UpperChest"}, {"lowerneck", "Neck"},
    {"Head", "Head"}, {"LeftCollar", "LeftShoulder"}, {"LeftShoulder", "LeftUpperArm"},
    {"LeftElbow", "LeftLowerArm"}, {"LeftWrist", "LeftHand"}, {"RightCollar", "RightShoulder"},
    {"RightShoulder", "RightUpperArm"}, {"RightElbow", "RightLowerArm"}, {"RightWrist", "RightHand"},
    {"LeftHip", "LeftUpperLeg"}, {"LeftKnee", "LeftLowerLeg"}, {"LeftAnkle", "LeftFoot"}, {"LeftToe", "LeftToes"},
    {"RightHip", "RightUpperLeg"}, {"RightKnee", "RightLowerLeg"}, {"RightAnkle", "RightFoot"},
    {"RightToe", "RightToes"},
};

struct Table {
    const BoneName *names;
    int count;
};

const Table kTables[] = {
    {kBandai, sizeof(kBandai) / sizeof(kBandai[0])},
    {kCmu, sizeof(kCmu) / sizeof(kCmu[0])},
    {kCmu131, sizeof(kCmu131) / sizeof(kCmu131[0])},
};
constexpr int kTableCount = sizeof(kTables) / sizeof(kTables[0]);

// Unity's frame mirrors the BVH's X axis.
Eigen::Vector3d toUnity(const Eigen::Vector3d &p)
{
    return Eigen::Vector3d(-p.x(), p.y(), p.z());
}

Eigen::Quaterniond toUnity(const Eigen::Quaterniond &q)
{
    return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
}

// OSC carries float32: a value beyond its range would arrive as infinity.
bool fitsFloat(double value)
{
    return std::isfinite(value) && std::abs(value) <= FLT_MAX;
}

// Adds the message; false (and nothing added) when a value is not a float.
bool addTransform(OscWriter &osc, const char *address, const char *name, const Eigen::Vector3d &p,
                  const Eigen::Quaterniond &q)
{
    if (!(fitsFloat(p.x()) && fitsFloat(p.y()) && fitsFloat(p.z()) && q.coeffs().allFinite())) return false;
    osc.beginMessage(address, "sfffffff");
    osc.argument(name);
    for (int i = 0; i < 3; ++i) osc.argument(static_cast<float>(p[i]));
    osc.argument(static_cast<float>(q.x()));
    osc.argument(static_cast<float>(q.y()));
    osc.argument(static_cast<float>(q.z()));
    osc.argument(static_cast<float>(q.w()));
    osc.endMessage();
    return true;
}

}  // namespace

const char *humanoidBoneName(int table, const char *jointName)
{
    if (table < 0 || table >= kTableCount) return nullptr;
    for (int i = 0; i < kTables[table].count; ++i)
        if (strcasecmp(kTables[table].names[i].joint, jointName) == 0) return kTables[table].names[i].bone;
    return nullptr;
}

int chooseBoneTable(const Skeleton &skeleton, int &mapped)
{
    int best = 0;
    mapped = -1;
    for (int t = 0; t < kTableCount; ++t) {
        int n = 0;
        for (int j = 0; j < skeleton.jointCount(); ++j) n += humanoidBoneName(t, skeleton.joint(j).name) != nullptr;
        if (n > mapped) {
            mapped = n;
            best = t;
        }
    }
    return best;
}

Status VmcSender::open(const char *host, int port, const Skeleton &skeleton, double metresPerUnit)
{
    close();
    if (port <= 0 || port > 65535) return Status::error(EINVAL, "vmc: port %d is not a UDP port", port);
    address_ = sockaddr_in{};
    address_.sin_family = AF_INET;
    address_.sin_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET, host, &address_.sin_addr) != 1)
        return Status::error(EINVAL, "vmc: '%s' is not a numeric IPv4 address", host);
    socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (socket_ < 0) return Status::error(errno, "vmc: socket failed: %s", std::strerror(errno));

    skeleton_ = &skeleton;
    metresPerUnit_ = metresPerUnit;
    root_ = 0;
    int mapped = 0;
    const int table = chooseBoneTable(skeleton, mapped);
    mappedCount_ = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        bone_[j] = humanoidBoneName(table, skeleton.joint(j).name);
        mappedCount_ += bone_[j] != nullptr;
        int parent = skeleton.joint(j).parent;
        while (parent > 0 && !bone_[parent]) parent = skeleton.joint(parent).parent;
        mappedParent_[j] = parent;
    }
    if (mappedCount_ == 0)
        return Status::error(EINVAL, "vmc: no joint of the skeleton has a humanoid bone name (docs/firmware.md)");
    return Status::ok();
}

void VmcSender::close()
{
    if (socket_ >= 0) ::close(socket_);
    socket_ = -1;
}

void VmcSender::transmit(int size)
{
    const ssize_t sent = ::sendto(socket_, packet_, static_cast<std::size_t>(size), MSG_DONTWAIT | MSG_NOSIGNAL,
                                  reinterpret_cast<const sockaddr *>(&address_), sizeof(address_));
    if (sent == size) {
        ++stats_.packets;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
        ++stats_.dropped;
    } else {
        ++stats_.failed;
        stats_.lastError = errno;
    }
}

Status VmcSender::send(const WorldPose &world, double seconds)
{
    if (socket_ < 0) return Status::error(EBADF, "vmc: send() before open()");
    OscWriter osc(packet_, sizeof(packet_));
    osc.beginBundle();
    osc.beginMessage("/VMC/Ext/OK", "i");
    osc.argument(std::int32_t{1});
    osc.endMessage();
    osc.beginMessage("/VMC/Ext/T", "f");
    osc.argument(static_cast<float>(seconds));
    osc.endMessage();
    const RigidTransform &root = world.joint[root_];
    bool representable = addTransform(osc, "/VMC/Ext/Root/Pos", "root", toUnity(root.t * metresPerUnit_),
                                      toUnity(Eigen::Quaterniond(root.R).normalized()));
    for (int j = 0; j < skeleton_->jointCount(); ++j) {
        if (!bone_[j]) continue;
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        if (j != root_) {
            const RigidTransform &parent = world.joint[mappedParent_[j] >= 0 ? mappedParent_[j] : root_];
            p = parent.applyInverse(world.joint[j].t) * metresPerUnit_;
            q = Eigen::Quaterniond(parent.R.transpose() * world.joint[j].R).normalized();
        }
        representable = representable && addTransform(osc, "/VMC/Ext/Bone/Pos", bone_[j], toUnity(p), toUnity(q));
    }
    osc.endBundle();
    if (!osc.isOk())
        return Status::error(ERANGE, "vmc: a frame of %d bones does not fit kMaxVmcPacket = %d bytes", mappedCount_,
                             kMaxVmcPacket);
    if (!representable) {
        // A pose that far out is the tracker's problem, reported there; the
        // receiver is spared infinities.
        ++stats_.failed;
        stats_.lastError = ERANGE;
        packetSize_ = 0;
        return Status::ok();
    }
    packetSize_ = static_cast<int>(osc.size());
    transmit(packetSize_);
    return Status::ok();
}

void VmcSender::sendNotTracking()
{
    if (socket_ < 0) return;
    OscWriter osc(packet_, sizeof(packet_));
    osc.beginMessage("/VMC/Ext/OK", "i");
    osc.argument(std::int32_t{0});
    osc.endMessage();
    packetSize_ = static_cast<int>(osc.size());
    transmit(packetSize_);
}

}  // namespace eigentrack::firmware
