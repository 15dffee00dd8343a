#include "eigentrack/posture_completion.hpp"

#include <Eigen/QR>
#include <cmath>
#include <cstring>

namespace eigentrack {

namespace {

struct MethodName {
    CompletionMethod method;
    const char *name;
};

constexpr MethodName kMethodNames[] = {
    {CompletionMethod::Mean, "mean"},
    {CompletionMethod::Paper, "paper"},
    {CompletionMethod::LeastSquares, "least-squares"},
    {CompletionMethod::Regularised, "regularised"},
    {CompletionMethod::Temporal, "temporal"},
};

// Keeps factorisations of (near-)singular blocks defined; relative to the
// mean variance, far below any real parameter's spread.
constexpr double kJitter = 1e-9;

int split(const PostureMask &mask, int size, int *observed, int *hidden, int &hiddenCount)
{
    int k = 0;
    hiddenCount = 0;
    for (int i = 0; i < size; ++i) {
        if (mask.observed[i]) observed[k++] = i;
        else hidden[hiddenCount++] = i;
    }
    return k;
}

// wᵀ·G·w: the squared error of blending predictors with weights w, G the
// Gram matrix of their errors.
double blendError(const double (&gram)[3][3], const double (&w)[3])
{
    double e = 0.0;
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) e += w[p] * gram[p][q] * w[q];
    return e;
}

}  // namespace

const char *completionMethodName(CompletionMethod method)
{
    for (const auto &m : kMethodNames)
        if (m.method == method) return m.name;
    return "?";
}

Expected<CompletionMethod> parseCompletionMethod(const char *name)
{
    for (const auto &m : kMethodNames)
        if (!std::strcmp(m.name, name)) return m.method;
    return Status::error(EINVAL, "unknown completion method '%s' (mean, paper, least-squares, regularised, temporal)",
                         name);
}

Status PostureCompleter::configure(const EigenBasis &basis, const CompletionOptions &options)
{
    if (basis.size() <= 0) return Status::error(EINVAL, "completion needs a loaded basis");
    if (options.components < 0 || options.components > basis.size())
        return Status::error(EINVAL, "completion: l = %d is not in 0..%d", options.components, basis.size());
    if (!(options.shrinkage >= 0.0 && options.shrinkage <= 1.0))
        return Status::error(EINVAL, "completion: shrinkage %g is not in [0, 1]", options.shrinkage);
    if (!(options.observationVariance > 0.0))
        return Status::error(EINVAL, "completion: observation variance %g is not positive",
                             options.observationVariance);
    if (!(options.meanReversion >= 0.0 && options.meanReversion <= 1.0))
        return Status::error(EINVAL, "completion: mean reversion %g is not in [0, 1]", options.meanReversion);
    if (options.adaptive && !(options.adaptivePriorFrames > 0.0 && options.adaptiveHalfLifeFrames > 0.0))
        return Status::error(EINVAL, "completion: adaptive prior frames and half-life must be positive");
    if (options.learnDynamics && !(options.dynamicsPriorFrames > 0.0 && options.dynamicsHalfLifeFrames > 0.0))
        return Status::error(EINVAL, "completion: dynamics prior frames and half-life must be positive");
    if (!(options.dynamicsShrinkagePerParameter >= 0.0))
        return Status::error(EINVAL, "completion: dynamics shrinkage per parameter %g is negative",
                             options.dynamicsShrinkagePerParameter);
    if (options.learnBlend &&
        !(options.blendPriorGaps >= 0.0 && options.blendHalfLifeGaps > 0.0 &&
          (options.recentAverageFrames == 0.0 || options.recentAverageFrames >= 1.0)))
        return Status::error(EINVAL, "completion: blend prior gaps must not be negative, the blend half-life must be "
                                     "positive, recent average frames 0 or at least 1");
    basis_ = &basis;
    options_ = options;
    size_ = basis.size();
    kept_ = options.components > 0 ? options.components : basis.kept();
    const double shrinkageWeight = options.dynamicsShrinkagePerParameter * size_;
    const double trainingFrames = static_cast<double>(basis.provenance().frames);
    dynamicsShrinkage_ = shrinkageWeight > 0.0 ? shrinkageWeight / (shrinkageWeight + trainingFrames) : 0.0;
    reset();
    return Status::ok();
}

