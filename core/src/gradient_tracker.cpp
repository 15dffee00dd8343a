#include "eigentrack/gradient_tracker.hpp"

#include "eigentrack/balance.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>

namespace eigentrack {

namespace {

float medianOf(float *values, int n)
{
    if (n <= 0) return 0.0f;
    std::nth_element(values, values + n / 2, values + n);
    return values[n / 2];
}

// The level-0 pixel under the centre of pixel x of a pyramid level:
// round(fromLevel(x, level)) in integers, so no float rounding near a border.
constexpr int levelZeroPixel(int x, int level) { return (x << level) + ((1 << level) >> 1); }

// Refuses a setting outside [lo, hi], NaN included.
Status checkRange(const char *name, double value, double lo, double hi)
{
    if (value >= lo && value <= hi) return Status::ok();
    return Status::error(ERANGE, "tracker %s = %g outside %g..%g", name, value, lo, hi);
}

}  // namespace

int pyramidLevelsFor(int imageWidth)
{
    int levels = 1;
    while (levels < kMaxPyramidLevels && Pyramid::levelExtent(imageWidth, levels - 1) > kCoarsestLevelWidth) ++levels;
    return levels;
}

TrackerConfig TrackerConfig::paper()
{
    TrackerConfig c;
    c.useTexture = false;
    c.temporalTrustSigmas = 0;
    c.useSilhouette = false;
    c.useMotionPrior = false;
    c.useJointLimits = false;
    c.useFloorContact = false;
    c.useExposureCompensation = false;
    c.depthRelease = 0.0f;
    c.groundDepthWeight = 0.0f;
    c.balanceWeight = 0.0f;
    c.reacquireInterval = 0;
    c.reacquirePeriod = 0;
    c.recoverOnLoss = false;
    c.loss = RobustLoss::None;
    return c;
}

Status GradientTracker::configure(const Skeleton &skeleton, const BodyShape &shape, const ParameterLayout &layout,
                                  const Camera &camera, const TrackerConfig &config, const JointLimits *limits)
{
    floorKnown_ = false;
    if (config.levels < 0 || config.levels > kMaxPyramidLevels)
        return Status::error(ERANGE, "tracker levels = %d outside 0..kMaxPyramidLevels = %d (0: from the image width)",
                             config.levels, kMaxPyramidLevels);
    ET_TRY(checkRange("bandPass", config.bandPass, 0.0, 1.0));
    ET_TRY(checkRange("exposureDeadband", config.exposureDeadband, 0.0, 0.5));
    ET_TRY(checkRange("balanceWeight", config.balanceWeight, 0.0, 1000.0));
    ET_TRY(checkRange("balanceDeadZone", config.balanceDeadZone, 0.0, 1.0));
    if (!(config.balanceContactFraction > 0.0f && config.balanceContactFraction <= 0.5f))
        return Status::error(ERANGE, "tracker balanceContactFraction = %g outside (0, 0.5]",
                             static_cast<double>(config.balanceContactFraction));
    if (config.reacquireInterval < 0 || config.reacquireInterval > 1000)
        return Status::error(ERANGE, "tracker reacquireInterval = %d outside 0..1000 (0: off)", config.reacquireInterval);
    ET_TRY(checkRange("overlapMargin", config.overlapMargin, 0.0, 100.0));
    ET_TRY(checkRange("motionPriorWeight", config.motionPriorWeight, 0.0, 1000.0));
    ET_TRY(checkRange("rootRotationPriorWeight", config.rootRotationPriorWeight, 0.0, 1000.0));
    ET_TRY(checkRange("groundMinMeasurements", config.groundMinMeasurements, 1, 2 * kMaxCapsules));
    if (config.reacquirePeriod < 0 || config.reacquirePeriod > 1000)
        return Status::error(ERANGE, "tracker reacquirePeriod = %d outside 0..1000 (0: off)", config.reacquirePeriod);
    ET_TRY(checkRange("reacquireOverlap", config.reacquireOverlap, 0.0, 1.0));
    ET_TRY(checkRange("temporalTrustSigmas", config.temporalTrustSigmas, 0.0, 100.0));
    ET_TRY(checkRange("attractionTipWeight", config.attractionTipWeight, 0.0, 100.0));
    if (!(config.reacquireGain > 0.0f && config.reacquireGain <= 1.0f))
        return Status::error(ERANGE, "tracker reacquireGain = %g outside (0, 1]",
                             static_cast<double>(config.reacquireGain));
    if (config.maxFeatures < 1 || config.maxFeatures > kMaxFeaturePoints)
        return Status::error(ERANGE, "tracker maxFeatures = %d outside 1..kMaxFeaturePoints = %d", config.maxFeatures,
                             kMaxFeaturePoints);
    if (camera.width < 8 || camera.height < 8 || camera.width > kMaxImageWidth || camera.height > kMaxImageHeight)
        return Status::error(ERANGE, "camera image %d x %d outside 8x8..kMaxImageWidth x kMaxImageHeight = %d x %d",
                             camera.width, camera.height, kMaxImageWidth, kMaxImageHeight);
    if (shape.count < 1) return Status::error(EINVAL, "the body shape has no capsules");
    skeleton_ = skeleton;
    shape_ = shape;
    layout_ = layout;
    camera_ = camera;
    config_ = config;
    if (config_.levels == 0) config_.levels = pyramidLevelsFor(camera.width);
    haveLimits_ = limits != nullptr;
    if (limits) limits_ = *limits;

    // The parameters each joint's points depend on, as 3-blocks.
    for (int j = 0; j < skeleton_.jointCount(); ++j) {
        Chain &chain = chains_[j];
        chain.count = 0;
        const int root = layout_.rootJoint();
        if (!skeleton_.isAncestorOrSelf(root, j)) continue;
        if (layout_.translationOffset() >= 0) {
            chain.params[chain.count] = layout_.translationOffset();
            chain.joints[chain.count++] = -1;
        }
        for (int a = j; a >= 0; a = skeleton_.joint(a).parent) {
            if (layout_.isFree(a)) {
                if (chain.count > kMaxChainLength)
                    return Status::error(ERANGE, "joint '%s' has a chain longer than kMaxChainLength = %d",
                                         skeleton_.joint(j).name, kMaxChainLength);
                chain.params[chain.count] = layout_.rotationOffset(a);
                chain.joints[chain.count++] = a;
            }
            if (a == root) break;
        }
    }

    // The trunk: joints that carry three or more limbs (pelvis, spine,
    // chest). Their rows see the body's distance more than a punch or a kick.
    int leaves[kMaxJoints] = {};
    for (int j = skeleton_.jointCount() - 1; j >= 0; --j) {
        if (skeleton_.childCount(j) == 0) ++leaves[j];
        const int parent = skeleton_.joint(j).parent;
        if (parent >= 0) leaves[parent] += leaves[j];
    }
    for (int j = 0; j < kMaxJoints; ++j) trunk_[j] = j < skeleton_.jointCount() && leaves[j] >= 3;
    for (int c = 0; c < shape_.count; ++c) {
        parentCapsule_[c] = -1;
        for (int j = skeleton_.joint(shape_.capsules[c].joint).parent; j >= 0 && parentCapsule_[c] < 0;
             j = skeleton_.joint(j).parent)
            for (int q = 0; q < shape_.count; ++q)
                if (shape_.capsules[q].joint == j) {
                    parentCapsule_[c] = q;
                    break;
                }
    }
    bodyHeight_ = estimateBodyHeight(skeleton_);
    ET_TRY(generateSurfaceSamples(shape_, config_.sampleSpacing * bodyHeight_, samples_, kMaxSurfaceSamples,
                                  sampleCount_));
    ET_TRY(mask_.resize(camera_.width, camera_.height));
    occluderColumns_ = (camera_.width + kOccluderCellPx - 1) / kOccluderCellPx;
    occluderRows_ = (camera_.height + kOccluderCellPx - 1) / kOccluderCellPx;
    return background_.reset(camera_.width, camera_.height);
}

Status GradientTracker::checkFrame(const ImageView<const std::uint8_t> &frame) const
{
    if (frame.empty() || !frame.sameSize(camera_.width, camera_.height))
        return Status::error(EINVAL, "frame of %d x %d does not match the camera's %d x %d", frame.width,
                             frame.height, camera_.width, camera_.height);
    return Status::ok();
}

Status GradientTracker::buildForeground()
{
    // Thresholds follow the measured noise, so that a noisy camera does not
    // turn the background into foreground, and a clean one keeps the
    // antialiased edge pixels on the right side of one half.
    const float sigma = background_.noiseSigma(pyramid_.level(0));
    const float low = std::max(config_.foregroundLow, 3.0f * sigma);
    const float high = low + std::max(config_.foregroundRamp, 3.0f * sigma);
    return foreground_.build(background_, pyramid_.level(0), config_.levels, low, high);
}

Status GradientTracker::initialize(const ImageView<const std::uint8_t> &frame, const Pose &initialPose)
{
    ET_TRY(checkFrame(frame));
    ET_TRY(pyramid_.build(frame, pyramidBuildLevels(), config_.presmoothSigma));
    pose_ = previousPose_ = keyframePose_ = initialPose_ = initialPose;
    previousRootVelocity_.setZero();
    steadyMotion_ = 0;
    depthAsk_ = depthRelease_ = 0;
    groundAsk_ = 0;
    groundActive_ = false;
    frame_ = 0;
    failingFrames_ = 0;
    framesSinceReacquire_ = 0;
    framesSinceFairCheck_ = 0;
    for (int s = 0; s < sampleCount_; ++s) textureValid_[s] = previousValid_[s] = false;
    for (int c = 0; c < kMaxCapsules; ++c) {
        capsuleObserved_[c] = true;
        capsuleStreak_[c] = 0;
    }
    for (int j = 0; j < kMaxJoints; ++j) jointObserved_[j] = true;
    typicalSigmaTexture_ = 0;
    std::memset(occluderCells_, 0, sizeof occluderCells_);
    forwardKinematics(skeleton_, pose_, world_);
    body_.update(shape_, world_, camera_);
    // The floor belongs to the static camera's scene, not to the pose: a
    // re-initialisation after a loss starts from a pose that may be off (a
    // foot lifted, the body misplaced), so it keeps the first measurement.
    if (!floorKnown_) {
        Eigen::Vector3d ends[2 * kMaxCapsules];
        double bottoms[2 * kMaxCapsules];
        const int lowest = placeEndSpheres(shape_, world_, ends, bottoms);
        floorHeight_ = lowest >= 0 ? bottoms[lowest] : 0.0;
        floorKnown_ = true;
        Balance m;
        balanceKnown_ = lowest >= 0 && measureBalance(shape_, world_, camera_, ends, bottoms, floorHeight_,
                                                      config_.balanceContactFraction * bodyHeight_, m);
        balanceOffset_ = balanceKnown_ ? m.offset : 0.0;
    }
    ET_TRY(background_.reset(camera_.width, camera_.height));
    rasterizeBodyMask(body_, 0.0f, mask_.view());
    initialFill_ = measureMask(mask_.view()).fill();
    rasterizeBodyMask(body_, config_.initialBackgroundMarginPx, mask_.view());
    background_.initialize(pyramid_.level(0), mask_.view());
    ET_TRY(buildForeground());
    rememberFrame(true);
    return Status::ok();
}

void GradientTracker::predict(Pose &predicted)
{
    predicted = pose_;
    if (!config_.useMotionPrior || frame_ < 1) return;
    const float g = config_.velocityDamping;
    for (int j = 0; j < skeleton_.jointCount(); ++j) {
        // A joint the image did not see keeps the value its completion gave.
        if (!layout_.isFree(j) || !jointObserved_[j]) continue;
        const Eigen::Vector3d v = logRotation(previousPose_.rotation[j].inverse() * pose_.rotation[j]);
        predicted.rotation[j] = (pose_.rotation[j] * expRotation(g * v)).normalized();
    }
    const int root = layout_.rootJoint();
    if (layout_.translationOffset() >= 0) {
        // A walker's root moves on steadily, at a few percent of the body's
        // height per frame; a standing person's jitters by a fraction of
        // that. Only a displacement that agrees with the one before and is
        // faster than jitter carries on less damped.
        const Eigen::Vector3d velocity = pose_.translation[root] - previousPose_.translation[root];
        const double n0 = previousRootVelocity_.norm(), n1 = velocity.norm();
        const double agreement = n0 > 0 && n1 > 0 ? std::max(0.0, previousRootVelocity_.dot(velocity) / (n0 * n1)) : 0.0;
        const double gate = config_.translationJitter;
        const double speed = gate > 0 ? std::clamp((std::min(n0, n1) / bodyHeight_ - gate) / gate, 0.0, 1.0) : 1.0;
        const double gt = g + (config_.translationDamping - g) * agreement * agreement * speed;
        predicted.translation[root] += gt * velocity;
        // One agreeing pair of displacements is a lunge as often as a walk:
        // only a gate that has stayed open for frames counts as walking.
        steadyMotion_ += config_.steadyMotionRate * (agreement * agreement * speed - steadyMotion_);
    }
}

void GradientTracker::updateVisibility()
{
    const Eigen::Matrix3d &Rc = camera_.R;
    for (int c = 0; c < kMaxCapsules; ++c) facingCount_[c] = visibleCount_[c] = 0;
    for (int s = 0; s < sampleCount_; ++s) {
        const SurfaceSample &sample = samples_[s];
        const RigidTransform &frame = world_.joint[sample.joint];
        const Eigen::Vector3d pc = camera_.toCamera(frame.apply(sample.local.cast<double>()));
        const Eigen::Vector3d n = Rc * (frame.R * sample.normal.cast<double>());
        visible_[s] = false;
        const double dist = pc.norm();
        if (pc.z() <= 1e-6 || -n.dot(pc) < config_.minFacing * dist) continue;
        ++facingCount_[sample.capsule];
        Eigen::Vector2d uv;
        if (!camera_.project(pc, uv) || !camera_.isInside(uv, 2.0)) continue;
        visible_[s] = !body_.isOccluded(pc, sample.capsule);
        visibleCount_[sample.capsule] += visible_[s];
    }
}

void GradientTracker::selectFeatures()
{
    featureCount_ = 0;
    int visibleTotal = 0;
    int perCapsule[kMaxCapsules] = {};
    for (int s = 0; s < sampleCount_; ++s)
        if (visible_[s]) {
            ++perCapsule[samples_[s].capsule];
            ++visibleTotal;
        }
    if (visibleTotal == 0) return;
    // Samples of one capsule are contiguous: pick each capsule's strongest.
    int start = 0;
    int order[kMaxSurfaceSamples];
    while (start < sampleCount_) {
        const int capsule = samples_[start].capsule;
        int end = start;
        while (end < sampleCount_ && samples_[end].capsule == capsule) ++end;
        int n = 0;
        for (int s = start; s < end; ++s)
            if (visible_[s]) order[n++] = s;
        const int quota = std::min(
            n, std::max(config_.minFeaturesPerCapsule,
                        static_cast<int>(std::lround(double(config_.maxFeatures) * perCapsule[capsule] / visibleTotal))));
        const int take = std::min(quota, kMaxFeaturePoints - featureCount_);
        if (take > 0 && take < n)
            std::nth_element(order, order + take, order + n, [this](int a, int b) { return score_[a] > score_[b]; });
        for (int i = 0; i < take; ++i)
            features_[featureCount_++] = Feature{order[i], capsule, samples_[order[i]].joint};
        start = end;
    }
}

float GradientTracker::robustWeight(float r, float sigma) const
{
    const float a = std::fabs(r), t = config_.robustK * sigma;
    switch (config_.loss) {
    case RobustLoss::None:
        return 1.0f;
    case RobustLoss::Huber:
        return a <= t ? 1.0f : t / a;
    case RobustLoss::Tukey: {
        if (a >= t) return 0.0f;
        const float q = 1.0f - (a / t) * (a / t);
        return q * q;
    }
    }
    return 1.0f;
}

void GradientTracker::flushMoments()
{
    for (int t = 0; t < momentJointCount_; ++t) {
        const int joint = momentJoints_[t];
        RowMoments &moments = moments_[joint];
        moments.inUse = false;
        const Chain &chain = chains_[joint];
        // Every row of one joint is g = M·h with the same M (see accumulate),
        // so its share of A is M·S·Mᵀ and of b is M·q.
        Eigen::Matrix<double, 6, 6> S;
        for (int a = 0, k = 0; a < 6; ++a)
            for (int c = a; c < 6; ++c, ++k) S(a, c) = S(c, a) = moments.upper[k];
        const Eigen::Map<const Eigen::Matrix<double, 6, 1>> q(moments.rhs);
        if (trunkMoments_ && trunk_[joint]) {
            trunkInfo_ += S.bottomRightCorner<3, 3>();
            trunkRhs_ += q.tail<3>();
        }
        Eigen::Matrix<double, 3, 6> M[kMaxChainLength + 1];
        Eigen::Matrix<double, 3, 6> MS[kMaxChainLength + 1];
        for (int e = 0; e < chain.count; ++e) {
            M[e].setZero();
            if (chain.joints[e] < 0) {
                const int parent = skeleton_.joint(layout_.rootJoint()).parent;
                if (parent < 0)
                    M[e].rightCols<3>().setIdentity();
                else
                    M[e].rightCols<3>() = world_.joint[parent].R.transpose();
            } else {
                const RigidTransform &f = world_.joint[chain.joints[e]];
                Eigen::Matrix3d originCross;
                originCross << 0, -f.t.z(), f.t.y(), f.t.z(), 0, -f.t.x(), -f.t.y(), f.t.x(), 0;
                M[e].leftCols<3>() = f.R.transpose();
                M[e].rightCols<3>() = -f.R.transpose() * originCross;
            }
            MS[e] = M[e] * S;
            b_.segment<3>(chain.params[e]) += M[e] * q;
        }
        for (int e = 0; e < chain.count; ++e) {
            const int pe = chain.params[e];
            A_.block<3, 3>(pe, pe) += MS[e] * M[e].transpose();
            for (int f = e + 1; f < chain.count; ++f) {
                const int pf = chain.params[f];
                const Eigen::Matrix3d v = MS[e] * M[f].transpose();
                A_.block<3, 3>(pe, pf) += v;
                A_.block<3, 3>(pf, pe) += v.transpose();
            }
        }
    }
    momentJointCount_ = 0;
}

void GradientTracker::accumulate(int joint, const Eigen::Vector3d &p, const Eigen::Vector3d &coupling, float residual,
                                 float weight)
{
    if (chains_[joint].count == 0 || weight <= 0) return;
    RowMoments &moments = moments_[joint];
    if (!moments.inUse) {
        moments.inUse = true;
        std::fill(std::begin(moments.upper), std::end(moments.upper), 0.0);
        std::fill(std::begin(moments.rhs), std::end(moments.rhs), 0.0);
        momentJoints_[momentJointCount_++] = joint;
    }
    // The row of the linearised constraint g·Δθ + r = 0 has, for the
    // rotation block of joint j, R_jᵀ·((p − o_j) × c) = R_jᵀ·(p × c − o_j × c),
    // and for the root translation R_parentᵀ·c. Both are linear in
    // h = (p × c, c), through a matrix that depends on the joint only. So a
    // row costs one 6 × 6 rank-one update, whatever the chain's length.
    const Eigen::Vector3d m = p.cross(coupling);
    const double h[6] = {m.x(), m.y(), m.z(), coupling.x(), coupling.y(), coupling.z()};
    const double w = weight, wr = static_cast<double>(weight) * residual;
    for (int a = 0, k = 0; a < 6; ++a) {
        const double wa = w * h[a];
        moments.rhs[a] -= wr * h[a];
        for (int c = a; c < 6; ++c, ++k) moments.upper[k] += wa * h[c];
    }
}

void GradientTracker::compensateExposure(TrackResult &result)
{
    if (!config_.useExposureCompensation) return;
    // mask_ still holds the last frame's body (rememberFrame), which is
    // what keeps the person out of the ratio.
    const float ratio = background_.exposureRatio(pyramid_.level(0), mask_.view());
    if (!(ratio > 0.0f)) return;
    result.exposure = ratio;
    // A frame of an unchanged exposure measures within ±0.06 % of 1 (sensor
    // noise); scaling it by that would change nothing but the rounding.
    // Beyond the dead band the excess is taken out, so the correction
    // starts continuously.
    const float logRatio = std::log(ratio), band = config_.exposureDeadband;
    const float excess = logRatio > band ? logRatio - band : (logRatio < -band ? logRatio + band : 0.0f);
    if (excess != 0.0f) pyramid_.scale(std::exp(-excess));
}

int GradientTracker::pyramidBuildLevels() const
{
    return config_.levels + (config_.bandPass > 0.0f ? kBandPassLevelOffset : 0);
}

bool GradientTracker::sampleBrightness(int level, const Eigen::Vector2d &uv, float &value, float &gx, float &gy) const
{
    const float u0 = static_cast<float>(uv.x()), v0 = static_cast<float>(uv.y());
    if (config_.bandPass > 0.0f) return pyramid_.sampleBandPass(level, u0, v0, config_.bandPass, value, gx, gy);
    return sampleWithGradient(pyramid_.level(level), Pyramid::toLevel(u0, level), Pyramid::toLevel(v0, level), value,
                              gx, gy);
}

int GradientTracker::buildImageRows(int level, float &sigmaOut)
{
    const double s = 1.0 / (1 << level);
    const Eigen::Matrix3d RcT = camera_.R.transpose();
    int sampled = 0;
    // A limb thinner than a couple of pixels at this level is a blend of
    // body and background there: it says where the background is, not where
    // the limb went.
    bool thick[kMaxCapsules] = {};
    for (int c = 0; c < shape_.count; ++c) {
        Eigen::Vector2d a, b;
        double radiusPx;
        body_.stadium(c, a, b, radiusPx);
        thick[c] = radiusPx * s >= config_.minRadiusPx;
    }
    for (int i = 0; i < featureCount_; ++i) {
        const Feature &f = features_[i];
        sampled_[i] = occluded_[i] = false;
        if (!thick[f.capsule]) continue;
        const Eigen::Vector3d p = world_.joint[f.joint].apply(samples_[f.sample].local.cast<double>());
        const Eigen::Vector3d pc = camera_.toCamera(p);
        Eigen::Vector2d uv;
        if (!camera_.project(pc, uv)) continue;
        float value, gx, gy;
        if (!sampleBrightness(level, uv, value, gx, gy)) continue;
        const Eigen::Matrix<double, 2, 3> Jp = s * camera_.projectionJacobian(pc);
        occluded_[i] = inOccluder(uv.x(), uv.y());
        coupling_[i] = (RcT * (Jp.transpose() * Eigen::Vector2d(gx, gy))).cast<float>();
        pointWorld_[i] = p.cast<float>();
        value_[i] = value;
        sampled_[i] = true;
        ++sampled;
    }
    // Per-capsule gain and bias of the texture memory against this frame.
    for (int c = 0; c < shape_.count; ++c) {
        gain_[c] = 1.0f;
        bias_[c] = 0.0f;
    }
    if (config_.useTexture) {
        double sT[kMaxCapsules] = {}, sI[kMaxCapsules] = {}, sTT[kMaxCapsules] = {}, sTI[kMaxCapsules] = {};
        int n[kMaxCapsules] = {};
        for (int i = 0; i < featureCount_; ++i) {
            if (!sampled_[i] || !textureValid_[features_[i].sample]) continue;
            const int c = features_[i].capsule;
            const double t = texture_[features_[i].sample][level], v = value_[i];
            sT[c] += t, sI[c] += v, sTT[c] += t * t, sTI[c] += t * v, ++n[c];
        }
        for (int c = 0; c < shape_.count; ++c) {
            if (n[c] < 4) continue;
            const double mt = sT[c] / n[c], mi = sI[c] / n[c];
            const double var = sTT[c] / n[c] - mt * mt, cov = sTI[c] / n[c] - mt * mi;
            const double gain = var > 4.0 ? std::clamp(cov / var, 0.6, 1.6) : 1.0;
            gain_[c] = static_cast<float>(gain);
            bias_[c] = static_cast<float>(mi - gain * mt);
        }
    }
    // Residuals and their robust scales.
    int nT = 0, nX = 0;
    for (int i = 0; i < featureCount_; ++i) {
        const int smp = features_[i].sample;
        residualT_[i] = residualX_[i] = NAN;
        if (!sampled_[i]) continue;
        if (config_.useTemporal && previousValid_[smp]) residualT_[i] = value_[i] - previous_[smp][level];
        if (config_.useTexture && textureValid_[smp])
            residualX_[i] = value_[i] - (gain_[features_[i].capsule] * texture_[smp][level] + bias_[features_[i].capsule]);
    }
    for (int i = 0; i < featureCount_; ++i)
        if (!std::isnan(residualT_[i])) scratch_[nT++] = std::fabs(residualT_[i]);
    const float sigmaT = std::max(config_.minSigmaGrey, 1.4826f * medianOf(scratch_, nT));
    for (int i = 0; i < featureCount_; ++i)
        if (!std::isnan(residualX_[i])) scratch_[nX++] = std::fabs(residualX_[i]);
    const float sigmaX = std::max(config_.minSigmaGrey, 1.4826f * medianOf(scratch_, nX));
    sigmaOut = nX > 0 ? sigmaX : sigmaT;

    // One rank-1 update per point: both brightness terms share the row.
    for (int i = 0; i < featureCount_; ++i) {
        if (!sampled_[i]) continue;
        float w = 0, wr = 0;
        if (!std::isnan(residualT_[i])) {
            float wt = config_.temporalWeight * robustWeight(residualT_[i], sigmaT);
            const int smp = features_[i].sample;
            if (config_.useTexture && config_.temporalTrustSigmas > 0 && textureValid_[smp]) {
                const int c = features_[i].capsule;
                const float d = (previous_[smp][level] - (gain_[c] * texture_[smp][level] + bias_[c])) /
                                (config_.temporalTrustSigmas * sigmaX);
                wt /= 1.0f + d * d;
            }
            w += wt;
            wr += wt * residualT_[i];
        }
        if (!std::isnan(residualX_[i])) {
            const float wx = config_.textureWeight * robustWeight(residualX_[i], sigmaX);
            w += wx;
            wr += wx * residualX_[i];
        }
        if (w > 0 && capsuleObserved_[features_[i].capsule] && !occluded_[i])
            accumulate(features_[i].joint, pointWorld_[i].cast<double>(), coupling_[i].cast<double>(), wr / w, w);
    }
    sigmaTexture_ = sigmaX;
    sigmaTemporal_ = sigmaT;
    return sampled;
}

bool GradientTracker::addContourPoint(int level, int capsule, const Eigen::Vector3d &pc, const Eigen::Vector3d &centre)
{
    if (contourCount_ >= kMaxContourPoints) return false;
    Eigen::Vector2d u0, uc;
    if (!camera_.project(pc, u0) || !camera_.project(centre, uc) || !camera_.isInside(u0, 3.0)) return false;
    Eigen::Vector2d n = u0 - uc;  // outward image normal of the silhouette there
    if (n.norm() < 1e-6) return false;
    n.normalize();
    if (body_.isOccluded(pc, capsule) || inOccluder(u0.x(), u0.y())) return false;
    // The edge is a body/background edge only if no capsule lies just outside.
    const Eigen::Vector2d outside = u0 + (2.0 * (1 << level)) * n;
    if (body_.coversPixel(outside.x(), outside.y(), -1)) return false;

    // The silhouette is where the foreground ends: the last crossing from
    // foreground to background along the outward normal. (The nearest
    // crossing would often be a hole where the body's texture happens to
    // match the background behind it.)
    const ImageView<const std::uint8_t> fg = foreground_.level(level);
    const float range = config_.edgeSearchPx, step = 0.5f;
    const float uk = Pyramid::toLevel(static_cast<float>(u0.x()), level);
    const float vk = Pyramid::toLevel(static_cast<float>(u0.y()), level);
    const float nx = static_cast<float>(n.x()), ny = static_cast<float>(n.y());
    // Searched from the outside in, so the first crossing found is the last
    // one, and the search stops there.
    const int steps = static_cast<int>(std::floor(2.0f * range / step + 1e-4f));
    float outer = 0, best = NAN;
    for (int i = steps; i >= 0; --i) {
        const float t = -range + i * step;
        // Unseen background inside the model edge is the body hiding it;
        // outside, it says nothing.
        float f;
        if (!sampleForeground(fg, uk + t * nx, vk + t * ny, f, t <= 0 ? 1.0f : -1.0f)) return false;
        if (i < steps && f >= 0.5f && outer < 0.5f) {
            best = t + step * (f - 0.5f) / std::max(f - outer, 1e-6f);
            break;
        }
        outer = f;
    }
    if (std::isnan(best)) return false;
    const double s = 1.0 / (1 << level);
    const Eigen::Matrix3d RcT = camera_.R.transpose();
    const Eigen::Matrix<double, 2, 3> Jp = s * camera_.projectionJacobian(pc);
    contourWorld_[contourCount_] = (RcT * (pc - camera_.t)).cast<float>();
    contourCoupling_[contourCount_] = (RcT * (Jp.transpose() * n)).cast<float>();
    contourResidual_[contourCount_] = -best;
    contourJoint_[contourCount_] = shape_.capsules[capsule].joint;
    ++contourCount_;
    return true;
}

int GradientTracker::buildContourRows(int level)
{
    contourCount_ = 0;
    if (!config_.useSilhouette) return 0;
    for (int ci = 0; ci < body_.capsuleCount(); ++ci) {
        if (!body_.bounds(ci).inFront || !capsuleObserved_[ci]) continue;
        for (int k = 0; k < config_.contourPerCapsule; ++k) {
            Eigen::Vector3d m, left, right;
            if (!body_.sidePoints(ci, k, config_.contourPerCapsule, m, left, right)) continue;
            addContourPoint(level, ci, left, m);
            addContourPoint(level, ci, right, m);
        }
        // Tips of the two caps (head top, feet, hands): the extreme point
        // along the axis, seen from the camera. They measure length, and so
        // depth, which the sides cannot.
        for (int end = 0; end < 2; ++end) {
            Eigen::Vector3d centre, tip;
            if (body_.capTip(ci, end, centre, tip)) addContourPoint(level, ci, tip, centre);
        }
    }
    float *absResidual = scratch_;
    for (int i = 0; i < contourCount_; ++i) absResidual[i] = std::fabs(contourResidual_[i]);
    const float sigma = std::max(config_.minSigmaEdgePx, 1.4826f * medianOf(absResidual, contourCount_));
    const float scale = config_.silhouetteEquivalentGradient;
    const float weight = config_.silhouetteWeight * scale * scale;
    for (int i = 0; i < contourCount_; ++i)
        accumulate(contourJoint_[i], contourWorld_[i].cast<double>(), contourCoupling_[i].cast<double>(), contourResidual_[i],
                   weight * robustWeight(contourResidual_[i], sigma));
    return contourCount_;
}

int GradientTracker::buildAttractionRows(int level)
{
    if (!config_.useSilhouette || config_.attractionWeight <= 0) return 0;
    // Candidate silhouette points of every visible capsule side, whatever
    // lies next to them: a limb that the model put on top of another part
    // must still be able to reach the foreground it left unexplained.
    struct Candidate {
        Eigen::Vector3d pc;
        Eigen::Vector2f u, n;
        int capsule;
        float sum;
        int count;
        float weight;
        float corridor;  // half-width (level px) of the band along n it draws from; < 0: any
    };
    Candidate candidates[kMaxContourPoints];
    int count = 0;
    const float s = 1.0f / (1 << level);
    // A silhouette point pulls outward along the image normal from `centre`
    // to it. Hidden points too: a limb the model tucked behind another part
    // is exactly the one that must reach the foreground it left.
    const auto addCandidate = [&](int capsule, const Eigen::Vector3d &centre, const Eigen::Vector3d &pc, float weight,
                                  float corridor) {
        Eigen::Vector2d um, u0;
        if (count >= kMaxContourPoints || !camera_.project(centre, um) || !camera_.project(pc, u0) ||
            (u0 - um).norm() < 1e-6)
            return;
        Candidate &c = candidates[count++];
        c.pc = pc;
        c.u = Eigen::Vector2f(Pyramid::toLevel(static_cast<float>(u0.x()), level),
                              Pyramid::toLevel(static_cast<float>(u0.y()), level));
        c.n = (u0 - um).normalized().cast<float>();
        c.capsule = capsule;
        c.sum = 0;
        c.count = 0;
        c.weight = weight;
        c.corridor = corridor;
    };
    for (int ci = 0; ci < body_.capsuleCount() && count < kMaxContourPoints; ++ci) {
        if (!body_.bounds(ci).inFront || !capsuleObserved_[ci]) continue;
        for (int k = 0; k < config_.contourPerCapsule; ++k) {
            Eigen::Vector3d m, left, right;
            if (!body_.sidePoints(ci, k, config_.contourPerCapsule, m, left, right)) continue;
            addCandidate(ci, m, left, 1.0f, -1.0f);
            addCandidate(ci, m, right, 1.0f, -1.0f);
        }
        // The tip of the cap towards the child: a forearm or shin that swung
        // out faster than the prediction leaves foreground beyond its end,
        // along the axis, which no side point faces. It draws only from the
        // limb's own width ahead of it (and a pixel): foreground off to the
        // side of a hand or foot is more often another part or noise, and
        // pulling every extremity outwards makes the body bigger, i.e. nearer.
        Eigen::Vector3d centre, tip;
        if (config_.attractionTipWeight > 0 && body_.capTip(ci, 1, centre, tip)) {
            Eigen::Vector2d a, b;
            double radiusPx;
            body_.stadium(ci, a, b, radiusPx);
            addCandidate(ci, centre, tip, config_.attractionTipWeight, static_cast<float>(radiusPx) * s + 1.0f);
        }
    }
    if (count == 0) return 0;

    // Foreground the model does not cover pulls the nearest silhouette
    // point outward by its distance along that point's normal. Only pixels
    // within range of a candidate can pull, so the scan covers the
    // candidates' bounding box, and each pixel looks only at the candidates
    // binned in the 3 × 3 grid cells around it (a cell is at least the range).
    const ImageView<const std::uint8_t> fg = foreground_.level(level);
    rasterizeBodyMask(body_, 0.0f, ImageView<std::uint8_t>(mask_.view().data, camera_.width, camera_.height));
    const float range = config_.attractionRangePx;
    const int cell = std::max({static_cast<int>(std::ceil(range)), (fg.width + kAttractionGridSide - 1) / kAttractionGridSide,
                               (fg.height + kAttractionGridSide - 1) / kAttractionGridSide, 1});
    const int gridWidth = fg.width / cell + 1, gridHeight = fg.height / cell + 1;
    std::int16_t *cellHead = attractionCellHead_;
    std::int16_t *next = attractionNext_;
    std::fill(cellHead, cellHead + gridWidth * gridHeight, static_cast<std::int16_t>(-1));
    float minX = fg.width, minY = fg.height, maxX = -1, maxY = -1;
    // Prepend in reverse so that every cell lists its candidates in index
    // order: ties then go to the lowest index, as in a plain scan.
    for (int c = count - 1; c >= 0; --c) {
        const Eigen::Vector2f &u = candidates[c].u;
        minX = std::min(minX, u.x());
        minY = std::min(minY, u.y());
        maxX = std::max(maxX, u.x());
        maxY = std::max(maxY, u.y());
        const int gx = std::clamp(static_cast<int>(std::floor(u.x() / cell)), 0, gridWidth - 1);
        const int gy = std::clamp(static_cast<int>(std::floor(u.y() / cell)), 0, gridHeight - 1);
        next[c] = cellHead[gy * gridWidth + gx];
        cellHead[gy * gridWidth + gx] = static_cast<std::int16_t>(c);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(minX - range))),
              x1 = std::min(fg.width - 1, static_cast<int>(std::ceil(maxX + range)));
    const int y0 = std::max(0, static_cast<int>(std::floor(minY - range))),
              y1 = std::min(fg.height - 1, static_cast<int>(std::ceil(maxY + range)));
    for (int y = y0; y <= y1; ++y) {
        const std::uint8_t *row = fg.row(y);
        const int my = std::min(levelZeroPixel(y, level), camera_.height - 1);
        const int gy = std::min(y / cell, gridHeight - 1);
        for (int x = x0; x <= x1; ++x) {
            if (row[x] == kForegroundUnknown || row[x] < kForegroundOne / 2) continue;
            // Coverage from the level-0 mask at this pixel's centre.
            const int mx = std::min(levelZeroPixel(x, level), camera_.width - 1);
            if (mask_.at(mx, my) || inOccluder(mx, my)) continue;
            const int gx = std::min(x / cell, gridWidth - 1);
            int best = -1;
            float bestDistance = range;
            for (int cy = std::max(gy - 1, 0); cy <= std::min(gy + 1, gridHeight - 1); ++cy) {
                for (int cx = std::max(gx - 1, 0); cx <= std::min(gx + 1, gridWidth - 1); ++cx) {
                    for (int c = cellHead[cy * gridWidth + cx]; c >= 0; c = next[c]) {
                        const float dx = x - candidates[c].u.x(), dy = y - candidates[c].u.y();
                        // Only points whose outward normal faces the pixel.
                        const float along = dx * candidates[c].n.x() + dy * candidates[c].n.y();
                        if (along <= 0) continue;
                        if (candidates[c].corridor >= 0 &&
                            std::fabs(dx * candidates[c].n.y() - dy * candidates[c].n.x()) > candidates[c].corridor)
                            continue;
                        const float distance = std::sqrt(dx * dx + dy * dy);
                        if (distance < bestDistance || (distance == bestDistance && best >= 0 && c < best)) {
                            bestDistance = distance;
                            best = c;
                        }
                    }
                }
            }
            if (best < 0) continue;
            const float dx = x - candidates[best].u.x(), dy = y - candidates[best].u.y();
            candidates[best].sum += dx * candidates[best].n.x() + dy * candidates[best].n.y();
            ++candidates[best].count;
        }
    }
    const Eigen::Matrix3d RcT = camera_.R.transpose();
    const float scale = config_.silhouetteEquivalentGradient;
    int rows = 0;
    for (int c = 0; c < count; ++c) {
        const Candidate &cand = candidates[c];
        if (cand.count == 0) continue;
        // The mean outward distance of the unexplained pixels it is nearest
        // to, weighted by how many there are (relative to a limb's width).
        const float distance = cand.sum / cand.count;
        const float weight =
            cand.weight * config_.attractionWeight * scale * scale * std::min(1.0f, cand.count * s * s / 4.0f);
        const Eigen::Matrix<double, 2, 3> Jp = s * camera_.projectionJacobian(cand.pc);
        const Eigen::Vector3d coupling = RcT * (Jp.transpose() * cand.n.cast<double>());
        accumulate(shape_.capsules[cand.capsule].joint, RcT * (cand.pc - camera_.t), coupling, -distance,
                   weight * robustWeight(distance, 2.0f));
        ++rows;
    }
    return rows;
}

