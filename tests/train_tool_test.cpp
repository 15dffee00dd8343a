// Training on the host (posture_data.hpp): the two passes, split lists,
// shard files and their merge.
#include "eigentrack/host/posture_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "eigentrack/basis_file.hpp"
#include "test_data.hpp"
#include "thrown_message.hpp"

namespace eigentrack {
namespace {

using test::errorOf;

// CMU 131 never moves these (docs/training.md).
const char kCmuStill[] = "LHipJoint,RHipJoint,LeftCollar,RightCollar,lhand,rhand";

std::vector<std::string> cmuFiles()
{
    return {test::dataPath("cmu/131_01.bvh"), test::dataPath("cmu/131_02.bvh"), test::dataPath("cmu/131_03.bvh")};
}

host::TrainingOptions cmuOptions()
{
    host::TrainingOptions options;
    options.rate = 30.0;
    options.fixedJoints = kCmuStill;
    return options;
}

std::vector<unsigned char> readBytes(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string &path, const std::vector<unsigned char> &bytes)
{
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char *>(bytes.data()),
                                                static_cast<std::streamsize>(bytes.size()));
}

double relativeDifference(const PostureMatrix &a, const PostureMatrix &b)
{
    return (a - b).norm() / std::max(1e-300, b.norm());
}

TEST(TrainTool, TheBasisFileLoadsAndItsMeanIsTheDataMean)
{
    const std::string clip = test::dataPath("cmu/131_02.bvh");
    host::TrainingOptions options = cmuOptions();
    const std::unique_ptr<host::PostureShard> shard = host::accumulatePostureData({clip}, options);
    EXPECT_EQ(shard->files, 1u);
    // 1247 frames at 120 frames/s are 312 at 30 (source frames 0, 4, ..., 1244).
    EXPECT_EQ(shard->frames, 312u);
    EXPECT_EQ(shard->statistics.postureSize(), 54);  // 18 joints: 30 below Hips, less toes, fingers, thumbs and kCmuStill
    EXPECT_EQ(shard->jointNames.front(), "LeftHip");

    auto built = std::make_unique<EigenBasis>();
    host::buildBasis(*shard, BasisOptions{}, "test", *built);
    const std::string dir = test::makeTempDir("train");
    const std::string path = dir + "/cmu.etb";
    ASSERT_TRUE(writeBasisFile(*built, path.c_str()).isOk());
    auto basis = std::make_unique<EigenBasis>();
    const Status loaded = readBasisFile(path.c_str(), *basis);
    ASSERT_TRUE(loaded.isOk()) << loaded.message();
    EXPECT_EQ(basis->provenance().frames, 312u);
    EXPECT_STREQ(basis->provenance().text, "test");
    EXPECT_NEAR(basis->frameRate(), 30.0, 0);

    // The data mean, computed here from the motion and the basis' own
    // layout (its references): the posture vectors averaged.
    host::Motion motion = host::resampleMotion(host::loadMotion(clip), 30.0);
    Expected<PostureLayout> layout = basis->layoutFor(motion.skeleton);
    ASSERT_TRUE(layout.isOk());
    PostureVector sum = PostureVector::Zero(layout->size()), x;
    Pose pose;
    for (const auto &frame : motion.frames) {
        poseFromChannels(motion.skeleton, frame.data(), pose);
        layout->postureFromPose(pose, x);
        sum += x;
    }
    const PostureVector mean = sum / motion.frameCount();
    EXPECT_LT((basis->mean() - mean).cwiseAbs().maxCoeff(), 1e-12);
    // The references are the joints' average rotations, so the mean posture
    // is small: within a few degrees of them.
    EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.1);
}

TEST(TrainTool, MirroringDoublesTheFramesAndSymmetrisesTheMean)
{
    host::TrainingOptions options = cmuOptions();
    options.mirror = true;
    const std::unique_ptr<host::PostureShard> shard =
        host::accumulatePostureData({test::dataPath("cmu/131_02.bvh")}, options);
    EXPECT_EQ(shard->frames, 624u);
    EXPECT_TRUE(shard->mirrored);
    // Left and right references are mirror images: (w, x, y, z) ↔ (w, x, −y, −z).
    const auto index = [&](const char *name) {
        for (std::size_t i = 0; i < shard->jointNames.size(); ++i)
            if (shard->jointNames[i] == name) return i;
        ADD_FAILURE() << name;
        return std::size_t{0};
    };
    const Eigen::Quaterniond left = shard->references[index("LeftKnee")];
    const Eigen::Quaterniond right = shard->references[index("RightKnee")];
    EXPECT_NEAR(std::fabs(left.dot(Eigen::Quaterniond(right.w(), right.x(), -right.y(), -right.z()))), 1.0, 1e-9);
}