void PostureCompleter::reset()
{
    haveState_ = false;
    havePreviousFull_ = false;
    for (auto &hidden : wasHidden_) hidden = false;
    for (auto &b : blend_) b = JointBlend{};
    if (!basis_) return;
    personal_.reset(size_);
    personalPairs_.reset(size_);
    mean_ = basis_->mean();
    basis_->covariance(covariance_);
    refreshModel();
}

void PostureCompleter::refreshModel()
{
    if (options_.adaptive && personal_.weight() > 0.0) {
        // The training statistics merged with the person's, the training
        // counting as adaptivePriorFrames frames (Chan's merge formula).
        const double w0 = options_.adaptivePriorFrames;
        const double w1 = personal_.weight();
        const double total = w0 + w1;
        scratchV_ = personal_.mean() - basis_->mean();
        basis_->covariance(covariance_);
        covariance_ = (w0 * covariance_ + personal_.scatter()) / total;
        covariance_.noalias() += (w0 * w1 / (total * total)) * scratchV_ * scratchV_.transpose();
        mean_ = basis_->mean() + (w1 / total) * scratchV_;
    } else {
        mean_ = basis_->mean();
        basis_->covariance(covariance_);
    }
    if (options_.shrinkage > 0.0) {
        const double s = options_.shrinkage;
        scratchW_ = covariance_.diagonal();
        covariance_ *= 1.0 - s;
        covariance_.diagonal() += s * scratchW_;
    }
    refreshDynamics();
    framesSinceRefresh_ = 0;
}

void PostureCompleter::refreshDynamics()
{
    dynamics_ = basis_->dynamics();
    innovation_ = basis_->innovation();
    dynamicsCentre_ = mean_;
    if (options_.learnDynamics && personalPairs_.weight() > 0.0) {
        // The training pairs as the basis' model has them around its mean c
        // (cov(x_{t−1}) = S, cov(x_t, x_{t−1}) = A·S, cov(x_t) = A·S·Aᵀ + Q),
        // counting as dynamicsPriorFrames pairs, merged with the person's
        // (Chan's formula) and refitted: the person's own coupling between
        // parts, which the training styles predict poorly.
        const double w0 = options_.dynamicsPriorFrames;
        const double w1 = personalPairs_.weight();
        const double total = w0 + w1;
        const double product = w0 * w1 / total;
        PostureMatrix &s = scratchD_;
        PostureMatrix &before = scratchA_;
        PostureMatrix &cross = scratchB_;
        PostureMatrix &now = scratchC_;
        basis_->covariance(s);
        cross.noalias() = basis_->dynamics() * s;
        now.noalias() = cross * basis_->dynamics().transpose();
        now += basis_->innovation();
        PostureVector &shiftNow = scratchV_;
        PostureVector &shiftBefore = scratchW_;
        shiftNow = personalPairs_.meanNow() - basis_->mean();
        shiftBefore = personalPairs_.meanBefore() - basis_->mean();
        before = w0 * s + personalPairs_.scatterBefore();
        before.noalias() += product * shiftBefore * shiftBefore.transpose();
        cross = w0 * cross + personalPairs_.scatterCross();
        cross.noalias() += product * shiftNow * shiftBefore.transpose();
        now = w0 * now + personalPairs_.scatterNow();
        now.noalias() += product * shiftNow * shiftNow.transpose();
        before /= total;
        cross /= total;
        now /= total;
        const double ridge = BasisOptions{}.dynamicsRidge * before.diagonal().mean();
        if (fitLinearDynamics(now, cross, before, ridge > 0.0 ? ridge : 1e-12, dynamics_, innovation_)) {
            dynamicsCentre_ = basis_->mean() + (w1 / total) * shiftNow;
        } else {
            dynamics_ = basis_->dynamics();
            innovation_ = basis_->innovation();
        }
    }
    // Shrink what was learnt towards the correlated random walk's limit,
    // A = I and a diagonal Q, by how little data it was learnt from.
    const double shrink = dynamicsShrinkage_;
    if (shrink > 0.0) {
        scratchW_ = innovation_.diagonal();
        innovation_ *= 1.0 - shrink;
        innovation_.diagonal() += shrink * scratchW_;
    }
    const double r = options_.meanReversion * (1.0 - shrink);
    scratchA_ = r * dynamics_;
    dynamics_ = scratchA_;
    dynamics_.diagonal().array() += 1.0 - r;
    pairsSinceRefresh_ = 0;
}