int GradientTracker::buildFloorRows(int level, const Eigen::Vector3d *ends, const double *bottoms, int lowest)
{
    if (!config_.useFloorContact || lowest < 0) return 0;
    // The lowest end sphere touches the floor (two-sided); any other end
    // below it is pushed up (one-sided). The height of a sphere's bottom
    // moves with its centre, so the centre carries the row.
    const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    const double s = 1.0 / (1 << level);
    const float scale = config_.silhouetteEquivalentGradient;
    const float weight = config_.floorContactWeight * scale * scale;
    int rows = 0;
    for (int i = 0; i < 2 * shape_.count; ++i) {
        // A segment that is not observed gives no rows, as in the image
        // terms: its joints are the completion's.
        if (bottoms[i] == HUGE_VAL || !capsuleObserved_[i / 2]) continue;
        const double height = bottoms[i] - floorHeight_;
        if (i != lowest && height >= 0) continue;
        const int joint = shape_.capsules[i / 2].joint;
        const Eigen::Vector3d pc = camera_.toCamera(ends[i]);
        if (pc.z() <= 1e-6) continue;
        // Pixels per unit of height at this level, so that the term weighs
        // like the silhouette edges whatever the distance and the units.
        const double pxPerUnit = s * camera_.fx / pc.z();
        const float residual = static_cast<float>(height * pxPerUnit);
        const float sigma = std::max(config_.minSigmaEdgePx,
                                     static_cast<float>(config_.floorContactSigma * bodyHeight_ * pxPerUnit));
        accumulate(joint, ends[i], up * pxPerUnit, residual, weight * robustWeight(residual, sigma));
        ++rows;
    }
    return rows;
}

