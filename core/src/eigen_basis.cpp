#include "eigentrack/eigen_basis.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>

#include "eigentrack/basis_file.hpp"

namespace eigentrack {

namespace {

// Eigenvalues may come out a rounding error below zero or out of order.
constexpr double kEigenvalueTolerance = 1e-9;

int keptFor(const PostureVector &eigenvalues, const BasisOptions &options)
{
    const int m = static_cast<int>(eigenvalues.size());
    if (options.components > 0) return options.components < m ? options.components : m;
    const double total = eigenvalues.sum();
    if (total <= 0.0) return 1;
    double sum = 0.0;
    for (int l = 1; l <= m; ++l) {
        sum += eigenvalues[l - 1];
        if (sum >= options.contributionRatio * total) return l;
    }
    return m;
}

}  // namespace

void EigenBasis::clear()
{
    size_ = 0;
    kept_ = 0;
    for (auto &name : jointNames_) name[0] = '\0';
    for (auto &q : references_) q = Eigen::Quaterniond::Identity();
    mean_.resize(0);
    eigenvalues_.resize(0);
    eigenvectors_.resize(0, 0);
    dynamics_.resize(0, 0);
    innovation_.resize(0, 0);
    contributionRatio_ = 0.0;
    frameRate_ = 0.0;
    provenance_.frames = 0;
    provenance_.files = 0;
    provenance_.text[0] = '\0';
}

Status EigenBasis::setJoints(const char *const *names, int count)
{
    for (int i = 0; i < count; ++i) {
        const std::size_t length = std::strlen(names[i]);
        if (length == 0 || length >= static_cast<std::size_t>(kMaxJointNameLength))
            return Status::error(EINVAL, "posture joint %d: name of %zu bytes (1..%d)", i, length,
                                 kMaxJointNameLength - 1);
        std::memcpy(jointNames_[i], names[i], length + 1);
    }
    return Status::ok();
}

Status EigenBasis::build(const PostureStatistics &statistics, const Skeleton &skeleton, const PostureLayout &layout,
                         const BasisOptions &options, const BasisProvenance &provenance, EigenBasis &out)
{
    const int m = layout.size();
    if (statistics.postureSize() != m)
        return Status::error(EINVAL, "statistics of %d parameters for a layout of %d", statistics.postureSize(), m);
    if (statistics.frames().weight() < 2.0)
        return Status::error(EINVAL, "%g training frames: at least 2 are needed", statistics.frames().weight());
    if (!(options.contributionRatio > 0.0 && options.contributionRatio <= 1.0) && options.components <= 0)
        return Status::error(EINVAL, "contribution ratio %g is not in (0, 1]", options.contributionRatio);
    if (!(statistics.frameRate() > 0.0))
        return Status::error(EINVAL, "training frame rate %g is not positive", statistics.frameRate());

    out.clear();
    out.size_ = m;
    const char *names[kMaxPostureJoints];
    for (int i = 0; i < layout.jointCount(); ++i) {
        names[i] = skeleton.joint(layout.joint(i)).name;
        out.references_[i] = layout.reference(i);
    }
    ET_TRY(out.setJoints(names, layout.jointCount()));

    out.mean_ = statistics.frames().mean();
    PostureMatrix covariance;
    statistics.frames().covariance(covariance);
    Eigen::SelfAdjointEigenSolver<PostureMatrix> solver(covariance);
    if (solver.info() != Eigen::Success) return Status::error(EDOM, "eigen-decomposition of the covariance failed");
    out.eigenvalues_.resize(m);
    out.eigenvectors_.resize(m, m);
    for (int j = 0; j < m; ++j) {
        // Decreasing order, and a sign that makes the largest entry positive
        // so that the same data always gives the same file.
        const int source = m - 1 - j;
        out.eigenvalues_[j] = solver.eigenvalues()[source] > 0.0 ? solver.eigenvalues()[source] : 0.0;
        Eigen::Index largest = 0;
        solver.eigenvectors().col(source).cwiseAbs().maxCoeff(&largest);
        const double sign = solver.eigenvectors()(largest, source) < 0.0 ? -1.0 : 1.0;
        out.eigenvectors_.col(j) = sign * solver.eigenvectors().col(source);
    }
    out.kept_ = keptFor(out.eigenvalues_, options);
    out.contributionRatio_ = options.components > 0 ? 0.0 : options.contributionRatio;
    out.frameRate_ = statistics.frameRate();
    out.provenance_ = provenance;

    // Dynamics: least squares of x_t on x_{t-1} over the training pairs,
    // with a small ridge; Q is the covariance of what that leaves.
    out.dynamics_.setZero(m, m);
    out.innovation_ = covariance;
    const PairAccumulator &pairs = statistics.pairs();
    if (pairs.weight() >= 2.0) {
        const double n = pairs.weight();
        const PostureMatrix now = pairs.scatterNow() / n;
        const PostureMatrix cross = pairs.scatterCross() / n;  // cov(x_t, x_{t-1})
        PostureMatrix before = pairs.scatterBefore() / n;
        const double ridge = options.dynamicsRidge * before.diagonal().mean();
        ET_TRY(fitLinearDynamics(now, cross, before, ridge > 0.0 ? ridge : 1e-12, out.dynamics_, out.innovation_));
    }
    return out.validate("trained basis");
}

Status fitLinearDynamics(const PostureMatrix &now, const PostureMatrix &cross, PostureMatrix &before, double ridge,
                         PostureMatrix &dynamics, PostureMatrix &innovation)
{
    before.diagonal().array() += ridge;
    Eigen::LDLT<PostureMatrix> factor(before);
    if (factor.info() != Eigen::Success || !(factor.vectorD().minCoeff() > 0.0))
        return Status::error(EDOM, "dynamics: the covariance of the previous frames is singular");
    // A = cross · before⁻¹  ⇔  before · Aᵀ = crossᵀ (before is symmetric).
    dynamics.noalias() = factor.solve(cross.transpose()).transpose();
    // Q = now − C·Aᵀ − A·Cᵀ + A·B·Aᵀ, which with A·B = C is now − A·Cᵀ.
    innovation = now;
    innovation.noalias() -= dynamics * cross.transpose();
    // Keep Q symmetric against rounding (computed into `before`, no longer needed).
    before = 0.5 * (innovation + innovation.transpose());
    innovation = before;
    return Status::ok();
}

Status EigenBasis::fromTables(const BasisTables &t, EigenBasis &out)
{
    if (t.size <= 0 || t.size > kMaxPostureParams || t.size % 3 != 0 || t.jointCount * 3 != t.size)
        return Status::error(EINVAL, "compiled-in basis: %d parameters over %d joints (multiple of 3, at most %d)",
                             t.size, t.jointCount, kMaxPostureParams);
    out.clear();
    const int m = t.size;
    out.size_ = m;
    out.kept_ = t.kept;
    ET_TRY(out.setJoints(t.jointNames, t.jointCount));
    for (int i = 0; i < t.jointCount; ++i) {
        const double *q = t.references + 4 * i;
        out.references_[i] = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    }
    out.mean_ = Eigen::Map<const Eigen::VectorXd>(t.mean, m);
    out.eigenvalues_ = Eigen::Map<const Eigen::VectorXd>(t.eigenvalues, m);
    out.eigenvectors_ = Eigen::Map<const Eigen::MatrixXd>(t.eigenvectors, m, m);
    out.dynamics_ = Eigen::Map<const Eigen::MatrixXd>(t.dynamics, m, m);
    out.innovation_ = Eigen::Map<const Eigen::MatrixXd>(t.innovation, m, m);
    out.frameRate_ = t.frameRate;
    out.contributionRatio_ = t.contributionRatio;
    out.provenance_.frames = t.frames;
    out.provenance_.files = t.files;
    if (t.provenance) std::strncpy(out.provenance_.text, t.provenance, sizeof out.provenance_.text - 1);
    return out.validate("compiled-in basis");
}

Status EigenBasis::validate(const char *where) const
{
    const int m = size_;
    if (m <= 0 || m > kMaxPostureParams || m % 3 != 0)
        return Status::error(EINVAL, "%s: %d parameters (a multiple of 3, at most kMaxPostureParams = %d)", where, m,
                             kMaxPostureParams);
    if (kept_ < 1 || kept_ > m) return Status::error(EINVAL, "%s: l = %d is not in 1..%d", where, kept_, m);
    for (int i = 0; i < jointCount(); ++i) {
        const double norm = references_[i].norm();
        if (!std::isfinite(norm) || std::fabs(norm - 1.0) > 1e-4)
            return Status::error(EINVAL, "%s: reference rotation of joint '%s' is not a unit quaternion", where,
                                 jointNames_[i]);
    }
    if (!mean_.allFinite() || !eigenvalues_.allFinite() || !eigenvectors_.allFinite() || !dynamics_.allFinite() ||
        !innovation_.allFinite())
        return Status::error(EINVAL, "%s: non-finite values", where);
    const double scale = eigenvalues_.size() ? eigenvalues_[0] : 0.0;
    for (int j = 0; j < m; ++j) {
        if (eigenvalues_[j] < -kEigenvalueTolerance * scale)
            return Status::error(EINVAL, "%s: eigenvalue %d is negative (%g)", where, j, eigenvalues_[j]);
        if (j > 0 && eigenvalues_[j] > eigenvalues_[j - 1] + 1e-6 * scale + 1e-15)
            return Status::error(EINVAL, "%s: eigenvalues are not in decreasing order at %d", where, j);
    }
    // Float32 files carry about 7 digits.
    const double orthonormality = (eigenvectors_.transpose() * eigenvectors_ -
                                   PostureMatrix::Identity(m, m)).cwiseAbs().maxCoeff();
    if (orthonormality > 1e-4)
        return Status::error(EINVAL, "%s: eigenvectors are not orthonormal (|VᵀV − I| = %g)", where, orthonormality);
    if ((innovation_ - innovation_.transpose()).cwiseAbs().maxCoeff() > 1e-6 * (1.0 + innovation_.cwiseAbs().maxCoeff()))
        return Status::error(EINVAL, "%s: innovation covariance is not symmetric", where);
    if (!(frameRate_ > 0.0 && frameRate_ < 10000.0))
        return Status::error(EINVAL, "%s: frame rate %g is not in (0, 10000)", where, frameRate_);
    return Status::ok();
}

double EigenBasis::contribution(int l) const
{
    const double total = eigenvalues_.sum();
    if (total <= 0.0) return 1.0;
    return eigenvalues_.head(l < size_ ? l : size_).sum() / total;
}

double EigenBasis::residualVariance(int l) const
{
    if (l >= size_) return 0.0;
    return eigenvalues_.tail(size_ - l).mean();
}

void EigenBasis::covariance(PostureMatrix &out) const
{
    out.noalias() = eigenvectors_ * eigenvalues_.asDiagonal() * eigenvectors_.transpose();
}

std::uint32_t EigenBasis::signature() const
{
    std::uint32_t crc = 0;
    for (int i = 0; i < jointCount(); ++i) crc = crc32Update(crc, jointNames_[i], std::strlen(jointNames_[i]) + 1);
    return crc;
}

Expected<PostureLayout> EigenBasis::layoutFor(const Skeleton &skeleton) const
{
    const char *names[kMaxPostureJoints];
    for (int i = 0; i < jointCount(); ++i) names[i] = jointNames_[i];
    Expected<PostureLayout> layout = PostureLayout::fromNames(skeleton, names, jointCount());
    if (!layout) {
        return Status::error(layout.status().code() ? -layout.status().code() : EINVAL,
                             "basis does not fit this skeleton: %s", layout.status().message());
    }
    for (int i = 0; i < jointCount(); ++i) layout->setReference(i, references_[i]);
    return layout;
}

}  // namespace eigentrack