void PostureCompleter::adapt(const PostureVector &x, const PostureMask &mask)
{
    if (mask.observedCount(size_) != size_) {
        havePreviousFull_ = false;
        return;
    }
    if (options_.adaptive) {
        personal_.decay(std::pow(0.5, 1.0 / options_.adaptiveHalfLifeFrames));
        personal_.add(x);
        ++framesSinceRefresh_;
    }
    if (options_.learnDynamics && options_.method == CompletionMethod::Temporal) {
        if (havePreviousFull_) {
            personalPairs_.decay(std::pow(0.5, 1.0 / options_.dynamicsHalfLifeFrames));
            personalPairs_.add(x, previousFull_);
            ++pairsSinceRefresh_;
        }
        previousFull_ = x;
        havePreviousFull_ = true;
    }
}

Expected<Completion> PostureCompleter::complete(PostureVector &x, const PostureMask &mask, double dt)
{
    if (!basis_) return Status::error(EINVAL, "completion used before configure()");
    if (x.size() != size_)
        return Status::error(EINVAL, "posture of %d parameters for a basis of %d", static_cast<int>(x.size()), size_);
    for (int i = 0; i < size_; ++i)
        if (mask.observed[i] && !std::isfinite(x[i]))
            return Status::error(EINVAL, "observed posture parameter %d is not finite", i);

    adapt(x, mask);
    // Refitting the blended model costs m×m products; once every 30 adapted
    // frames is often enough for statistics that change this slowly. A gap
    // is where the dynamics are used, so its first frame also takes in the
    // pairs seen since the last refit (refitAtGapStart): otherwise a gap
    // after fewer than 30 pairs would use none of them.
    const bool gapStarts = options_.refitAtGapStart && pairsSinceRefresh_ > 0 && mask.observedCount(size_) != size_;
    if (framesSinceRefresh_ >= 30) refreshModel();
    else if (pairsSinceRefresh_ >= 30 || gapStarts) refreshDynamics();

    Completion result;
    switch (options_.method) {
    case CompletionMethod::Mean:
        completeMean(x, mask, result);
        break;
    case CompletionMethod::Paper:
        ET_TRY(completeSubspace(x, mask, true, result));
        break;
    case CompletionMethod::LeastSquares:
        ET_TRY(completeSubspace(x, mask, false, result));
        break;
    case CompletionMethod::Regularised:
        completeRegularised(x, mask, result);
        break;
    case CompletionMethod::Temporal:
        ET_TRY(completeTemporal(x, mask, dt, result));
        break;
    }
    return result;
}

void PostureCompleter::completeMean(PostureVector &x, const PostureMask &mask, Completion &result) const
{
    double variance = 0.0;
    for (int i = 0; i < size_; ++i) {
        if (mask.observed[i]) continue;
        x[i] = mean_[i];
        variance += covariance_(i, i);
        ++result.hidden;
    }
    result.variance = result.hidden ? variance / result.hidden : 0.0;
}