void GradientTracker::addBalanceRow(int level, const Eigen::Vector3d *ends, const double *bottoms)
{
    // A walker's centre swings ahead of and behind the feet every step, by
    // more than the dead zone: while the root moves steadily, the term
    // lets go (steadyMotion_, the prediction's gate).
    const double standing = 1.0 - std::clamp(steadyMotion_, 0.0, 1.0);
    if (standing <= 0) return;
    Balance m;
    if (!balanceKnown_ ||
        !measureBalance(shape_, world_, camera_, ends, bottoms, floorHeight_,
                        config_.balanceContactFraction * bodyHeight_, m, capsuleObserved_))
        return;
    // Where the person stood in the initial pose is their balance on this
    // model's feet (the capsules' toes reach further than the heels).
    const double offset = m.offset - balanceOffset_;
    const double dead = config_.balanceDeadZone * bodyHeight_;
    if (std::fabs(offset) <= dead) return;
    const Eigen::Vector3d comCamera = camera_.toCamera(m.com);
    if (comCamera.z() <= 1e-6) return;
    // In level-k pixels at the centre's depth, weighed like the floor rows.
    const double pxPerUnit = camera_.fx / comCamera.z() / (1 << level);
    const float residual = static_cast<float>((offset - std::copysign(dead, offset)) * pxPerUnit);
    const float sigma = std::max(config_.minSigmaEdgePx,
                                 static_cast<float>(config_.floorContactSigma * bodyHeight_ * pxPerUnit));
    const float scale = config_.silhouetteEquivalentGradient;
    const double w = standing * config_.balanceWeight * scale * scale * robustWeight(residual, sigma) * pxPerUnit *
                     pxPerUnit;
    // The row couples every joint that moves a capsule, so it goes into A
    // and b directly rather than through a joint's moments.
    PoseVector g;
    balanceGradient(skeleton_, layout_, shape_, world_, ends, m, g);
    A_.noalias() += w * g * g.transpose();
    b_.noalias() -= (w * residual / pxPerUnit) * g;
}

