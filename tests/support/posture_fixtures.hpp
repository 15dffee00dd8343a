#pragma once
// Small posture models with known statistics, for the eigenbasis and
// completion tests: a three-joint skeleton (m = 9) and Gaussian or linear
// dynamical data drawn with a fixed seed.

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>

#include "eigentrack/bvh.hpp"
#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/posture_statistics.hpp"

namespace eigentrack::test {

inline const char kThreeJointBvh[] =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT Neck\n  {\n   OFFSET 0 10 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   End Site\n   {\n    OFFSET 0 5 0\n   }\n  }\n }\n"
    " JOINT Leg\n {\n  OFFSET 3 -2 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n"
    "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";

struct ThreeJointModel {
    Skeleton skeleton;
    PostureLayout layout;
};

inline ThreeJointModel threeJointModel()
{
    BvhReader reader;
    ThreeJointModel model;
    if (!reader.openMemory(kThreeJointBvh, sizeof kThreeJointBvh - 1, "three-joint.bvh")) return model;
    model.skeleton = reader.skeleton();
    const char *names[] = {"Spine", "Neck", "Leg"};
    Expected<PostureLayout> layout = PostureLayout::fromNames(model.skeleton, names, 3);
    if (layout) model.layout = *layout;
    return model;
}

// A random orthonormal basis of R^m.
inline Eigen::MatrixXd randomRotation(int m, std::mt19937 &rng)
{
    std::normal_distribution<double> normal;
    Eigen::MatrixXd g(m, m);
    for (int i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    return qr.householderQ();
}

// Samples x = mean + V·diag(√λ)·n.
inline PostureVector gaussianSample(const Eigen::VectorXd &mean, const Eigen::MatrixXd &v,
                                    const Eigen::VectorXd &lambda, std::mt19937 &rng)
{
    std::normal_distribution<double> normal;
    Eigen::VectorXd n(mean.size());
    for (int i = 0; i < n.size(); ++i) n[i] = normal(rng) * std::sqrt(lambda[i]);
    PostureVector x = mean + v * n;
    return x;
}

inline std::unique_ptr<EigenBasis> buildBasis(const ThreeJointModel &model, const PostureStatistics &statistics,
                                              const BasisOptions &options = {})
{
    auto basis = std::make_unique<EigenBasis>();
    BasisProvenance provenance;
    provenance.frames = static_cast<std::uint64_t>(statistics.frames().weight());
    provenance.files = 1;
    std::snprintf(provenance.text, sizeof provenance.text, "synthetic test data");
    Status status = EigenBasis::build(statistics, model.skeleton, model.layout, options, provenance, *basis);
    if (!status) return nullptr;
    return basis;
}

}  // namespace eigentrack::test
