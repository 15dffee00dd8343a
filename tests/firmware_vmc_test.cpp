// The VMC stream of a known pose, decoded by an independent receiver.
#include "eigentrack/firmware/vmc_sender.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "eigentrack/bvh.hpp"
#include "eigentrack/pose.hpp"
#include "firmware_vmc_receiver.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using namespace eigentrack::firmware;

namespace {

struct Received {
    Eigen::Vector3f p;
    Eigen::Vector4f q;  // x y z w
};

class FirmwareVmc : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        static BvhReader reader;
        ASSERT_TRUE(reader.open(test::dataPath("cmu/131_01.bvh").c_str()));
        skeleton_ = new Skeleton(reader.skeleton());
        reader.close();
    }
    static void TearDownTestSuite() { delete skeleton_; }

    // Sends one frame of `pose`, returns the bones by name ("root" too).
    std::map<std::string, Received> sendAndReceive(const Pose &pose, test::OscPacket *packetOut = nullptr)
    {
        test::VmcReceiver receiver;
        auto sender = std::make_unique<VmcSender>();
        EXPECT_TRUE(sender->open("127.0.0.1", receiver.port(), *skeleton_, 0.0254));
        auto world = std::make_unique<WorldPose>();
        forwardKinematics(*skeleton_, pose, *world);
        EXPECT_TRUE(sender->send(*world, 1.5));
        const std::vector<test::OscPacket> packets = receiver.receiveAll(500);
        EXPECT_EQ(packets.size(), 1u);
        EXPECT_EQ(sender->stats().packets, 1);
        std::map<std::string, Received> bones;
        if (packets.empty()) return bones;
        const test::OscPacket &packet = packets[0];
        EXPECT_TRUE(packet.valid && packet.bundle);
        if (packetOut) *packetOut = packet;
        for (const test::OscMessage &m : packet.messages) {
            if (m.address != "/VMC/Ext/Bone/Pos" && m.address != "/VMC/Ext/Root/Pos") continue;
            EXPECT_EQ(m.tags, "sfffffff");
            Received r;
            r.p = Eigen::Vector3f(m.floats[0], m.floats[1], m.floats[2]);
            r.q = Eigen::Vector4f(m.floats[3], m.floats[4], m.floats[5], m.floats[6]);
            bones[m.address == "/VMC/Ext/Root/Pos" ? "root" : m.strings[0]] = r;
        }
        return bones;
    }

    Eigen::Vector3d offset(const char *joint) const
    {
        const int j = skeleton_->find(joint);
        return Eigen::Vector3d(skeleton_->joint(j).offset[0], skeleton_->joint(j).offset[1],
                               skeleton_->joint(j).offset[2]);
    }

    static Skeleton *skeleton_;
};

Skeleton *FirmwareVmc::skeleton_ = nullptr;

TEST_F(FirmwareVmc, TheBundleHasOkTimeRootAndTheMappedBones)
{
    int mapped = 0;
    EXPECT_EQ(chooseBoneTable(*skeleton_, mapped), 2);  // CMU subject 131's naming
    EXPECT_EQ(mapped, 22);
    test::OscPacket packet;
    const auto bones = sendAndReceive(Pose::rest(*skeleton_), &packet);
    ASSERT_GE(packet.messages.size(), 3u);
    EXPECT_EQ(packet.messages[0].address, "/VMC/Ext/OK");
    EXPECT_EQ(packet.messages[0].ints, std::vector<std::int32_t>{1});
    EXPECT_EQ(packet.messages[1].address, "/VMC/Ext/T");
    EXPECT_FLOAT_EQ(packet.messages[1].floats[0], 1.5f);
    EXPECT_EQ(packet.messages[2].address, "/VMC/Ext/Root/Pos");
    EXPECT_EQ(packet.messages.size(), 3u + 22u);
    for (const char *bone : {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head", "LeftShoulder", "LeftUpperArm",
                             "LeftLowerArm", "LeftHand", "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes"})
        EXPECT_EQ(bones.count(bone), 1u) << bone;
}