double GradientTracker::coveredEdge(int u, int v) const
{
    // The foreground's lowest pixel v says where the edge is to a pixel; the
    // grey levels say where within it. Each pixel from v down (the
    // presmoothing spreads the edge over two more) mixes the foot's grey
    // with the background's, so its difference from the background is its
    // covered share of the most covered one's, v or v − 1: shading makes a
    // foot's underside darker than the leg above it, so the reference is
    // taken at the edge. The shares add up to how far the body reaches
    // below v − ½. The foreground ramp cannot give this: it saturates
    // before full cover, so its edge would sit up to half a pixel low.
    const ImageView<const float> frame = pyramid_.level(0);
    const ImageView<const std::uint16_t> background = background_.mean();
    if (v < 1 || v + 2 >= frame.height) return -1;
    float difference[4];
    for (int k = 0; k < 4; ++k) {
        const std::uint16_t b = background.row(v - 1 + k)[u];
        if (b == BackgroundModel::kUnseen) return -1;
        difference[k] = frame.row(v - 1 + k)[u] - static_cast<float>(b) / BackgroundModel::kScale;
    }
    float full = difference[1];
    if (difference[0] * difference[1] > 0 && std::fabs(difference[0]) > std::fabs(full)) full = difference[0];
    // Under 6 grey levels of contrast the shares are mostly noise.
    if (std::fabs(full) < 6.0f) return -1;
    double covered = 0;
    for (int k = 1; k < 4; ++k) covered += std::clamp(difference[k] / full, 0.0f, 1.0f);
    return v - 0.5 + covered;
}

