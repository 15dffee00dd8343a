#pragma once
// The posture eigenbasis: what training learns from motion capture and the
// device completes hidden parameters with.
//
// It holds the mean c and the full eigen-decomposition of the covariance
// (all m eigenpairs by decreasing eigenvalue; the first l are "kept", as the
// paper's contribution ratio chooses), so that the paper's truncated model
// and the full-covariance completions come from one object. For the
// temporal completion it also holds a linear dynamical model learnt from
// consecutive training frames at frameRate():
//   x_t − c = A·(x_{t−1} − c) + w,   w ~ N(0, Q).
// Storage is fixed (kMaxPostureParams); nothing allocates.

#include <Eigen/Core>
#include <cstdint>

#include "eigentrack/capacity.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/posture_statistics.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

struct BasisOptions {
    // l: the smallest number of eigenvectors whose eigenvalues sum to at
    // least this share of the total (the paper's 97%)...
    double contributionRatio = 0.97;
    // ...unless a fixed count is given (> 0).
    int components = 0;
    // Ridge added to the dynamics regression, relative to the mean variance,
    // so that rarely moving parameters do not make it singular.
    double dynamicsRidge = 1e-3;
};

// Where a basis came from; carried in the file for `inspect`.
struct BasisProvenance {
    std::uint64_t frames = 0;
    std::uint32_t files = 0;
    char text[kMaxBasisProvenance] = {};  // free text: inputs, options, date
};

// The arrays of a basis as a C++ header exports them (writeBasisHeader):
// everything EigenBasis::fromTables needs, in the file's order.
struct BasisTables {
    int size;                    // m
    int kept;                    // l
    int jointCount;              // m / 3
    const char *const *jointNames;
    const double *references;    // jointCount × (w, x, y, z)
    const double *mean;          // m
    const double *eigenvalues;   // m
    const double *eigenvectors;  // m × m, column-major (column j = e_j)
    double frameRate;
    const double *dynamics;      // A, m × m column-major
    const double *innovation;    // Q, m × m column-major
    double contributionRatio;    // the ratio l was chosen with (0 if by count)
    std::uint64_t frames;
    std::uint32_t files;
    const char *provenance;
};

// The least-squares linear dynamics x_t − μ = A·(x_{t−1} − μ) + w from the
// covariances of consecutive pairs: now = cov(x_t), cross = cov(x_t, x_{t−1}),
// before = cov(x_{t−1}), to which `ridge` is added in place (a ridge
// regression); A = cross·before⁻¹ and Q = cov(w). One implementation for
// training (EigenBasis::build) and online adaptation (PostureCompleter).
// Fails when before is not positive definite.
Status fitLinearDynamics(const PostureMatrix &now, const PostureMatrix &cross, PostureMatrix &before, double ridge,
                         PostureMatrix &dynamics, PostureMatrix &innovation);

class EigenBasis {
public:
    // Eigen-decomposes the statistics' covariance (SelfAdjointEigenSolver)
    // and fits the dynamics to their frame pairs. layout names the joints
    // (and holds the references the statistics were taken with).
    static Status build(const PostureStatistics &statistics, const Skeleton &skeleton, const PostureLayout &layout,
                        const BasisOptions &options, const BasisProvenance &provenance, EigenBasis &out);
    // Validates and copies exported tables (a compiled-in basis).
    static Status fromTables(const BasisTables &tables, EigenBasis &out);

    int size() const { return size_; }
    int kept() const { return kept_; }
    int jointCount() const { return size_ / 3; }
    const char *jointName(int i) const { return jointNames_[i]; }
    const Eigen::Quaterniond &reference(int i) const { return references_[i]; }

    const PostureVector &mean() const { return mean_; }
    const PostureVector &eigenvalues() const { return eigenvalues_; }
    const PostureMatrix &eigenvectors() const { return eigenvectors_; }
    // Σ of the first l eigenvalues over the total.
    double contribution(int l) const;
    double contributionRatioTarget() const { return contributionRatio_; }
    // Mean of the eigenvalues beyond l: the isotropic residual variance of
    // the probabilistic PCA model with l components.
    double residualVariance(int l) const;
    // The covariance V·Λ·Vᵀ.
    void covariance(PostureMatrix &out) const;

    double frameRate() const { return frameRate_; }
    const PostureMatrix &dynamics() const { return dynamics_; }
    const PostureMatrix &innovation() const { return innovation_; }

    const BasisProvenance &provenance() const { return provenance_; }
    // CRC32 of the joint names in order: the skeleton signature.
    std::uint32_t signature() const;

    // The posture layout of `skeleton` this basis describes: its joints by
    // name, with the basis' references. Fails naming the first joint the
    // skeleton lacks.
    Expected<PostureLayout> layoutFor(const Skeleton &skeleton) const;

    // Back to the empty state (size 0), without a temporary on the stack.
    void clear();

    // Used by the file reader, which validates as it fills.
    friend class BasisFileReader;

private:
    Status setJoints(const char *const *names, int count);
    Status validate(const char *where) const;

    int size_ = 0;
    int kept_ = 0;
    char jointNames_[kMaxPostureJoints][kMaxJointNameLength] = {};
    Eigen::Quaterniond references_[kMaxPostureJoints];
    PostureVector mean_;
    PostureVector eigenvalues_;
    PostureMatrix eigenvectors_;
    double contributionRatio_ = 0.0;
    double frameRate_ = 0.0;
    PostureMatrix dynamics_;
    PostureMatrix innovation_;
    BasisProvenance provenance_;
};

}  // namespace eigentrack