TEST_F(FirmwareVmc, RestPoseBonesAreTheirOffsetsInUnityMetres)
{
    const auto bones = sendAndReceive(Pose::rest(*skeleton_));
    const double scale = 0.0254;
    // LeftKnee's offset from LeftHip, X mirrored; identity rotation.
    const Eigen::Vector3d knee = offset("LeftKnee") * scale;
    const Received &lowerLeg = bones.at("LeftLowerLeg");
    EXPECT_NEAR(lowerLeg.p.x(), -knee.x(), 1e-6);
    EXPECT_NEAR(lowerLeg.p.y(), knee.y(), 1e-6);
    EXPECT_NEAR(lowerLeg.p.z(), knee.z(), 1e-6);
    EXPECT_NEAR(lowerLeg.q.w(), 1.0, 1e-6);
    // Head's mapped parent is lowerneck (Neck): CMU's Neck joint folds in.
    const Eigen::Vector3d head = (offset("Neck") + offset("Head")) * scale;
    const Received &h = bones.at("Head");
    EXPECT_NEAR(h.p.x(), -head.x(), 1e-6);
    EXPECT_NEAR(h.p.y(), head.y(), 1e-6);
    EXPECT_NEAR(h.p.z(), head.z(), 1e-6);
    // The BVH root is Hips: relative to the root it is the identity.
    EXPECT_NEAR(bones.at("Hips").p.norm(), 0.0, 1e-9);
    EXPECT_NEAR(bones.at("Hips").q.w(), 1.0, 1e-9);
}

TEST_F(FirmwareVmc, RootTranslationAndRotationAreMirroredIntoUnity)
{
    Pose pose = Pose::rest(*skeleton_);
    pose.translation[0] = Eigen::Vector3d(10, 20, 30);
    pose.rotation[0] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    const int elbow = skeleton_->find("LeftElbow");
    pose.rotation[elbow] = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
    const auto bones = sendAndReceive(pose);
    const Received &root = bones.at("root");
    EXPECT_NEAR(root.p.x(), -10 * 0.0254, 1e-6);
    EXPECT_NEAR(root.p.y(), 20 * 0.0254, 1e-6);
    EXPECT_NEAR(root.p.z(), 30 * 0.0254, 1e-6);
    // A turn about +Y is a turn about −Y in the mirrored frame.
    EXPECT_NEAR(root.q[0], 0, 1e-6);
    EXPECT_NEAR(root.q[1], -std::sqrt(0.5), 1e-6);
    EXPECT_NEAR(root.q[2], 0, 1e-6);
    EXPECT_NEAR(root.q[3], std::sqrt(0.5), 1e-6);
    // A joint's own rotation comes through as its local rotation: X stays.
    const Received &lowerArm = bones.at("LeftLowerArm");
    EXPECT_NEAR(lowerArm.q[0], std::sin(0.25), 1e-6);
    EXPECT_NEAR(lowerArm.q[3], std::cos(0.25), 1e-6);
}

TEST_F(FirmwareVmc, ErrorsNameTheirCause)
{
    auto sender = std::make_unique<VmcSender>();
    EXPECT_STREQ(sender->open("localhost", 39539, *skeleton_, 0.01).message(),
                 "vmc: 'localhost' is not a numeric IPv4 address");
    EXPECT_STREQ(sender->open("127.0.0.1", 70000, *skeleton_, 0.01).message(), "vmc: port 70000 is not a UDP port");
    auto world = std::make_unique<WorldPose>();
    EXPECT_EQ(sender->send(*world, 0).code(), -EBADF);
    EXPECT_EQ(humanoidBoneName(0, "UpperArm_L"), std::string("LeftUpperArm"));
    EXPECT_EQ(humanoidBoneName(1, "LeftForeArm"), std::string("LeftLowerArm"));
    EXPECT_EQ(humanoidBoneName(1, "LHipJoint"), nullptr);
}

// Found by tests/fuzz/vmc_fuzz: a BVH frame with Xposition 1e300 put
// +infinity into the float32 of /VMC/Ext/Root/Pos. Such a frame is not sent
// and counts as failed with ERANGE; the next good frame goes out.
TEST_F(FirmwareVmc, PositionsBeyondAFloatAreNotSent)
{
    test::VmcReceiver receiver;
    auto sender = std::make_unique<VmcSender>();
    ASSERT_TRUE(sender->open("127.0.0.1", receiver.port(), *skeleton_, 0.01));
    Pose pose = Pose::rest(*skeleton_);
    pose.translation[0].x() = 1e300;
    auto world = std::make_unique<WorldPose>();
    forwardKinematics(*skeleton_, pose, *world);
    EXPECT_TRUE(sender->send(*world, 0.0));
    EXPECT_EQ(sender->lastPacketSize(), 0);
    EXPECT_EQ(sender->stats().failed, 1);
    EXPECT_EQ(sender->stats().lastError, ERANGE);
    EXPECT_EQ(sender->stats().packets, 0);

    forwardKinematics(*skeleton_, Pose::rest(*skeleton_), *world);
    EXPECT_TRUE(sender->send(*world, 1.0 / 30));
    EXPECT_GT(sender->lastPacketSize(), 0);
    EXPECT_EQ(receiver.receiveAll(500).size(), 1u);
    EXPECT_EQ(sender->stats().packets, 1);
}

}  // namespace