bool GradientTracker::groundTarget(const Eigen::Vector3d &end, double bottom, double radiusUnits, Eigen::Vector3d &dir,
                                   double &shift, double &distance) const
{
    const Eigen::Vector3d foot(end.x(), bottom, end.z());
    const Eigen::Vector3d pc = camera_.toCamera(foot);
    Eigen::Vector2d uv;
    if (!camera_.project(pc, uv)) return false;
    const double pxPerUnit = camera_.fy / pc.z();
    // Near the horizon a pixel is a large change of depth: no cue there.
    if (uv.y() - camera_.cy < 0.05 * bodyHeight_ * pxPerUnit) return false;
    const ImageView<const std::uint8_t> fg = foreground_.level(0);
    const int window = std::max(2, static_cast<int>(config_.groundSearchFraction * bodyHeight_ * pxPerUnit));
    const int radius = std::max(1, static_cast<int>(0.5 * radiusUnits * pxPerUnit));
    const int u0 = static_cast<int>(std::lround(uv.x()));
    const int vModel = static_cast<int>(std::lround(uv.y()));
    // The lowest foreground edge in the sphere's columns, with known
    // background under it: unseen pixels could hide more of the body, and an
    // edge on the image's border is the framing, not the foot.
    double best = -1;
    const int inside = vModel - std::max(1, static_cast<int>(radiusUnits * pxPerUnit));
    const int vLow = std::min(vModel + window, fg.height - 1);
    const int vHigh = std::max(vModel - window, 0);
    for (int u = u0 - radius; u <= u0 + radius; ++u) {
        if (u < 0 || u >= fg.width) continue;
        // A column in which the model's foot lies over background is not
        // the foot's: its lowest foreground is another limb's, or nothing.
        if (inside >= 0 && inside < fg.height) {
            const std::uint8_t f = fg.row(inside)[u];
            if (f == kForegroundUnknown || f < kForegroundOne / 2) continue;
        }
        for (int v = vLow; v >= vHigh; --v) {
            const std::uint8_t f = fg.row(v)[u];
            if (f == kForegroundUnknown) break;
            if (f < kForegroundOne / 2) continue;
            if (v == vLow) break;  // foreground down to the window's end
            if (v >= fg.height - 2) break;
            if (fg.row(v + 1)[u] == kForegroundUnknown) break;
            const double edge = coveredEdge(u, v);
            if (edge >= 0) best = std::max(best, edge);
            break;
        }
    }
    if (best < 0) return false;
    // Where the rays through the edge and through the model's foot meet the
    // floor: their distance is the foot's, whatever its height.
    const Eigen::Vector3d centre = camera_.centre();
    const Eigen::Vector3d seen = camera_.rayDirection(uv.x(), best), model = camera_.rayDirection(uv.x(), uv.y());
    if (seen.y() > -1e-6 || model.y() > -1e-6) return false;
    const double lift = floorHeight_ - centre.y();
    const Eigen::Vector3d ground = centre + (lift / seen.y()) * seen, under = centre + (lift / model.y()) * model;
    dir = foot - centre;
    dir.y() = 0;
    distance = dir.norm();
    if (distance < 1e-9) return false;
    dir /= distance;
    shift = (ground - under).dot(dir);
    return true;
}

void GradientTracker::measureGround(const Eigen::Vector3d *ends, const double *bottoms, int lowest)
{
    groundActive_ = false;
    if (config_.groundDepthWeight <= 0 || layout_.translationOffset() < 0 || lowest < 0) return;
    // Every observed end sphere on the floor (only a foot there says where
    // the floor is under it) measures on its own. A whole body too far or
    // too near moves them all one way; a step the model missed moves one
    // foot's edge and not the other's, so only what they all agree on
    // counts: the smallest shift when they agree in sign, none otherwise.
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    double shift = 0, ask = 0;
    int found = 0;
    bool agree = true;
    for (int i = 0; i < 2 * shape_.count; ++i) {
        if (bottoms[i] == HUGE_VAL || !capsuleObserved_[i / 2]) continue;
        if (std::fabs(bottoms[i] - floorHeight_) > config_.groundContactFraction * bodyHeight_) continue;
        Eigen::Vector3d d;
        double s, r;
        if (!groundTarget(ends[i], bottoms[i], shape_.capsules[i / 2].radius, d, s, r)) continue;
        // Positive: the foot is seen nearer than the model has it.
        const double a = -s / r;
        if (found > 0 && a * ask < 0) agree = false;
        if (found == 0 || std::fabs(a) < std::fabs(ask)) {
            dir = d;
            shift = s;
            ask = a;
        }
        ++found;
    }
    if (found == 0) return;
    if (!agree || found < config_.groundMinMeasurements) ask = shift = 0;
    // A foot misplaced sideways finds another limb's edge: a far edge pulls
    // no harder than one at groundMaxShift. Both this cap and the gate
    // below are fractions of the distance: what they stand against is the
    // model's leg being off, which is in millimetres, not pixels.
    const double cap = config_.groundMaxShift;
    if (std::fabs(ask) > cap) {
        shift *= cap / std::fabs(ask);
        ask = std::copysign(cap, ask);
    }
    // One edge is noise; what the ground says again and again is not.
    groundAsk_ += config_.groundAskRate * (ask - groundAsk_);
    const double low = config_.groundAskLow;
    const double open = low > 0 ? std::clamp((std::fabs(groundAsk_) - low) / low, 0.0, 1.0) : 1.0;
    if (open <= 0 || shift == 0) return;
    const int parent = skeleton_.joint(layout_.rootJoint()).parent;
    if (parent >= 0) dir = world_.joint[parent].R.transpose() * dir;
    groundDir_ = dir;
    groundGoal_ = dir.dot(pose_.translation[layout_.rootJoint()]) + open * config_.groundDepthRate * shift;
    groundActive_ = true;
}

void GradientTracker::addGroundRows(double meanInfo)
{
    if (!groundActive_) return;
    const int to = layout_.translationOffset();
    const double w = config_.groundDepthWeight * config_.dampingFloor * meanInfo;
    const double r = groundGoal_ - groundDir_.dot(pose_.translation[layout_.rootJoint()]);
    A_.block<3, 3>(to, to) += w * groundDir_ * groundDir_.transpose();
    b_.segment<3>(to) += w * r * groundDir_;
}

void GradientTracker::addPriorRows(const Pose &predicted)
{
    const int n = layout_.count();
    // Prior strengths are relative to the information the image gave, so
    // that they mean the same at every level and image size.
    double rotInfo = 0, transInfo = 0;
    int rotCount = 0;
    for (int p = 0; p < n; ++p) {
        if (p >= layout_.translationOffset() && p < layout_.translationOffset() + 3 && layout_.translationOffset() >= 0)
            transInfo += A_(p, p);
        else {
            rotInfo += A_(p, p);
            ++rotCount;
        }
    }
    rotInfo = rotCount ? rotInfo / rotCount : 0;
    transInfo /= 3;
    if (rotInfo <= 0) rotInfo = 1;
    if (transInfo <= 0) transInfo = 1;

    if (config_.useMotionPrior) {
        for (int j = 0; j < skeleton_.jointCount(); ++j) {
            const int o = layout_.rotationOffset(j);
            if (o < 0) continue;
            const double w =
                (j == layout_.rootJoint() ? config_.rootRotationPriorWeight : config_.motionPriorWeight) * rotInfo;
            const Eigen::Vector3d d = logRotation(predicted.rotation[j].inverse() * pose_.rotation[j]);
            for (int a = 0; a < 3; ++a) {
                A_(o + a, o + a) += w;
                b_[o + a] -= w * d[a];
            }
        }
        const int to = layout_.translationOffset();
        if (to >= 0) {
            const double wt = config_.motionPriorWeight * transInfo;
            const int root = layout_.rootJoint();
            const Eigen::Vector3d d = pose_.translation[root] - predicted.translation[root];
            for (int a = 0; a < 3; ++a) {
                A_(to + a, to + a) += wt;
                b_[to + a] -= wt * d[a];
            }
        }
    }
    if (prior_ && prior_->weight > 0.0) {
        // −log N(x + Δ; c, P⁻¹) with dx/dω ≈ I: A += w·P, b −= w·P·(x − c).
        const PostureLayout &pl = prior_->layout;
        PostureVector x;
        pl.postureFromPose(pose_, x);
        const PostureVector r = prior_->precision * (x - prior_->mean);
        double w = prior_->weight * rotInfo / std::max(prior_->precision.diagonal().mean(), 1e-12);
        // Outside the radius, the gradient of w/2·(d − radius)²: the
        // Gaussian's scaled by 1 − radius/d (its curvature, like IRLS).
        if (prior_->radius > 0.0) {
            // PosturePrior::distance, with the product r already formed.
            const double distance = std::sqrt(std::max((x - prior_->mean).dot(r), 0.0));
            w *= distance > prior_->radius ? 1.0 - prior_->radius / distance : 0.0;
        }
        for (int i = 0; w > 0.0 && i < pl.jointCount(); ++i) {
            const int oi = layout_.rotationOffset(pl.joint(i));
            if (oi < 0) continue;
            for (int k = 0; k < pl.jointCount(); ++k) {
                const int ok = layout_.rotationOffset(pl.joint(k));
                if (ok < 0) continue;
                A_.block<3, 3>(oi, ok) += w * prior_->precision.block<3, 3>(3 * i, 3 * k);
            }
            b_.segment<3>(oi) -= w * r.segment<3>(3 * i);
        }
    }
    // Joints that are not observed are not solved: nothing in the image
    // constrains them, and a child's rows would move them at random.
    for (int j = 0; j < skeleton_.jointCount(); ++j) {
        const int o = layout_.rotationOffset(j);
        if (o < 0 || jointObserved_[j] || j == layout_.rootJoint()) continue;
        for (int a = 0; a < 3; ++a) A_(o + a, o + a) += 1e4 * rotInfo;
    }
    if (config_.useJointLimits && haveLimits_) {
        const double w = config_.jointLimitWeight * rotInfo;
        for (int j = 0; j < skeleton_.jointCount(); ++j) {
            const int o = layout_.rotationOffset(j);
            if (o < 0 || !limits_.valid[j] || j == layout_.rootJoint()) continue;
            const Eigen::Vector3d x = limits_.coordinates(j, pose_.rotation[j]);
            for (int a = 0; a < 3; ++a) {
                const double excess = x[a] > limits_.high[j][a] ? x[a] - limits_.high[j][a]
                                      : x[a] < limits_.low[j][a] ? x[a] - limits_.low[j][a]
                                                                 : 0.0;
                if (excess == 0.0) continue;
                A_(o + a, o + a) += w;
                b_[o + a] -= w * excess;
            }
        }
    }
}