Status PostureCompleter::completeSubspace(PostureVector &x, const PostureMask &mask, bool square, Completion &result)
{
    int h = 0;
    const int k = split(mask, size_, indexObserved_, indexHidden_, h);
    result.hidden = h;
    if (h == 0) return Status::ok();
    const PostureMatrix &e = basis_->eigenvectors();
    const PostureVector &c = basis_->mean();
    int l = kept_;
    if (k < l) l = k;  // fewer equations than coefficients: the k leading eigenvectors
    PostureVector &a = scratchV_;
    a.setZero(l);
    if (l > 0) {
        int rows = k;
        int *selected = indexObserved_;
        int chosen[kMaxPostureParams];
        if (square && k > l) {
            // The paper solves l observed equations. Of the k, take the l whose
            // rows of E_o are the most independent: the first l pivots of a
            // column-pivoted QR of E_oᵀ.
            PostureMatrix &eot = scratchA_;
            eot.resize(l, k);
            for (int r = 0; r < k; ++r) eot.col(r) = e.row(indexObserved_[r]).head(l).transpose();
            Eigen::ColPivHouseholderQR<PostureMatrix> qr(eot);
            for (int r = 0; r < l; ++r) chosen[r] = indexObserved_[qr.colsPermutation().indices()[r]];
            selected = chosen;
            rows = l;
        }
        PostureMatrix &eo = scratchB_;
        eo.resize(rows, l);
        PostureVector &d = scratchW_;
        d.resize(rows);
        for (int r = 0; r < rows; ++r) {
            eo.row(r) = e.row(selected[r]).head(l);
            d[r] = x[selected[r]] - c[selected[r]];
        }
        // The solve as a matrix, a = M·d, so that its error can be predicted.
        PostureMatrix &solver = scratchD_;
        if (square) {
            Eigen::ColPivHouseholderQR<PostureMatrix> qr(eo);
            solver = qr.solve(PostureMatrix::Identity(rows, rows));
        } else {
            PostureMatrix &g = scratchC_;
            g.noalias() = eo.transpose() * eo;
            g.diagonal().array() += kJitter;
            Eigen::LDLT<PostureMatrix> ldlt(g);
            solver = ldlt.solve(eo.transpose());
        }
        a.noalias() = solver * d;
        if (!a.allFinite()) return Status::error(EDOM, "completion: the %s solve is singular", square ? "paper" : "least-squares");
        for (int r = 0; r < h; ++r) {
            const int i = indexHidden_[r];
            x[i] = c[i] + e.row(i).head(l).dot(a);
        }
        // Confidence: the estimate is linear, x̂_h − c_h = W·(x_sel − c_sel)
        // with W = E_h·M, so under the training distribution its error has
        // the variance S_ii − 2·w_i·S_sel,i + w_i·S_sel,sel·w_iᵀ for each
        // hidden i. (The probabilistic-PCA residual σ²(l) this replaces
        // ignored how the solve amplifies what the l components leave out,
        // and predicted a tenth of the measured error.)
        PostureMatrix &sss = scratchA_;
        sss.resize(rows, rows);
        for (int q = 0; q < rows; ++q)
            for (int r = 0; r < rows; ++r) sss(r, q) = covariance_(selected[r], selected[q]);
        PostureVector &w = scratchW_;  // d is spent
        double variance = 0.0;
        for (int r = 0; r < h; ++r) {
            const int i = indexHidden_[r];
            w.noalias() = solver.transpose() * e.row(i).head(l).transpose();
            double cross = 0.0;
            for (int q = 0; q < rows; ++q) cross += w[q] * covariance_(selected[q], i);
            const double v = covariance_(i, i) - 2.0 * cross + w.dot(sss * w);
            variance += v > 0.0 ? v : 0.0;
        }
        result.variance = variance / h;
        return Status::ok();
    }
    // Nothing observed (k = 0, so l = 0): the mean, with the prior variance.
    completeMean(x, mask, result);
    return Status::ok();
}

void PostureCompleter::completeRegularised(PostureVector &x, const PostureMask &mask, Completion &result)
{
    int h = 0;
    const int k = split(mask, size_, indexObserved_, indexHidden_, h);
    result.hidden = h;
    if (h == 0) return;
    if (k == 0) {
        completeMean(x, mask, result);
        return;
    }
    const PostureMatrix &s = covariance_;
    PostureMatrix &soo = scratchA_;
    soo.resize(k, k);
    for (int c = 0; c < k; ++c)
        for (int r = 0; r < k; ++r) soo(r, c) = s(indexObserved_[r], indexObserved_[c]);
    soo.diagonal().array() += kJitter * (s.diagonal().mean() + 1e-12);
    PostureMatrix &soh = scratchB_;
    soh.resize(k, h);
    for (int c = 0; c < h; ++c)
        for (int r = 0; r < k; ++r) soh(r, c) = s(indexObserved_[r], indexHidden_[c]);
    PostureVector &d = scratchV_;
    d.resize(k);
    for (int r = 0; r < k; ++r) d[r] = x[indexObserved_[r]] - mean_[indexObserved_[r]];

    Eigen::LLT<PostureMatrix> llt(soo);
    d = llt.solve(d);                       // S_oo⁻¹ (x_o − c_o)
    PostureMatrix &w = scratchC_;
    w = llt.solve(soh);                     // S_oo⁻¹ S_oh
    double variance = 0.0;
    for (int c = 0; c < h; ++c) {
        const int i = indexHidden_[c];
        x[i] = mean_[i] + soh.col(c).dot(d);
        variance += s(i, i) - soh.col(c).dot(w.col(c));
    }
    result.variance = variance / h;
}