TEST(TrainTool, ShardsMergeToTheSinglePass)
{
    host::TrainingOptions options = cmuOptions();
    const std::unique_ptr<host::PostureShard> single = host::accumulatePostureData(cmuFiles(), options);

    // Shards must share references: take them from the single pass's file.
    const std::string dir = test::makeTempDir("train-shards");
    host::writePostureShard(dir + "/all.ets", *single);
    host::TrainingOptions shardOptions = cmuOptions();
    host::readReferences(dir + "/all.ets", shardOptions.referenceJoints, shardOptions.references);
    const std::vector<std::string> files = cmuFiles();
    host::writePostureShard(dir + "/a.ets", *host::accumulatePostureData({files[0]}, shardOptions));
    host::writePostureShard(dir + "/b.ets", *host::accumulatePostureData({files[1], files[2]}, shardOptions));
    std::unique_ptr<host::PostureShard> merged = host::readPostureShard(dir + "/a.ets");
    host::mergePostureShards(*merged, *host::readPostureShard(dir + "/b.ets"), dir + "/b.ets");

    EXPECT_EQ(merged->frames, single->frames);
    EXPECT_EQ(merged->files, 3u);
    EXPECT_EQ(merged->inputs, single->inputs);
    const MomentAccumulator &a = merged->statistics.frames(), &b = single->statistics.frames();
    EXPECT_EQ(a.weight(), b.weight());
    EXPECT_LT((a.mean() - b.mean()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(relativeDifference(a.scatter(), b.scatter()), 1e-9);
    const PairAccumulator &p = merged->statistics.pairs(), &q = single->statistics.pairs();
    EXPECT_EQ(p.weight(), q.weight());
    EXPECT_LT(relativeDifference(p.scatterCross(), q.scatterCross()), 1e-9);
    EXPECT_LT(relativeDifference(p.scatterNow(), q.scatterNow()), 1e-9);
    EXPECT_LT(relativeDifference(p.scatterBefore(), q.scatterBefore()), 1e-9);

    auto fromShards = std::make_unique<EigenBasis>(), fromSingle = std::make_unique<EigenBasis>();
    host::buildBasis(*merged, BasisOptions{}, "", *fromShards);
    host::buildBasis(*single, BasisOptions{}, "", *fromSingle);
    EXPECT_EQ(fromShards->kept(), fromSingle->kept());
    EXPECT_LT((fromShards->eigenvalues() - fromSingle->eigenvalues()).cwiseAbs().maxCoeff(),
              1e-9 * fromSingle->eigenvalues()[0]);
}

TEST(TrainTool, ShardsWithTheirOwnReferencesDoNotMerge)
{
    const std::vector<std::string> files = cmuFiles();
    std::unique_ptr<host::PostureShard> a = host::accumulatePostureData({files[0]}, cmuOptions());
    const std::unique_ptr<host::PostureShard> b = host::accumulatePostureData({files[1]}, cmuOptions());
    EXPECT_EQ(errorOf([&] { host::mergePostureShards(*a, *b, "b.ets"); }),
              "b.ets: was taken relative to other reference rotations than the first shard (train every shard with "
              "the same --references)");
    host::TrainingOptions other = cmuOptions();
    other.fixedJoints = "LHipJoint,RHipJoint";
    const std::unique_ptr<host::PostureShard> c = host::accumulatePostureData({files[1]}, other);
    EXPECT_EQ(errorOf([&] { host::mergePostureShards(*a, *c, "c.ets"); }).rfind("c.ets: its posture joints ", 0), 0u);
}

TEST(TrainTool, ShardFileRoundTripIsExact)
{
    const std::unique_ptr<host::PostureShard> shard =
        host::accumulatePostureData({test::dataPath("cmu/131_03.bvh")}, cmuOptions());
    const std::string dir = test::makeTempDir("train-shard-file");
    host::writePostureShard(dir + "/s.ets", *shard);
    const std::unique_ptr<host::PostureShard> back = host::readPostureShard(dir + "/s.ets");
    EXPECT_EQ(back->jointNames, shard->jointNames);
    EXPECT_EQ(back->frames, shard->frames);
    EXPECT_EQ(back->inputs, shard->inputs);
    EXPECT_EQ(back->statistics.frameRate(), 30.0);
    for (std::size_t i = 0; i < shard->references.size(); ++i)
        EXPECT_EQ(back->references[i].coeffs(), shard->references[i].coeffs());
    EXPECT_EQ(back->statistics.frames().mean(), shard->statistics.frames().mean());
    EXPECT_EQ(back->statistics.frames().scatter(), shard->statistics.frames().scatter());
    EXPECT_EQ(back->statistics.pairs().scatterCross(), shard->statistics.pairs().scatterCross());
    for (int j = 0; j < shard->skeleton.jointCount(); ++j) {
        EXPECT_STREQ(back->skeleton.joint(j).name, shard->skeleton.joint(j).name);
        EXPECT_EQ(back->skeleton.joint(j).parent, shard->skeleton.joint(j).parent);
    }
}

TEST(TrainTool, DamagedShardFilesAreRejected)
{
    const std::unique_ptr<host::PostureShard> shard =
        host::accumulatePostureData({test::dataPath("cmu/131_03.bvh")}, cmuOptions());
    const std::string dir = test::makeTempDir("train-shard-damage");
    const std::string path = dir + "/s.ets";
    host::writePostureShard(path, *shard);
    const std::vector<unsigned char> good = readBytes(path);

    std::vector<unsigned char> bad = good;
    bad[100] ^= 0x10;
    writeBytes(path, bad);
    EXPECT_EQ(errorOf([&] { host::readPostureShard(path); }),
              path + ": byte " + std::to_string(good.size() - 4) + ": CRC32 mismatch (the file is damaged or truncated)");

    bad.assign(good.begin(), good.begin() + 1000);
    writeBytes(path, bad);
    EXPECT_EQ(errorOf([&] { host::readPostureShard(path); }),
              path + ": byte 996: CRC32 mismatch (the file is damaged or truncated)");

    bad = good;
    bad[0] = 'X';
    writeBytes(path, bad);
    EXPECT_EQ(errorOf([&] { host::readPostureShard(path); }),
              path + ": byte 0: not an eigentrack shard file (no ETSHARD magic)");
}

TEST(TrainTool, EveryClipNeedsTheFirstClipsHierarchyAndRate)
{
    const std::string cmu = test::dataPath("cmu/131_02.bvh");
    const std::string bandai = test::dataPath("bandai/dataset-1_walk_normal_001.bvh");
    host::TrainingOptions resampled;
    resampled.rate = 30;
    EXPECT_EQ(errorOf([&] { host::accumulatePostureData({cmu, bandai}, resampled); }),
              bandai + ": its hierarchy differs from that of " + cmu + ": 22 joints, not 31");
    // Without --rate the clips' own rates must agree.
    EXPECT_EQ(errorOf([&] { host::accumulatePostureData({cmu, bandai}, host::TrainingOptions{}); }),
              bandai + ": is at 30 frames/s but " + cmu + " at 120 (give --rate to resample every clip to one rate)");
}

TEST(TrainTool, ReferencesMustNameTheSameJoints)
{
    host::TrainingOptions options = cmuOptions();
    options.referenceJoints = {"Head"};
    options.references = {Eigen::Quaterniond::Identity()};
    const std::string error =
        errorOf([&] { host::accumulatePostureData({test::dataPath("cmu/131_02.bvh")}, options); });
    EXPECT_EQ(error.rfind("the references name the posture joints Head but ", 0), 0u) << error;
}

TEST(TrainTool, SplitListsResolveAgainstTheDataFolder)
{
    const std::string dir = test::makeTempDir("train-list");
    const std::string list = test::writeFile(dir + "/list.txt", "# a comment\n\n131_02.bvh  # walk\n 131_03.bvh\n");
    EXPECT_EQ(host::readSplitList(list, test::dataPath("cmu")),
              (std::vector<std::string>{test::dataPath("cmu") + "/131_02.bvh", test::dataPath("cmu") + "/131_03.bvh"}));
    const std::string missing = test::writeFile(dir + "/missing.txt", "131_02.bvh\n131_09.bvh\n");
    EXPECT_EQ(errorOf([&] { host::readSplitList(missing, test::dataPath("cmu")); }),
              missing + ":2: " + test::dataPath("cmu") + "/131_09.bvh does not exist");
    const std::string twice = test::writeFile(dir + "/twice.txt", "131_02.bvh\n131_02.bvh\n");
    EXPECT_EQ(errorOf([&] { host::readSplitList(twice, test::dataPath("cmu")); }),
              twice + ":2: 131_02.bvh is listed twice");
}

TEST(TrainTool, TheShippedSplitsListExistingFiles)
{
    EXPECT_EQ(host::readSplitList(test::dataPath("split/cmu-train.txt"), test::dataPath("cmu")).size(), 2u);
    EXPECT_EQ(host::readSplitList(test::dataPath("split/cmu-test.txt"), test::dataPath("cmu")).size(), 1u);
    const std::string bandai = test::sharedDataPath("mocap/bandai-1");
    if (bandai.empty()) GTEST_SKIP() << "../shared/data/mocap/bandai-1 is absent";
    const std::vector<std::string> train = host::readSplitList(test::dataPath("split/bandai-train.txt"), bandai);
    const std::vector<std::string> testClips = host::readSplitList(test::dataPath("split/bandai-test.txt"), bandai);
    EXPECT_EQ(train.size(), 141u);
    EXPECT_EQ(testClips.size(), 33u);
    for (const auto &t : testClips)
        for (const auto &r : train) ASSERT_NE(t, r);
}

TEST(TrainTool, TheShippedBasesLoadAndTheHeadersAreTheirFiles)
{
    auto cmu = std::make_unique<EigenBasis>(), bandai = std::make_unique<EigenBasis>();
    const Status cmuLoaded = readBasisFile(test::dataPath("basis/cmu.etb").c_str(), *cmu);
    ASSERT_TRUE(cmuLoaded.isOk()) << cmuLoaded.message();
    const Status bandaiLoaded = readBasisFile(test::dataPath("basis/bandai.etb").c_str(), *bandai);
    ASSERT_TRUE(bandaiLoaded.isOk()) << bandaiLoaded.message();
    EXPECT_EQ(cmu->frameRate(), 30.0);
    EXPECT_EQ(bandai->frameRate(), 30.0);
    EXPECT_EQ(cmu->provenance().files, 2u);
    EXPECT_EQ(bandai->provenance().files, 141u);
    // Each *_basis.hpp is what writeBasisHeader makes of its .etb: they are
    // written together (tools/scripts/train-default-bases.sh).
    const std::string dir = test::makeTempDir("train-header");
    ASSERT_TRUE(writeBasisHeader(*cmu, (dir + "/cmu_basis.hpp").c_str(), "kCmuBasis").isOk());
    EXPECT_TRUE(readBytes(dir + "/cmu_basis.hpp") == readBytes(test::dataPath("basis/cmu_basis.hpp")))
        << "data/basis/cmu_basis.hpp is stale: run tools/scripts/train-default-bases.sh";
    ASSERT_TRUE(writeBasisHeader(*bandai, (dir + "/bandai_basis.hpp").c_str(), "kBandaiBasis").isOk());
    EXPECT_TRUE(readBytes(dir + "/bandai_basis.hpp") == readBytes(test::dataPath("basis/bandai_basis.hpp")))
        << "data/basis/bandai_basis.hpp is stale: run tools/scripts/train-default-bases.sh";
}

TEST(TrainTool, FoldersExpandToTheirSortedBvhFiles)
{
    EXPECT_EQ(host::expandBvhInputs({test::dataPath("cmu")}), cmuFiles());
    EXPECT_EQ(errorOf([] { host::expandBvhInputs({test::dataPath("cmu"), test::dataPath("cmu/131_01.bvh")}); }),
              test::dataPath("cmu/131_01.bvh") + ": is given twice");
}

TEST(TrainTool, MotionlessJointsAreReported)
{
    host::TrainingOptions options;
    options.rate = 30;
    const std::unique_ptr<host::PostureShard> shard =
        host::accumulatePostureData({test::dataPath("cmu/131_02.bvh")}, options);
    EXPECT_EQ(host::motionlessJoints(*shard),
              (std::vector<std::string>{"LHipJoint", "RHipJoint", "LeftCollar", "lhand", "RightCollar", "rhand"}));
}

}  // namespace
}  // namespace eigentrack