void GradientTracker::updateDepthAsk()
{
    // The root translation's step along its view ray that the trunk's rows
    // alone ask for, everything else held: a fraction of the distance, so
    // that it means the same at every range.
    const Eigen::Vector3d rc = camera_.toCamera(world_.joint[layout_.rootJoint()].t);
    const double distance = rc.norm();
    if (distance <= 1e-9) return;
    const Eigen::Vector3d ray = camera_.R.transpose() * (rc / distance);
    const double info = ray.dot(trunkInfo_ * ray);
    const double ask = info > 0 ? ray.dot(trunkRhs_) / info / distance : 0.0;
    depthAsk_ += config_.depthAskRate * (ask - depthAsk_);
    const double low = config_.depthAskLow;
    const double open = low > 0 ? std::clamp((std::fabs(depthAsk_) - low) / low, 0.0, 1.0) : 1.0;
    // Once the model follows, the trunk stops asking; a steady motion keeps
    // the release it had.
    depthRelease_ = std::max(open, std::min(steadyMotion_, depthRelease_));
}

void GradientTracker::releaseTranslationFloor(double meanInfo, double translationInfo)
{
    const int to = layout_.translationOffset();
    const double release = std::clamp(static_cast<double>(config_.steadyMotionRelease), 0.0, 1.0) * steadyMotion_;
    const double depthRelease = std::clamp(static_cast<double>(config_.depthRelease), 0.0, 1.0) * depthRelease_;
    if (to < 0 || (release <= 0 && depthRelease <= 0)) return;
    // The image pins the root's direction from the camera and says little
    // about its distance. An isotropic floor then moves a walker on a sphere
    // round the camera: off the optical axis, each step sideways becomes a
    // step away. With the floor released across the axis only, the cheap
    // direction is parallel to the image plane, at constant depth.
    Eigen::Vector3d axis = camera_.R.transpose() * Eigen::Vector3d::UnitZ();
    const int parent = skeleton_.joint(layout_.rootJoint()).parent;
    if (parent >= 0) axis = world_.joint[parent].R.transpose() * axis;
    // Across the axis the floor becomes dampingFloor × the translation's
    // own mean information (of the image rows, before any prior).
    const double excess = config_.dampingFloor * (meanInfo - std::max(translationInfo, 0.0));
    if (excess <= 0) return;
    A_.block<3, 3>(to, to) -= release * excess * (Eigen::Matrix3d::Identity() - axis * axis.transpose());
    A_.block<3, 3>(to, to) -= depthRelease * excess * axis * axis.transpose();
}

void GradientTracker::solveLevel(int level, int iterations, const Pose &predicted, TrackResult &result)
{
    const int n = layout_.count();
    for (int it = 0; it < iterations; ++it) {
        forwardKinematics(skeleton_, pose_, world_);
        body_.update(shape_, world_, camera_);
        A_.setZero(n, n);
        b_.setZero(n);
        float sigma = 0;
        const int points = buildImageRows(level, sigma);
        const int contour = buildContourRows(level) + buildAttractionRows(level);
        // Where the capsules' end spheres are: the floor contact's rows and
        // the ground cue's measurement both start from them (placed only
        // when one of them is on: paper() has neither).
        const bool groundMeasure = level == 0 && it == 0 && config_.groundDepthWeight > 0;
        Eigen::Vector3d ends[2 * kMaxCapsules];
        double bottoms[2 * kMaxCapsules];
        const bool balance = config_.balanceWeight > 0;
        const int lowest = config_.useFloorContact || groundMeasure || balance
                               ? placeEndSpheres(shape_, world_, ends, bottoms)
                               : -1;
        buildFloorRows(level, ends, bottoms, lowest);
        if (groundMeasure) measureGround(ends, bottoms, lowest);
        if (level != 0) groundActive_ = false;
        trunkMoments_ = config_.depthRelease > 0 && level == 0 && it == 0;
        trunkInfo_.setZero();
        trunkRhs_.setZero();
        flushMoments();
        if (balance && lowest >= 0) addBalanceRow(level, ends, bottoms);
        if (trunkMoments_) updateDepthAsk();
        trunkMoments_ = false;
        if (level == 0) {
            result.residualGrey = sigma;
            result.contourPoints = contour;
        }
        if (points + contour < 3) break;
        // Levenberg–Marquardt: λ·diag(A), plus a floor relative to the mean
        // information so that a parameter the image says nothing about
        // (a hidden hand) stays where it is instead of following round-off.
        double meanInfo = 0;
        for (int p = 0; p < n; ++p) meanInfo += A_(p, p);
        meanInfo = std::max(meanInfo / n, 1e-12);
        const int to = layout_.translationOffset();
        const double translationInfo = to >= 0 ? (A_(to, to) + A_(to + 1, to + 1) + A_(to + 2, to + 2)) / 3 : 0.0;
        addPriorRows(predicted);
        for (int p = 0; p < n; ++p) A_(p, p) += config_.damping * A_(p, p) + config_.dampingFloor * meanInfo;
        releaseTranslationFloor(meanInfo, translationInfo);
        addGroundRows(meanInfo);
        PoseVector delta = A_.ldlt().solve(b_);
        if (!delta.allFinite()) break;
        // Trust region: no joint turns, and the body does not move, further
        // than a linearisation can be trusted in one step.
        for (int p = 0; p < n; p += 3) {
            const double norm = delta.segment<3>(p).norm();
            const double limit = (p == layout_.translationOffset()) ? config_.maxTranslationStepFraction * bodyHeight_
                                                                    : config_.maxRotationStep;
            if (norm > limit) delta.segment<3>(p) *= limit / norm;
        }
        applyIncrement(layout_, delta, pose_);
        ++result.iterations;
    }
}

GradientTracker::SilhouetteOverlap GradientTracker::measureOverlap()
{
    rasterizeBodyMask(body_, 0.0f, mask_.view());
    const ImageView<const std::uint8_t> fg = foreground_.level(0);
    const ImageView<const std::uint8_t> mask = mask_.view();
    // Body pixels lie in the capsules' bounding box.
    int x0 = fg.width, x1 = -1, y0 = fg.height, y1 = -1;
    for (int i = 0; i < body_.capsuleCount(); ++i) {
        Eigen::Vector2d a, b;
        double r;
        body_.stadium(i, a, b, r);
        x0 = std::min(x0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)));
        x1 = std::max(x1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)));
        y0 = std::min(y0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)));
        y1 = std::max(y1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)));
    }
    // The foreground is counted in a window around the box, before the box
    // is clipped to the image: a body half out of the frame keeps the
    // margin its size gives it.
    SilhouetteOverlap overlap;
    if (x1 < x0 || y1 < y0) return overlap;
    const double margin = config_.overlapMargin * (y1 - y0 + 1);
    const int wx0 = static_cast<int>(std::clamp(x0 - margin, 0.0, fg.width - 1.0)),
              wx1 = static_cast<int>(std::clamp(x1 + margin, 0.0, fg.width - 1.0)),
              wy0 = static_cast<int>(std::clamp(y0 - margin, 0.0, fg.height - 1.0)),
              wy1 = static_cast<int>(std::clamp(y1 + margin, 0.0, fg.height - 1.0));
    long both = 0, body = 0, foreground = 0;
    for (int y = wy0; y <= wy1; ++y) {
        const std::uint8_t *f = fg.row(y), *m = mask.row(y);
        for (int x = wx0; x <= wx1; ++x) {
            if (f[x] == kForegroundUnknown) continue;
            const bool on = f[x] >= kForegroundOne / 2;
            foreground += on;
            if (m[x] == 0) continue;
            ++body;
            both += on;
        }
    }
    // A body with no known pixel in view fits no person that is.
    if (body == 0) {
        if (foreground_.foregroundPixels() > 0) overlap.person = overlap.image = 0.0f;
        return overlap;
    }
    // Every body pixel lies in the window, so the two differ only in the
    // foreground the union counts.
    overlap.person = static_cast<float>(both) / static_cast<float>(foreground + body - both);
    overlap.image = static_cast<float>(both) / static_cast<float>(foreground_.foregroundPixels() + body - both);
    return overlap;
}

Status GradientTracker::reseed(const Pose &current, const Pose &previous)
{
    // The floor is measured by the first initialize() after configure(),
    // which also fills the pyramid the memories are sampled from.
    if (!floorKnown_) return Status::error(EINVAL, "tracker reseed before the first frame (initialize)");
    for (int j = 0; j < skeleton_.jointCount(); ++j)
        if (!current.translation[j].allFinite() || !current.rotation[j].coeffs().allFinite() ||
            !previous.translation[j].allFinite() || !previous.rotation[j].coeffs().allFinite())
            return Status::error(EINVAL, "tracker reseed: joint %s is not finite", skeleton_.joint(j).name);
    pose_ = current;
    previousPose_ = previous;
    // The motion before `previous` is unknown: the same again, so that a
    // steady walk carries on as it would have.
    const int root = layout_.rootJoint();
    previousRootVelocity_ = current.translation[root] - previous.translation[root];
    forwardKinematics(skeleton_, pose_, world_);
    body_.update(shape_, world_, camera_);
    // The pyramid still holds the last frame.
    rememberBrightness(false);
    return Status::ok();
}

void GradientTracker::rememberFrame(bool keyframe)
{
    rememberBrightness(keyframe);
    if (frame_ > 0) {
        rasterizeBodyMask(body_, config_.backgroundMarginPx, mask_.view());
        background_.update(pyramid_.level(0), mask_.view(), config_.backgroundRate, config_.backgroundStillGrey,
                           config_.backgroundStillFrames);
    }
}

void GradientTracker::rememberBrightness(bool keyframe)
{
    updateVisibility();
    const float rate = config_.textureRefreshRate;
    for (int s = 0; s < sampleCount_; ++s) {
        previousValid_[s] = false;
        // What covers a hidden segment is not the segment: remember nothing.
        if (!visible_[s] || !capsuleObserved_[samples_[s].capsule]) continue;
        const SurfaceSample &sample = samples_[s];
        const Eigen::Vector3d pc = camera_.toCamera(world_.joint[sample.joint].apply(sample.local.cast<double>()));
        Eigen::Vector2d uv;
        camera_.project(pc, uv);
        bool ok = true;
        float values[kMaxPyramidLevels] = {};
        for (int k = 0; k < config_.levels && ok; ++k) {
            float gx = 0, gy = 0;
            ok = sampleBrightness(k, uv, values[k], gx, gy);
            if (k == 0) score_[s] = gx * gx + gy * gy;
        }
        if (!ok) {
            visible_[s] = false;
            continue;
        }
        for (int k = 0; k < config_.levels; ++k) previous_[s][k] = values[k];
        previousValid_[s] = true;
        if (!textureValid_[s]) {
            for (int k = 0; k < config_.levels; ++k) texture_[s][k] = values[k];
            textureValid_[s] = true;
        } else if (keyframe) {
            for (int k = 0; k < config_.levels; ++k) texture_[s][k] += rate * (values[k] - texture_[s][k]);
        }
    }
}