void PostureCompleter::scoreReappearingJoints(const PostureVector &x, const PostureMask &mask)
{
    // A joint seen again after a gap tells how far each prediction of the
    // previous frame (the filter's, hold-last's, the recent average's) was
    // from the truth.
    const double forget = std::pow(0.5, 1.0 / options_.blendHalfLifeGaps);
    for (int j = 0; 3 * j < size_; ++j) {
        bool reappears = false, seen = true;
        for (int i = 3 * j; i < 3 * j + 3; ++i) {
            reappears = reappears || wasHidden_[i];
            seen = seen && mask.observed[i];
        }
        if (!reappears || !seen) continue;
        JointBlend &b = blend_[j];
        b.gaps = forget * b.gaps + 1.0;
        for (auto &row : b.gram)
            for (double &g : row) g *= forget;
        for (int i = 3 * j; i < 3 * j + 3; ++i) {
            const double e[kBlendPredictors] = {lastEstimate_[i] - x[i], lastObserved_[i] - x[i],
                                                lastRecent_[i] - x[i]};
            for (int p = 0; p < kBlendPredictors; ++p)
                for (int q = 0; q < kBlendPredictors; ++q) b.gram[p][q] += e[p] * e[q];
        }
    }
}

void PostureCompleter::blendWeights(int joint, double (&w)[kBlendPredictors]) const
{
    // The convex combination of the predictors with the least squared error
    // over the scored gaps (they are correlated, so the Gram matrix of their
    // errors, not their variances alone), shrunk towards the filter alone by
    // blendPriorGaps gaps' worth of prior. With three predictors the
    // optimum lies on a vertex, an edge or inside the simplex: try each.
    const JointBlend &b = blend_[joint];
    w[0] = 1.0;
    w[1] = w[2] = 0.0;
    if (!(b.gaps > 0.0)) return;
    const int n = options_.recentAverageFrames > 0.0 ? 3 : 2;
    double best = blendError(b.gram, w);
    auto consider = [&](const double (&c)[3]) {
        const double e = blendError(b.gram, c);
        if (e < best) {
            best = e;
            for (int p = 0; p < 3; ++p) w[p] = c[p];
        }
    };
    for (int p = 1; p < n; ++p) {
        double c[3] = {0.0, 0.0, 0.0};
        c[p] = 1.0;
        consider(c);
    }
    for (int p = 0; p < n; ++p)
        for (int q = p + 1; q < n; ++q) {
            const double spread = b.gram[p][p] + b.gram[q][q] - 2.0 * b.gram[p][q];
            if (!(spread > 0.0)) continue;
            const double t = (b.gram[p][p] - b.gram[p][q]) / spread;  // share of q
            if (!(t > 0.0 && t < 1.0)) continue;
            double c[3] = {0.0, 0.0, 0.0};
            c[p] = 1.0 - t;
            c[q] = t;
            consider(c);
        }
    if (n == 3) {
        // Inside: w ∝ G⁻¹·1.
        Eigen::Matrix3d g;
        for (int p = 0; p < 3; ++p)
            for (int q = 0; q < 3; ++q) g(p, q) = b.gram[p][q];
        g.diagonal().array() += 1e-12 * (g.trace() + 1e-300);
        const Eigen::Vector3d u = g.ldlt().solve(Eigen::Vector3d::Ones());
        const double total = u.sum();
        if (u.allFinite() && total > 0.0 && (u.array() > 0.0).all()) {
            const double c[3] = {u[0] / total, u[1] / total, u[2] / total};
            consider(c);
        }
    }
    const double trust = b.gaps / (b.gaps + options_.blendPriorGaps);
    for (int p = 0; p < 3; ++p) w[p] *= trust;
    w[0] += 1.0 - trust;
}

