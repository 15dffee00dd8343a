// The eigenbasis: PCA against a known covariance, dynamics against a known
// linear model, shards merged against one pass, and the .etb file against
// every corruption a byte can suffer.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <vector>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/eigen_basis.hpp"
#include "posture_fixtures.hpp"
#include "test_data.hpp"

namespace {

using namespace eigentrack;

constexpr int kM = 9;

struct KnownGaussian {
    Eigen::VectorXd mean = Eigen::VectorXd::LinSpaced(kM, -0.4, 0.4);
    Eigen::VectorXd lambda;
    Eigen::MatrixXd v;

    KnownGaussian()
    {
        lambda.resize(kM);
        lambda << 0.5, 0.2, 0.1, 0.04, 0.02, 0.01, 0.004, 0.002, 0.001;
        std::mt19937 rng(11);
        v = test::randomRotation(kM, rng);
    }
};

std::unique_ptr<PostureStatistics> sampleStatistics(const KnownGaussian &g, int frames, unsigned seed)
{
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    std::mt19937 rng(seed);
    for (int i = 0; i < frames; ++i) statistics->addFrame(test::gaussianSample(g.mean, g.v, g.lambda, rng));
    return statistics;
}

std::vector<std::uint8_t> readAll(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

TEST(EigenBasis, RecoversTheEigenvaluesAndSubspaceOfAKnownCovariance)
{
    const KnownGaussian g;
    const test::ThreeJointModel model = test::threeJointModel();
    auto statistics = sampleStatistics(g, 40000, 1);
    auto basis = test::buildBasis(model, *statistics);
    ASSERT_TRUE(basis);
    ASSERT_EQ(basis->size(), kM);
    for (int j = 0; j < kM; ++j) {
        EXPECT_NEAR(basis->eigenvalues()[j], g.lambda[j], 0.04 * g.lambda[j]) << j;
        // Well-separated eigenvalues: each eigenvector within a few degrees.
        if (j < 3) {
            EXPECT_GT(std::fabs(basis->eigenvectors().col(j).dot(g.v.col(j))), 0.995) << j;
        }
    }
    EXPECT_LT((basis->mean() - g.mean).cwiseAbs().maxCoeff(), 0.02);
    // 0.97 of the total 0.878: λ1..λ5 give 0.86/0.878 = 0.979, λ1..λ4 0.955.
    EXPECT_EQ(basis->kept(), 5);
    EXPECT_NEAR(basis->contribution(5), 0.86 / 0.878, 0.01);
    EXPECT_NEAR(basis->residualVariance(5), (0.01 + 0.004 + 0.002 + 0.001) / 4, 0.001);
}

TEST(EigenBasis, KeepsAFixedNumberOfComponentsWhenAsked)
{
    const KnownGaussian g;
    auto statistics = sampleStatistics(g, 2000, 2);
    BasisOptions options;
    options.components = 3;
    auto basis = test::buildBasis(test::threeJointModel(), *statistics, options);
    ASSERT_TRUE(basis);
    EXPECT_EQ(basis->kept(), 3);
    EXPECT_EQ(basis->contributionRatioTarget(), 0.0);
}

TEST(EigenBasis, LearnsTheLinearDynamicsOfAnAutoregressiveProcess)
{
    // x_t − c = A (x_{t−1} − c) + w with a stable A and w ~ N(0, 0.01 I).
    std::mt19937 rng(5);
    const Eigen::MatrixXd q = test::randomRotation(kM, rng);
    const Eigen::VectorXd rho = Eigen::VectorXd::LinSpaced(kM, 0.95, 0.5);
    const Eigen::MatrixXd a = q * rho.asDiagonal() * q.transpose();
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(kM, 0.2);
    std::normal_distribution<double> normal(0.0, 0.1);
    auto statistics = std::make_unique<PostureStatistics>();
    statistics->reset(kM, 30.0);
    Eigen::VectorXd x = c;
    for (int clip = 0; clip < 20; ++clip) {
        for (int t = 0; t < 2000; ++t) {
            Eigen::VectorXd w(kM);
            for (int i = 0; i < kM; ++i) w[i] = normal(rng);
            x = c + a * (x - c) + w;
            PostureVector p = x;
            statistics->addFrame(p);
        }
        statistics->endClip();
    }
    EXPECT_EQ(statistics->pairs().weight(), 20 * 1999);
    BasisOptions options;
    options.dynamicsRidge = 0.0;
    auto basis = test::buildBasis(test::threeJointModel(), *statistics, options);
    ASSERT_TRUE(basis);
    EXPECT_LT((Eigen::MatrixXd(basis->dynamics()) - a).cwiseAbs().maxCoeff(), 0.03);
    EXPECT_LT((Eigen::MatrixXd(basis->innovation()) - 0.01 * Eigen::MatrixXd::Identity(kM, kM)).cwiseAbs().maxCoeff(),
              0.001);
    EXPECT_DOUBLE_EQ(basis->frameRate(), 30.0);
}

TEST(PostureStatistics, ShardsMergeToTheSingleStream)
{
    const KnownGaussian g;
    std::mt19937 rng(8);
    std::vector<PostureVector> samples;
    for (int i = 0; i < 3000; ++i) samples.push_back(test::gaussianSample(g.mean, g.v, g.lambda, rng));
    auto whole = std::make_unique<PostureStatistics>();
    auto first = std::make_unique<PostureStatistics>();
    auto second = std::make_unique<PostureStatistics>();
    whole->reset(kM, 30.0);
    first->reset(kM, 30.0);
    second->reset(kM, 30.0);
    for (int i = 0; i < 3000; ++i) {
        if (i == 1000) whole->endClip();  // the shard boundary is a clip boundary
        whole->addFrame(samples[i]);
        (i < 1000 ? *first : *second).addFrame(samples[i]);
    }
    ASSERT_TRUE(first->merge(*second));
    EXPECT_EQ(first->frames().weight(), whole->frames().weight());
    EXPECT_EQ(first->pairs().weight(), whole->pairs().weight());
    EXPECT_LT((first->frames().mean() - whole->frames().mean()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((first->frames().scatter() - whole->frames().scatter()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((first->pairs().scatterCross() - whole->pairs().scatterCross()).cwiseAbs().maxCoeff(), 1e-9);
    auto other = std::make_unique<PostureStatistics>();
    other->reset(kM, 120.0);
    EXPECT_STREQ(first->merge(*other).message(),
                 "cannot merge statistics at 120 frames/s into statistics at 30 frames/s");
}

class BasisFile : public ::testing::Test {
protected:
    void SetUp() override
    {
        const KnownGaussian g;
        auto statistics = sampleStatistics(g, 500, 3);
        basis_ = test::buildBasis(test::threeJointModel(), *statistics);
        ASSERT_TRUE(basis_);
        dir_ = test::makeTempDir("basis-file");
        path_ = dir_ + "/model.etb";
        ASSERT_TRUE(writeBasisFile(*basis_, path_.c_str()));
        bytes_ = readAll(path_);
    }
    std::unique_ptr<EigenBasis> basis_;
    std::string dir_, path_;
    std::vector<std::uint8_t> bytes_;
};

TEST_F(BasisFile, RoundTripsEveryFieldExactlyInFloat64)
{
    auto back = std::make_unique<EigenBasis>();
    ASSERT_TRUE(readBasisFile(path_.c_str(), *back));
    EXPECT_EQ(back->size(), basis_->size());
    EXPECT_EQ(back->kept(), basis_->kept());
    EXPECT_STREQ(back->jointName(2), "Leg");
    EXPECT_EQ(back->signature(), basis_->signature());
    EXPECT_EQ(back->mean(), basis_->mean());
    EXPECT_EQ(back->eigenvalues(), basis_->eigenvalues());
    EXPECT_EQ(back->eigenvectors(), basis_->eigenvectors());
    EXPECT_EQ(back->dynamics(), basis_->dynamics());
    EXPECT_EQ(back->innovation(), basis_->innovation());
    EXPECT_EQ(back->frameRate(), 30.0);
    EXPECT_EQ(back->provenance().frames, 500u);
    EXPECT_STREQ(back->provenance().text, "synthetic test data");
    // The file is as large as its layout says: header 36, names 3×(1+n+1),
    // 2 + 4×3 + 9 + 9 + 3×81 doubles, 8 + 4 + 4 + text, checksum.
    EXPECT_EQ(bytes_.size(), 36u + (2 + 5) + (2 + 4) + (2 + 3) + 8u * (2 + 12 + 9 + 9 + 243) + 16 + 19 + 4);
}

TEST_F(BasisFile, Float32HalvesTheMatricesAndKeepsSevenDigits)
{
    const std::string path = dir_ + "/model32.etb";
    ASSERT_TRUE(writeBasisFile(*basis_, path.c_str(), BasisScalar::Float32));
    auto back = std::make_unique<EigenBasis>();
    ASSERT_TRUE(readBasisFile(path.c_str(), *back));
    EXPECT_LT((back->eigenvectors() - basis_->eigenvectors()).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT(readAll(path).size(), bytes_.size() * 6 / 10);
}

TEST_F(BasisFile, RejectsEverySingleByteCorruption)
{
    auto back = std::make_unique<EigenBasis>();
    for (std::size_t i = 0; i < bytes_.size(); ++i) {
        for (const std::uint8_t flip : {std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF)}) {
            std::vector<std::uint8_t> bad = bytes_;
            bad[i] ^= flip;
            const Status status = parseBasis(bad.data(), bad.size(), "bad.etb", *back);
            ASSERT_FALSE(status) << "byte " << i << " ^ " << int(flip) << " accepted";
            ASSERT_EQ(std::string(status.message()).rfind("bad.etb: byte ", 0), 0u) << status.message();
            ASSERT_EQ(back->size(), 0) << "a rejected file left a basis behind";
        }
    }
}

TEST_F(BasisFile, RejectsTruncationAtEveryLength)
{
    auto back = std::make_unique<EigenBasis>();
    for (std::size_t n = 0; n < bytes_.size(); ++n) {
        const Status status = parseBasis(bytes_.data(), n, "short.etb", *back);
        ASSERT_FALSE(status) << n;
        ASSERT_NE(std::string(status.message()).find("file ends inside"), std::string::npos) << status.message();
    }
    std::vector<std::uint8_t> longer = bytes_;
    longer.push_back(0);
    EXPECT_EQ(std::string(parseBasis(longer.data(), longer.size(), "long.etb", *back).message()),
              "long.etb: byte " + std::to_string(bytes_.size()) + ": data after the checksum");
}

TEST_F(BasisFile, NamesTheFieldThatIsWrong)
{
    auto back = std::make_unique<EigenBasis>();
    std::vector<std::uint8_t> bad = bytes_;
    bad[0] = 'X';
    EXPECT_STREQ(parseBasis(bad.data(), bad.size(), "m.etb", *back).message(),
                 "m.etb: byte 0: not an eigentrack basis file (magic is not \"ETBASIS\")");
    bad = bytes_;
    bad[8] = 2;
    EXPECT_STREQ(parseBasis(bad.data(), bad.size(), "m.etb", *back).message(),
                 "m.etb: byte 8: format version 2 (this build reads version 1)");
    bad = bytes_;
    std::swap(bad[12], bad[15]);
    EXPECT_STREQ(parseBasis(bad.data(), bad.size(), "m.etb", *back).message(),
                 "m.etb: byte 12: byte-order mark 0x04020301 (expected 0x01020304)");
    bad = bytes_;
    bad[20] = 200;
    EXPECT_STREQ(parseBasis(bad.data(), bad.size(), "m.etb", *back).message(),
                 "m.etb: byte 20: m = 200 (a multiple of 3, at most kMaxPostureParams = 90)");
    bad = bytes_;
    bad[37] = 'Z';  // first letter of "Spine": the signature no longer matches
    EXPECT_EQ(std::string(parseBasis(bad.data(), bad.size(), "m.etb", *back).message())
                  .rfind("m.etb: byte 32: skeleton signature", 0),
              0u);
    bad = bytes_;
    bad[bad.size() - 1] ^= 0x10;
    EXPECT_EQ(std::string(parseBasis(bad.data(), bad.size(), "m.etb", *back).message())
                  .rfind("m.etb: byte " + std::to_string(bytes_.size() - 4) + ": checksum", 0),
              0u);
    EXPECT_EQ(std::string(readBasisFile((dir_ + "/absent.etb").c_str(), *back).message()),
              dir_ + "/absent.etb: cannot open: No such file or directory");
}

TEST_F(BasisFile, FitsOnlyASkeletonWithItsJoints)
{
    BvhReader reader;
    ASSERT_TRUE(reader.open(test::dataPath("cmu/131_01.bvh").c_str()));
    Expected<PostureLayout> layout = basis_->layoutFor(reader.skeleton());
    ASSERT_FALSE(layout);
    EXPECT_STREQ(layout.status().message(), "basis does not fit this skeleton: skeleton has no joint 'Spine'");
    EXPECT_TRUE(basis_->layoutFor(test::threeJointModel().skeleton));
}

TEST(LinearDynamics, RecoversTheModelFromItsPairMoments)
{
    // The moments of x_t − c = A (x_{t−1} − c) + w at stationarity S:
    // cov(x_{t−1}) = S, cov(x_t, x_{t−1}) = A S, cov(x_t) = A S Aᵀ + Q.
    std::mt19937 rng(4);
    const Eigen::MatrixXd r = test::randomRotation(6, rng);
    const PostureMatrix a = 0.9 * r;
    const PostureMatrix s = Eigen::VectorXd::LinSpaced(6, 1.0, 0.2).asDiagonal();
    const PostureMatrix q = Eigen::VectorXd::LinSpaced(6, 0.1, 0.05).asDiagonal();
    const PostureMatrix cross = a * s;
    const PostureMatrix now = a * s * a.transpose() + q;
    PostureMatrix before = s, dynamics, innovation;
    ASSERT_TRUE(fitLinearDynamics(now, cross, before, 0.0, dynamics, innovation));
    EXPECT_LT((dynamics - a).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((innovation - q).cwiseAbs().maxCoeff(), 1e-12);
    PostureMatrix singular = PostureMatrix::Zero(6, 6);
    EXPECT_STREQ(fitLinearDynamics(now, cross, singular, 0.0, dynamics, innovation).message(),
                 "dynamics: the covariance of the previous frames is singular");
}

TEST(Crc32, MatchesTheIeeeCheckValue)
{
    EXPECT_EQ(crc32Update(0, "123456789", 9), 0xCBF43926u);
    EXPECT_EQ(crc32Update(crc32Update(0, "1234", 4), "56789", 5), 0xCBF43926u);
}

}  // namespace