void GradientTracker::assessSegments(TrackResult &result)
{
    int textured[kMaxCapsules] = {}, covered[kMaxCapsules] = {};
    const ImageView<const std::uint8_t> fg = foreground_.level(0);
    const float typical = typicalSigmaTexture_ > 0 ? typicalSigmaTexture_ : sigmaTexture_;
    const float limit = config_.consistentSigmas * std::max(typical, config_.minSigmaGrey);
    // The residuals of the last level-0 iteration, a fraction of a pixel
    // from the final pose.
    for (int i = 0; i < featureCount_; ++i) {
        if (!sampled_[i] || std::isnan(residualX_[i])) continue;
        const int c = features_[i].capsule;
        ++textured[c];
        if (std::fabs(residualX_[i]) <= limit) continue;
        // A mismatch on the background is the tracker's error, not a cover.
        Eigen::Vector2d uv;
        if (!camera_.project(camera_.toCamera(pointWorld_[i].cast<double>()), uv)) continue;
        // lround, not a cast of +0.5: a point half a pixel left of the image
        // must not land on column 0.
        const long x = std::lround(uv.x()), y = std::lround(uv.y());
        if (x < 0 || y < 0 || x >= fg.width || y >= fg.height) continue;
        const std::uint8_t f = fg.at(static_cast<int>(x), static_cast<int>(y));
        if (f == kForegroundUnknown || f < kForegroundOne / 2) continue;
        ++covered[c];
        if (config_.detectOcclusion && config_.occluderMemoryFrames > 0) markOccluder(uv.x(), uv.y());
    }
    // Points the occluder memory excluded count as covered: that is what
    // the memory says they are.
    for (int i = 0; i < featureCount_; ++i)
        if (sampled_[i] && occluded_[i] && !std::isnan(residualX_[i]) &&
            std::fabs(residualX_[i]) <= limit)
            ++covered[features_[i].capsule];
    bool capsuleJudged[kMaxCapsules] = {};
    for (int c = 0; c < shape_.count; ++c) {
        float share = -1.0f;
        capsuleJudged[c] = true;
        const bool outOfSight = visibleCount_[c] < config_.minObservedPoints &&
                                visibleCount_[c] < config_.minVisibleShare * facingCount_[c];
        if (!config_.detectOcclusion) {
            capsuleObserved_[c] = true;
        } else if (outOfSight) {
            // Out of the image or behind the body: a fact of geometry, no
            // need to wait for confirmation.
            capsuleObserved_[c] = false;
            capsuleStreak_[c] = 0;
        } else if (textured[c] >= config_.minObservedPoints) {
            share = static_cast<float>(covered[c]) / static_cast<float>(textured[c]);
            const bool wantsChange = capsuleObserved_[c] ? share > config_.hideAbove : share < config_.showBelow;
            capsuleStreak_[c] = wantsChange ? capsuleStreak_[c] + 1 : 0;
            const int needed = capsuleObserved_[c] ? config_.hideFrames : config_.showFrames;
            if (capsuleStreak_[c] >= needed) {
                capsuleObserved_[c] = !capsuleObserved_[c];
                capsuleStreak_[c] = 0;
            }
        } else {
            capsuleJudged[c] = false;
        }
        result.capsuleCovered[c] = share;
    }
    // Too few textured points to judge (a hand, a foot, or a part back in
    // view with too little remembered texture): the verdict of the nearest
    // capsule above it that was judged. A foot below a covered shin is
    // behind the same panel far more often than not; with nothing judged
    // above it, the geometry is all there is.
    for (int c = 0; c < shape_.count; ++c) {
        if (capsuleJudged[c]) continue;
        int p = parentCapsule_[c];
        while (p >= 0 && !capsuleJudged[p]) p = parentCapsule_[p];
        capsuleObserved_[c] = p < 0 || capsuleObserved_[p];
        capsuleStreak_[c] = 0;
    }
    for (int c = 0; c < shape_.count; ++c) result.capsuleObserved[c] = capsuleObserved_[c];
    // Joints: a joint's rotation shows through every capsule at or below
    // it, so it is observed while any of them is. Only a part that is gone
    // as a whole (a leg behind a panel, an arm out of the frame) is left to
    // the completion; a chest covered by an arm in front of it is still
    // placed by the head and the arms. Joints with no capsule at or below
    // them are not judged (observed). Children come after their parents.
    bool judged[kMaxJoints] = {}, seen[kMaxJoints] = {};
    for (int c = 0; c < shape_.count; ++c) {
        const int j = shape_.capsules[c].joint;
        if (j < 0 || j >= skeleton_.jointCount()) continue;
        judged[j] = true;
        seen[j] = seen[j] || capsuleObserved_[c];
    }
    for (int j = skeleton_.jointCount() - 1; j >= 0; --j) {
        jointObserved_[j] = !judged[j] || seen[j];
        const int parent = skeleton_.joint(j).parent;
        if (parent >= 0 && judged[j]) {
            judged[parent] = true;
            seen[parent] = seen[parent] || seen[j];
        }
    }
    for (int j = 0; j < skeleton_.jointCount(); ++j) result.jointObserved[j] = jointObserved_[j];
}

bool GradientTracker::inOccluder(double u, double v) const
{
    const int cx = static_cast<int>(u) / kOccluderCellPx, cy = static_cast<int>(v) / kOccluderCellPx;
    if (u < 0 || v < 0 || cx >= occluderColumns_ || cy >= occluderRows_) return false;
    return occluderCells_[cy * occluderColumns_ + cx] > 0;
}