Status PostureCompleter::completeTemporal(PostureVector &x, const PostureMask &mask, double dt, Completion &result)
{
    const int m = size_;
    const PostureMatrix &a = dynamics_;
    const bool starting = !haveState_;
    if (!haveState_) {
        // Start from the (adapted) stationary distribution.
        state_ = mean_;
        stateCovariance_ = covariance_;
        lastObserved_ = mean_;
        lastEstimate_ = mean_;
        lastRecent_ = mean_;
        for (auto &hidden : wasHidden_) hidden = false;
        haveState_ = true;
    } else {
        if (!(dt >= 0.0) || !std::isfinite(dt))
            return Status::error(EINVAL, "temporal completion: frame interval %g s", dt);
        const double steps = dt * basis_->frameRate();
        const long n = std::lround(steps);
        if (std::fabs(steps - static_cast<double>(n)) > 0.1 || n > 1000)
            return Status::error(EINVAL,
                                 "temporal completion: a frame interval of %g s is not a whole number of the basis' "
                                 "1/%g s (train the basis at this rate)",
                                 dt, basis_->frameRate());
        for (long step = 0; step < n; ++step) {
            scratchV_ = state_ - dynamicsCentre_;
            state_.noalias() = dynamicsCentre_ + a * scratchV_;
            scratchA_.noalias() = a * stateCovariance_;
            stateCovariance_.noalias() = scratchA_ * a.transpose();
            stateCovariance_ += innovation_;
        }
    }

    int h = 0;
    const int k = split(mask, size_, indexObserved_, indexHidden_, h);
    if (k > 0) {
        // Kalman update with the observed parameters: K = P_·o (P_oo + R)⁻¹.
        PostureMatrix &soo = scratchA_;
        soo.resize(k, k);
        for (int c = 0; c < k; ++c)
            for (int r = 0; r < k; ++r) soo(r, c) = stateCovariance_(indexObserved_[r], indexObserved_[c]);
        soo.diagonal().array() += options_.observationVariance;
        PostureMatrix &pxo = scratchB_;  // P_·o, m × k
        pxo.resize(m, k);
        for (int c = 0; c < k; ++c) pxo.col(c) = stateCovariance_.col(indexObserved_[c]);
        PostureVector &innovation = scratchV_;
        innovation.resize(k);
        for (int r = 0; r < k; ++r) innovation[r] = x[indexObserved_[r]] - state_[indexObserved_[r]];
        Eigen::LLT<PostureMatrix> llt(soo);
        if (llt.info() != Eigen::Success) return Status::error(EDOM, "temporal completion: singular update");
        PostureMatrix &gainT = scratchC_;  // Kᵀ = (P_oo + R)⁻¹ P_o·, k × m
        gainT = llt.solve(pxo.transpose());
        // K·innovation as dot products: the transposed matrix-vector
        // product's temporary is what the static analyser cannot follow.
        for (int i = 0; i < m; ++i) state_[i] += gainT.col(i).dot(innovation);
        stateCovariance_.noalias() -= gainT.transpose() * pxo.transpose();
        // Keep P symmetric against rounding.
        scratchA_ = 0.5 * (stateCovariance_ + stateCovariance_.transpose());
        stateCovariance_ = scratchA_;
    }
    if (options_.learnBlend) scoreReappearingJoints(x, mask);
    double variance = 0.0;
    // Weights are per joint; the hidden indices come in ascending order, so
    // a joint's three parameters are consecutive.
    double w[kBlendPredictors] = {1.0, 0.0, 0.0};
    int weightsJoint = -1;
    for (int c = 0; c < h; ++c) {
        const int i = indexHidden_[c];
        lastEstimate_[i] = state_[i];
        x[i] = state_[i];
        if (options_.learnBlend) {
            if (i / 3 != weightsJoint) {
                weightsJoint = i / 3;
                blendWeights(weightsJoint, w);
            }
            x[i] = w[0] * state_[i] + w[1] * lastObserved_[i] + w[2] * lastRecent_[i];
        }
        variance += stateCovariance_(i, i);
    }
    const double recentShare = options_.recentAverageFrames > 0.0 ? 1.0 / options_.recentAverageFrames : 1.0;
    for (int r = 0; r < k; ++r) {
        const int i = indexObserved_[r];
        lastRecent_[i] = starting ? x[i] : lastRecent_[i] + recentShare * (x[i] - lastRecent_[i]);
        lastObserved_[i] = x[i];
    }
    for (int i = 0; i < m; ++i) wasHidden_[i] = !mask.observed[i];
    result.hidden = h;
    result.variance = h ? variance / h : 0.0;
    if (!state_.allFinite()) {
        haveState_ = false;
        return Status::error(EDOM, "temporal completion: the filter diverged (non-finite state); it restarts");
    }
    return Status::ok();
}

}  // namespace eigentrack