void GradientTracker::markOccluder(double u, double v)
{
    const int cx = static_cast<int>(u) / kOccluderCellPx, cy = static_cast<int>(v) / kOccluderCellPx;
    // The cell and its neighbours: an occluder is larger than one point.
    for (int y = std::max(0, cy - 1); y <= std::min(occluderRows_ - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(occluderColumns_ - 1, cx + 1); ++x)
            occluderCells_[y * occluderColumns_ + x] =
                static_cast<std::uint8_t>(std::min(255, config_.occluderMemoryFrames + 1));
}

void GradientTracker::setHiddenRotations(const Pose &completed)
{
    for (int j = 0; j < skeleton_.jointCount(); ++j)
        if (layout_.isFree(j) && !jointObserved_[j] && j != layout_.rootJoint()) pose_.rotation[j] = completed.rotation[j];
    forwardKinematics(skeleton_, pose_, world_);
    body_.update(shape_, world_, camera_);
}

bool GradientTracker::floorPoint(double u, double v, Eigen::Vector3d &point) const
{
    const Eigen::Vector3d centre = camera_.centre();
    const Eigen::Vector3d ray = camera_.rayDirection(u, v);
    if (ray.y() > -1e-6) return false;
    const double along = (floorHeight_ - centre.y()) / ray.y();
    if (along <= 0 || along * ray.norm() > 100.0 * bodyHeight_) return false;
    point = centre + along * ray;
    return true;
}

bool GradientTracker::placeOnBlob(const ForegroundBlob &blob, bool checkHeight, Pose &pose)
{
    const ForegroundBlob body = measureMask(mask_.view());
    if (body.pixels == 0) return false;
    const double centre = body.centre;
    const int top = body.top, bottom = body.bottom;
    const int root = layout_.rootJoint();
    Eigen::Vector3d shift;
    Eigen::Vector3d seen, model;
    // Feet on the floor where the blob's bottom is: that fixes the depth as
    // well. With the feet (the blob's or the model's) out of the image only
    // the top says where the person is, at the depth the body has.
    const int lastRow = mask_.view().height - 1;
    if (blob.bottom < lastRow - 1 && bottom < lastRow - 1 && floorPoint(blob.centre, blob.bottom + 0.5, seen) &&
        floorPoint(centre, bottom + 0.5, model)) {
        // Standing where the blob stands, the body must be about as tall as
        // the blob: a panel on the floor in front of the person is not.
        const double ratio = static_cast<double>(bottom - top + 1) / static_cast<double>(blob.bottom - blob.top + 1);
        if (checkHeight && (ratio < 0.75 || ratio > 1.33)) return false;
        shift = seen - model;
        shift.y() = 0;
    } else {
        const double z = camera_.toCamera(world_.joint[root].t).z();
        if (z <= 0) return false;
        shift = camera_.R.transpose() *
                Eigen::Vector3d(z * (blob.centre - centre) / camera_.fx, z * (blob.top - top) / camera_.fy, 0.0);
    }
    const int parent = skeleton_.joint(root).parent;
    pose.translation[root] += parent < 0 ? shift : Eigen::Vector3d(world_.joint[parent].R.transpose() * shift);
    return true;
}

float GradientTracker::textureResidual()
{
    // This frame's feature points, wherever the body now puts them: the
    // median distance of what they see from the texture remembered for them.
    int n = 0;
    const Eigen::Vector3d eye = camera_.centre();
    for (int i = 0; i < featureCount_; ++i) {
        const int s = features_[i].sample;
        if (!textureValid_[s]) continue;
        const SurfaceSample &sample = samples_[s];
        const Eigen::Vector3d p = world_.joint[sample.joint].apply(sample.local.cast<double>());
        const Eigen::Vector3d normal = world_.joint[sample.joint].R * sample.normal.cast<double>();
        if (normal.dot(p - eye) >= 0) continue;
        Eigen::Vector2d uv;
        if (!camera_.project(camera_.toCamera(p), uv)) continue;
        float value = 0, gx = 0, gy = 0;
        if (!sampleBrightness(0, uv, value, gx, gy)) continue;
        scratch_[n++] = std::fabs(value - texture_[s][0]);
    }
    return n >= 20 ? medianOf(scratch_, n) : -1.0f;
}

GradientTracker::Reacquisition GradientTracker::reacquire()
{
    if (!floorKnown_ || layout_.translationOffset() < 0) return Reacquisition::None;
    const ImageView<const std::uint8_t> fg = foreground_.level(0);
    // A person is at least a tenth of the body's current image height tall
    // in a column, and covers a few percent of its box.
    const int root = layout_.rootJoint(), parent = skeleton_.joint(root).parent;
    const double rootDepth = camera_.toCamera(world_.joint[root].t).z();
    if (rootDepth <= 0) return Reacquisition::None;
    const double heightPx = bodyHeight_ * camera_.fy / rootDepth;
    ForegroundBlob blobs[kMaxReacquireBlobs];
    const int blobCount = findForegroundBlobs(fg, std::max(2, static_cast<int>(0.1 * heightPx)),
                                              std::max(1, static_cast<int>(0.05 * heightPx)),
                                              std::max(20L, static_cast<long>(0.02 * heightPx * heightPx)), blobs,
                                              kMaxReacquireBlobs);
    // mask_ holds the solved body (measureOverlap).
    // A blob that fills its box far more than a standing body fills its own
    // is not a person (a panel, or a panel with a head above it): no
    // placement goes there and its columns do not count in the scores. The
    // body is moved onto a person only when it has lost them, covering less
    // than half of them now.
    bool ignore[kMaxImageWidth] = {};
    bool moveTo[kMaxReacquireBlobs] = {}, touched[kMaxReacquireBlobs] = {};
    for (int b = 0; b < blobCount; ++b) {
        const bool person = blobs[b].fill() <= 1.2 * initialFill_;
        if (!person) std::fill(ignore + blobs[b].x0, ignore + blobs[b].x1 + 1, true);
        const long covered = coveredBlobPixels(fg, mask_.view(), blobs[b]);
        moveTo[b] = person && 2 * covered < blobs[b].pixels;
        touched[b] = covered > 0;
    }
    // A person blob the body does not touch is scored only by the
    // candidates that go to it: counted in every score, its pixels (a
    // striped panel that passes as a person, someone else) dilute the
    // share of the disagreement a candidate must remove. So each target
    // (where the body is, or blob t) has its own columns and its own
    // current disagreement, and candidates compete by the share they leave.
    bool skipColumn[kMaxReacquireBlobs + 1][kMaxImageWidth];
    long currentFor[kMaxReacquireBlobs + 1];
    for (int t = -1; t < blobCount; ++t) {
        bool *skip = skipColumn[t + 1];
        std::copy(ignore, ignore + kMaxImageWidth, skip);
        for (int b = 0; b < blobCount; ++b)
            if (b != t && !touched[b]) std::fill(skip + blobs[b].x0, skip + blobs[b].x1 + 1, true);
        currentFor[t + 1] = maskMismatch(fg, mask_.view(), skip);
    }
    // The silhouette alone can be fooled where the background model has
    // taken in part of a person who stood still (the blob then ends at the
    // knees, and a body pushed into the distance fits it): a candidate must
    // also see the body's own texture at least as well as the current pose.
    const float currentTexture = textureResidual();
    // Better by a share of the disagreement and by a twentieth of the body's
    // area: where most pixels are unknown, a few pixels either way are noise.
    const long area = measureMask(mask_.view()).pixels;
    const auto bar = [&](long base) {
        return std::min(static_cast<long>(config_.reacquireGain * static_cast<float>(base)), base - area / 20);
    };
    double bestShare = 1.0;
    // Each candidate is solved like a frame before it is scored: a posture
    // that is not the person's fits no silhouette until the image has moved
    // its limbs. The solve must not see the old body's motion (its samples'
    // last brightness is where the lost body was), and what it does to the
    // frame's smoothed cues is undone unless a candidate is taken. (The
    // previous brightness is remembered anew at the end of the frame.)
    const Pose solved = pose_;
    std::fill(previousValid_, previousValid_ + sampleCount_, false);
    const double steady = steadyMotion_, depthAsk = depthAsk_, depthRelease = depthRelease_, groundAsk = groundAsk_;
    const float sigmaTexture = sigmaTexture_, sigmaTemporal = sigmaTemporal_;
    Pose chosen;
    bool found = false, moved = false;
    // Postures: the current one, the last keyframe's and the initial one
    // (known to have been right once: after a long loss the keyframe can be
    // as wrong as the current pose). Places: where the body is (the other
    // two postures only), and each person it has lost.
    const Pose *postures[3] = {&solved, &keyframePose_, &initialPose_};
    const bool initialIsKeyframe =
        std::equal(initialPose_.rotation, initialPose_.rotation + skeleton_.jointCount(), keyframePose_.rotation,
                   [](const Eigen::Quaterniond &a, const Eigen::Quaterniond &b) { return a.coeffs() == b.coeffs(); });
    for (int k = 0; k < 3; ++k) {
        if (k == 2 && initialIsKeyframe) continue;
        for (int b = -1; b < blobCount; ++b) {
            if (b < 0 ? k == 0 : !moveTo[b]) continue;
            Pose candidate = solved;
            // A hidden joint keeps what the completion gave it: the image
            // this candidate is scored on says nothing about it.
            for (int j = 0; j < skeleton_.jointCount(); ++j)
                if (layout_.isFree(j) && jointObserved_[j]) candidate.rotation[j] = postures[k]->rotation[j];
            if (b >= 0) {
                // Feet on the floor first: the placement reads the body's
                // bottom as where it stands.
                forwardKinematics(skeleton_, candidate, world_);
                Eigen::Vector3d ends[2 * kMaxCapsules];
                double bottoms[2 * kMaxCapsules];
                const int lowest = placeEndSpheres(shape_, world_, ends, bottoms);
                if (lowest >= 0) {
                    const Eigen::Vector3d lift(0.0, floorHeight_ - bottoms[lowest], 0.0);
                    candidate.translation[root] +=
                        parent < 0 ? lift : Eigen::Vector3d(world_.joint[parent].R.transpose() * lift);
                }
                // Twice: the first move changes the body's perspective.
                bool placed = true;
                for (int pass = 0; pass < 2 && placed; ++pass) {
                    forwardKinematics(skeleton_, candidate, world_);
                    body_.update(shape_, world_, camera_);
                    rasterizeBodyMask(body_, 0.0f, mask_.view());
                    placed = placeOnBlob(blobs[b], pass > 0, candidate);
                }
                if (!placed) continue;
            }
            pose_ = candidate;
            TrackResult scratch;
            for (int level = config_.levels - 1; level >= 0; --level)
                solveLevel(level, config_.iterations[level], candidate, scratch);
            forwardKinematics(skeleton_, pose_, world_);
            body_.update(shape_, world_, camera_);
            rasterizeBodyMask(body_, 0.0f, mask_.view());
            const long base = currentFor[b + 1];
            const long mismatch = maskMismatch(fg, mask_.view(), skipColumn[b + 1]);
            const double share = base > 0 ? static_cast<double>(mismatch) / static_cast<double>(base) : 1.0;
            if (mismatch >= bar(base) || share >= bestShare) continue;
            // Fewer disagreeing pixels is not enough: a body pushed far off
            // into the distance disagrees little where the foreground is
            // sparse. Moved, it must be on the person: cover most of them
            // and, standing on their bottom, be about their height.
            if (b >= 0) {
                if (2 * coveredBlobPixels(fg, mask_.view(), blobs[b]) < blobs[b].pixels) continue;
                const ForegroundBlob body = measureMask(mask_.view());
                if (body.pixels == 0) continue;
                const double ratio =
                    static_cast<double>(body.bottom - body.top + 1) / (blobs[b].bottom - blobs[b].top + 1);
                if (blobs[b].bottom < fg.height - 2 && (ratio < 0.75 || ratio > 1.33)) continue;
            }
            const float texture = textureResidual();
            if (currentTexture >= 0 && !(texture >= 0 && texture <= currentTexture)) continue;
            bestShare = share;
            chosen = pose_;
            found = true;
            moved = b >= 0;
        }
    }
    // A new posture where the body is keeps the frame's smoothed cues; a
    // body moved onto a person starts them afresh (the caller).
    if (found) pose_ = chosen;
    else pose_ = solved;
    if (!found || !moved) {
        steadyMotion_ = steady;
        depthAsk_ = depthAsk;
        depthRelease_ = depthRelease;
        groundAsk_ = groundAsk;
    }
    // The residual scales stay the main solve's, as the frame's counters do.
    sigmaTexture_ = sigmaTexture;
    sigmaTemporal_ = sigmaTemporal;
    forwardKinematics(skeleton_, pose_, world_);
    body_.update(shape_, world_, camera_);
    return !found ? Reacquisition::None : moved ? Reacquisition::Moved : Reacquisition::Posture;
}

Status GradientTracker::track(const ImageView<const std::uint8_t> &frame, TrackResult &result)
{
    ET_TRY(checkFrame(frame));
    result = TrackResult();
    ++frame_;
    result.frame = frame_;
    ET_TRY(pyramid_.build(frame, pyramidBuildLevels(), config_.presmoothSigma));
    compensateExposure(result);
    ET_TRY(buildForeground());
    if (config_.occluderMemoryFrames > 0)
        for (int c = 0; c < occluderColumns_ * occluderRows_; ++c)
            if (occluderCells_[c]) --occluderCells_[c];
    selectFeatures();
    result.features = featureCount_;
    for (int i = 0; i < featureCount_; ++i) ++result.featuresPerCapsule[features_[i].capsule];

    Pose predicted;
    predict(predicted);
    Pose last = pose_;
    pose_ = predicted;
    for (int level = config_.levels - 1; level >= 0; --level)
        solveLevel(level, config_.iterations[level], predicted, result);

    forwardKinematics(skeleton_, pose_, world_);
    body_.update(shape_, world_, camera_);
    assessSegments(result);
    SilhouetteOverlap fit = config_.useSilhouette ? measureOverlap() : SilhouetteOverlap();
    float overlap = fit.person;
    if (overlap >= 0 && overlap < config_.lostOverlap) ++failingFrames_;
    else failingFrames_ = 0;
    if (failingFrames_ >= config_.lostFrames) {
        result.lost = true;
        failingFrames_ = 0;
    }
    ++framesSinceReacquire_;
    ++framesSinceFairCheck_;
    // Foreground the body leaves unexplained anywhere may be the person it
    // lost: re-acquisition is tried on the whole image's IoU, and at once
    // when loss is declared and recoverOnLoss asks for it. At a fair fit it
    // is tried less often, on its own count, so that a check never delays
    // the attempt a falling fit asks for.
    const bool poor = fit.image >= 0 && fit.image < config_.reacquireOverlap;
    const bool due = config_.reacquireInterval > 0 && poor && framesSinceReacquire_ >= config_.reacquireInterval;
    const bool check = config_.reacquireInterval > 0 && config_.reacquirePeriod > 0 &&
                       fit.image >= config_.reacquireOverlap && framesSinceFairCheck_ >= config_.reacquirePeriod;
    if (due || check || (result.lost && config_.recoverOnLoss)) {
        if (check) framesSinceFairCheck_ = 0;
        else framesSinceReacquire_ = 0;
        result.reacquireTried = true;
        const int root = layout_.rootJoint();
        const Eigen::Vector3d solvedRoot = pose_.translation[root];
        const Reacquisition taken = reacquire();
        if (taken != Reacquisition::None) {
            result.reacquired = true;
            // The old joint motion belongs to a posture that was wrong. The
            // root's carries on where the body stays, and belongs to the lost
            // body where it moved.
            const Eigen::Vector3d rootVelocity = solvedRoot - last.translation[root];
            last = pose_;
            if (taken == Reacquisition::Posture) {
                last.translation[root] -= rootVelocity;
            } else {
                previousRootVelocity_.setZero();
                steadyMotion_ = depthAsk_ = depthRelease_ = groundAsk_ = 0;
            }
            fit = measureOverlap();
            overlap = fit.person;
            failingFrames_ = 0;
            result.recovered = result.lost;
        }
    }
    result.silhouetteOverlap = overlap;
    // Keyframes keep the whole image's measure: on the person's alone the
    // walkers' 8-run means were 5-8 mm worse (docs/tracker.md).
    const float confident = fit.image;
    const bool keyframe = confident < 0 ? false : confident >= config_.keyframeOverlap;
    if (keyframe) {
        keyframePose_ = pose_;
        typicalSigmaTexture_ = typicalSigmaTexture_ > 0 ? 0.9f * typicalSigmaTexture_ + 0.1f * sigmaTexture_
                                                        : sigmaTexture_;
    }
    const int root = layout_.rootJoint();
    previousRootVelocity_ = last.translation[root] - previousPose_.translation[root];
    previousPose_ = last;
    rememberFrame(keyframe);
    return Status::ok();
}

}  // namespace eigentrack
