#pragma once
// The spatiotemporal gradient tracker (the founding paper's step 1) with the
// absolute cues that keep it from drifting. Every frame:
//   1. predict the pose from a damped velocity;
//   2. choose feature points on the visible capsule surfaces (depth test
//      against the other capsules, inside the image), strongest image
//      gradient first, spread over all segments;
//   3. coarse to fine over the pyramid, Gauss-Newton iterations that
//      re-sample the image at the warped points and solve the weighted,
//      damped normal equations A·Δθ = b built from
//        - the brightness constraint against the previous frame
//          (∇I·Jπ·J·Δθ = −(I_t − I_{t−1}), the paper's equation),
//        - the same constraint against the texture remembered for each body
//          point (with a per-segment gain and bias, for shading that changes
//          with the limb's orientation),
//        - silhouette edges: the occluding contour of each capsule is pulled
//          along its image normal to the foreground boundary of the
//          background model,
//        - a damped-velocity motion prior and soft joint limits;
//   4. learn the background where the body is not, refresh the texture
//      memory on confident frames, and detect and recover from tracking loss.
//
// The object holds every buffer it needs (just under 4 MiB at 640×480, see
// memoryBytes()); make it static. After initialize() nothing allocates.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "eigentrack/background_model.hpp"
#include "eigentrack/body_model.hpp"
#include "eigentrack/camera.hpp"
#include "eigentrack/foreground_blobs.hpp"
#include "eigentrack/joint_limits.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/pyramid.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/surface_samples.hpp"

namespace eigentrack {

enum class RobustLoss : std::uint8_t { None, Huber, Tukey };

// A Gaussian prior on the posture, N(mean, precision⁻¹), that the normal
// equations include: the eigenspace constraining the update itself. Owned
// by the caller (PostureTracker), which keeps it alive while tracking.
struct PosturePrior {
    PostureLayout layout;
    PostureVector mean;
    PostureMatrix precision;
    // Relative to the image: 1 makes the prior's mean diagonal equal the
    // image's mean information per rotation parameter.
    double weight = 0.0;
    // Mahalanobis distance from the mean within which the prior does not
    // pull (0: a plain Gaussian everywhere). A tracked posture that is
    // right stays within about 2.5·√m of the basis' mean even for a style
    // the basis never saw, while a lost one wanders to 5–20·√m
    // (docs/tracker.md, "The posture prior"): the radius leaves the first
    // alone and pulls only the second.
    double radius = 0.0;

    double distance(const PostureVector &x) const
    {
        const PostureVector d = x - mean;
        return std::sqrt(std::max(d.dot(precision * d), 0.0));
    }
};

// The automatic pyramid depth: halve until the coarsest level is at most
// kCoarsestLevelWidth pixels wide (2 levels at 320×240, 3 at 640×480).
inline constexpr int kCoarsestLevelWidth = 240;
int pyramidLevelsFor(int imageWidth);

struct TrackerConfig {
    // Pyramid levels used, 1..kMaxPyramidLevels; 0 chooses them from the
    // image width (pyramidLevelsFor): a limb's motion per frame in pixels
    // grows with the image, so a larger image needs a coarser top level.
    int levels = 0;
    int iterations[kMaxPyramidLevels] = {3, 4, 6, 6}; // Gauss-Newton iterations, level 0 first
    float presmoothSigma = 0.7f;                      // level-0 blur against sensor noise (px)
    // The brightness terms (texture memory and previous frame) read level k
    // minus bandPass × level k + kBandPassLevelOffset (Pyramid::
    // sampleBandPass), 0..1: 0 the levels as they are, 1 a difference of
    // Gaussians that ignores slow shading. Off by default: it pays under a
    // light that changes and costs a fixed one (docs/tracker.md, "Band-pass
    // brightness").
    float bandPass = 0.0f;
    // Each frame is brought to the background model's exposure
    // (BackgroundModel::exposureRatio) before anything looks at it, so that
    // a camera's automatic exposure neither turns the background into
    // foreground nor changes the body's brightness. Ratios within
    // exp(±exposureDeadband) of 1 are left alone.
    bool useExposureCompensation = true;
    float exposureDeadband = 0.005f;

    int maxFeatures = 700;          // ≤ kMaxFeaturePoints
    int minFeaturesPerCapsule = 6;  // every visible segment keeps some points
    float sampleSpacing = 1.0f / 45;  // candidate spacing, as a fraction of body height
    float minFacing = 0.2f;         // cos(normal, view ray) below which a point is too grazing
    float minRadiusPx = 1.5f;       // capsules thinner than this (at a level) give no brightness rows there

    // Terms of the normal equations.
    bool useTemporal = true;   // brightness constancy against the previous frame
    float temporalWeight = 1.0f;
    // A frame-to-frame row carries its point's last sample forward: if that
    // sample was off the point's surface (it disagreed with the texture
    // memory), the row holds the body where it was wrong. Its weight is
    // divided by 1 + (d / (temporalTrustSigmas × σ))², d the last sample's
    // disagreement, σ the texture rows' robust scale ("The contraction").
    // 0 (off): 2 tracks the clips better, but the segment decisions of the
    // cover tests (posture_tracker_test) no longer hold with it.
    float temporalTrustSigmas = 0.0f;
    bool useTexture = true;    // brightness against the remembered texture (drift term)
    float textureWeight = 1.0f;
    float textureRefreshRate = 0.1f;  // blend of the texture memory on confident frames
    bool useSilhouette = true; // silhouette edges from the background model
    float silhouetteWeight = 0.2f;
    float silhouetteEquivalentGradient = 12.0f;  // grey levels per pixel that one pixel of edge error counts as
    int contourPerCapsule = 10;  // axial positions per capsule (×2 sides)
    float edgeSearchPx = 4.0f;   // search range along the normal at each level
    float attractionWeight = 0.5f;     // foreground the model leaves unexplained pulls the nearest silhouette
    float attractionRangePx = 8.0f;    // how far (at each level) unexplained foreground reaches
    float attractionTipWeight = 1.0f;  // the distal cap tips' pull, relative to the sides' (0: sides only)
    // Ground contact: the static camera's floor is the plane y = const of
    // the world (the BVH's up axis), at the height of the body's lowest
    // point in the initial pose. The lowest point is held on it and no
    // capsule sinks below it. This anchors the height and, through the
    // camera's view of the feet, the depth, which the image alone observes
    // weakly at 3-5 m.
    bool useFloorContact = true;
    float floorContactWeight = 4.0f;    // as this many silhouette-edge rows of the same pixel error
    float floorContactSigma = 0.01f;    // robust scale of the height error, fraction of body height
    // The ground cue: a foot on the floor is where the bottom edge of the
    // foreground in its columns meets the floor (camera and floor known), so
    // the image's edge says how far the foot is, to a pixel of depth. Once
    // a frame (first level-0 iteration) every observed end sphere on the
    // floor measures its shift; only a shift they all agree on counts (a
    // missed step moves one foot's edge), capped at groundMaxShift of the
    // distance and smoothed at groundAskRate. Past groundAskLow (fully at
    // twice) the root is held groundDepthRate of the way along the feet's
    // horizontal view direction, as stiffly as groundDepthWeight × the
    // damping floor. Walkers approaching from 9 m are followed 3.6-10 times
    // better; the benchmark's in-place motions do not open it
    // (docs/tracker.md, "The ground cue" and "The contact gate"). 0 turns
    // it off; paper() has it off.
    float groundDepthWeight = 3.0f;
    float groundDepthRate = 0.3f;
    float groundMaxShift = 0.024f;      // a shift beyond this fraction of the distance counts as this much
    float groundAskLow = 0.018f;        // smoothed shift (fraction of the distance) from which it pulls, fully at twice
    float groundAskRate = 0.3f;         // per measurement
    float groundSearchFraction = 0.1f;  // search window above and below the model's foot, fraction of body height
    // Only an end sphere this near the floor (fraction of body height)
    // measures. An edge cannot tell a foot's depth from its height: a foot
    // the model holds h off the floor that the image shows standing reads
    // as h × distance / camera height nearer. At 0.01 that is under
    // groundAskLow from chest height, so a lifted model foot alone cannot
    // open the cue; at 0.03 it could and did (a standing child waving
    // pulled 8 cm towards the camera, 35 → 89 mm).
    float groundContactFraction = 0.01f;
    // End spheres on the floor that must measure before the cue pulls. One
    // foot's edge alone is also what a foot the model has misplaced sees
    // (another limb's edge, a moving light's false foreground under it),
    // and with a stiff root it pulled a standing person 650 mm nearer
    // (docs/tracker.md, "Two measurements for the ground cue").
    int groundMinMeasurements = 2;
    // Balance: a person who stands keeps the centre of mass (the capsules'
    // volumes) over the feet. Along the floor's share of the optical axis,
    // the one direction the image barely sees, the horizontal distance from
    // the centre of mass to the support (the end spheres within
    // balanceContactFraction of the body height of the floor, fading out at
    // twice that) is pulled back to balanceDeadZone (fraction of the body
    // height) when it is beyond, as hard as balanceWeight silhouette-edge
    // rows of that many pixels at the centre's depth. The offset is taken
    // relative to the initial pose's (the capsules' toes reach further
    // than their heels, so "over the feet" is the person's own stance).
    // The root translation moves both alike, so the row turns the joints.
    // Only observed segments count, mass and feet (a completed limb's pose
    // is a guess), and it lets go while the root moves steadily (a walker's
    // centre swings ahead of the feet every step). Off by default: it
    // helps the in-place motions and a walker crossing the image, but
    // costs a walker coming towards the camera (docs/tracker.md, "Balance").
    // 4 is the measured setting; paper() has it off.
    float balanceWeight = 0.0f;
    float balanceDeadZone = 0.04f;
    float balanceContactFraction = 0.02f;
    bool useMotionPrior = true;
    float velocityDamping = 0.6f;  // predicted velocity = damping × last velocity
    float motionPriorWeight = 0.02f;  // relative to the mean information of the image terms
    // The same for the root's rotation, which the whole body's rows turn:
    // any term's small bias anywhere ends up there, while a trunk turns
    // slowly. 30 × motionPriorWeight was measured best, on all three axes
    // (docs/tracker.md, "The root's inertia").
    float rootRotationPriorWeight = 0.6f;
    // The root's predicted velocity: velocityDamping × its last one, rising
    // to translationDamping × it when the last two displacements agree in
    // direction and are both faster than translationJitter (fraction of
    // body height per frame; full from twice that): a steady walk carries
    // on, a standing person's jitter does not (docs/tracker.md).
    float translationDamping = 0.9f;
    float translationJitter = 0.005f;
    bool useJointLimits = true;
    float jointLimitWeight = 0.5f;

    RobustLoss loss = RobustLoss::Huber;
    float robustK = 1.345f;          // Huber (Tukey: 4.685) threshold in robust sigmas
    float minSigmaGrey = 2.0f;       // noise floor of the robust scale (grey levels)
    float minSigmaEdgePx = 0.5f;
    float damping = 1e-2f;           // Levenberg–Marquardt λ, relative to diag(A)
    float dampingFloor = 1e-2f;      // and at least this fraction of the mean diagonal
    // The floor is one mean over rotations and the translation, whose
    // information is in other units: on centimetre skeletons it damps the
    // root translation ~10⁴ times its own information. Across the optical
    // axis, while the root moves steadily (the prediction's gate, smoothed
    // at steadyMotionRate per frame), this share of that floor is replaced
    // by one from the translation's own information, so that a walker
    // crossing the image is followed at its depth instead of on a sphere
    // round the camera. 0 turns it off (docs/tracker.md, "Damping").
    float steadyMotionRelease = 1.0f;
    float steadyMotionRate = 0.2f;
    // Along the axis the floor stays, except while the trunk (the joints
    // that carry three or more limbs) asks for a change of depth: the step
    // its rows ask for along the root's view ray in the first level-0
    // iteration, as a fraction of the distance, smoothed at depthAskRate per
    // frame. Past depthAskLow this share of the floor is released (fully at
    // twice that), and the release is held while the root moves steadily.
    // An approaching walker is then followed in depth; silhouettes biased
    // outwards ask for ~0.4 % in place, hence the threshold. On by default:
    // walkers coming towards the camera from 6 m are followed at a fifth of
    // the error; its price is that a lost leg's unexplained foreground asks
    // like an approach (kick +28 mm and the side walk +55 mm on the mean of
    // 8 runs; docs/tracker.md, "Approaching walkers").
    float depthRelease = 1.0f;
    float depthAskLow = 0.01f;
    float depthAskRate = 0.2f;
    float maxRotationStep = 0.2f;    // rad per iteration and joint
    float maxTranslationStepFraction = 0.05f;  // of body height per iteration

    // Foreground probability rises from 0 at `low` grey levels of difference
    // from the background to 1 at low + ramp, with low ≥ 3σ and ramp ≥ 3σ of
    // the measured noise.
    float foregroundLow = 3.0f;
    float foregroundRamp = 6.0f;
    float backgroundRate = 0.05f;
    float backgroundStillGrey = 6.0f;  // a pixel is still when it changes less than this per frame
    int backgroundStillFrames = 2;     // still frames before an unseen pixel is learnt
    // Body mask dilation before learning the background. Unseen pixels count
    // as foreground, so this band biases silhouettes outward until the body
    // moves: keep it to the antialiased edge.
    float backgroundMarginPx = 1.0f;
    float initialBackgroundMarginPx = 0.5f;

    // Silhouette IoU below which tracking is failing. Low: the IoU counts
    // only pixels whose background is known, and a false alarm resets the
    // pose (measured: at 0.3 the kick and dance benchmarks lost every frame).
    float lostOverlap = 0.1f;
    int lostFrames = 4;              // consecutive failing frames that declare loss
    // When loss is declared, try re-acquisition at once (its candidates and
    // checks, below), even where its own attempts are off or not yet due
    // (docs/tracker.md, "Loss detection and recovery").
    bool recoverOnLoss = true;
    float keyframeOverlap = 0.7f;    // IoU above which a frame may refresh memories
    // The IoU that judges loss counts the foreground within this share of
    // the body's image height around the body's box, not in the whole
    // image: a panel elsewhere in the frame says nothing of how well the
    // body fits its person, yet counted in the union it made every frame a
    // failing one (docs/tracker.md, "The overlap window"). Keyframes and
    // re-acquisition still count the whole image. 10 counts it all.
    float overlapMargin = 0.5f;
    // Re-acquisition: once the body is far from the person (behind a
    // panel that covered them, a limb escaped onto the background), no
    // differential term brings it back. While the IoU is below
    // reacquireOverlap, every reacquireInterval frames the keyframe's and
    // the initial posture where the body is, and the body moved onto each
    // person it has lost (feet on the floor where the person's foreground
    // ends), are solved and scored by the pixels where body and foreground
    // disagree; one that leaves at most reacquireGain of the current pose's
    // disagreement, and sees the body's texture no worse, is taken
    // (docs/tracker.md, "Re-acquisition"). 0: off.
    int reacquireInterval = 5;
    float reacquireOverlap = 0.5f;
    float reacquireGain = 0.9f;
    // The same attempt every reacquirePeriod frames while the IoU is at or
    // above reacquireOverlap, on a count of its own: a posture can be
    // wrong where the silhouette still fits (both legs of the model on one
    // leg of the person), and the fit of a small person is rarely better
    // than 0.7 (docs/tracker.md, "Re-acquisition at a fair fit"). 0: off;
    // nothing with reacquireInterval 0.
    int reacquirePeriod = 10;

    // Occlusion: a segment (capsule) is not observed when most of it is out
    // of the image or behind another body part, or when most of its points
    // are covered by something else: foreground (so not a tracking error
    // that put them on the background) whose brightness does not match the
    // texture remembered for them. Points on an occluder move coherently, so
    // robust weights alone keep them; their appearance does not match. A
    // segment that is not observed gives no image rows; its joint keeps the
    // value the completion gives it.
    bool detectOcclusion = true;
    int minObservedPoints = 6;      // fewer visible points than this, and...
    float minVisibleShare = 0.3f;   // ...less than this share of the facing ones: hidden by geometry
    float consistentSigmas = 3.0f;  // |texture residual| beyond this many robust σ disagrees
    float hideAbove = 0.6f;         // covered share above which a segment is hidden...
    float showBelow = 0.3f;         // ...and below which it is observed again
    int hideFrames = 2;             // consecutive frames that confirm either change
    int showFrames = 2;
    // Where a body point was covered, an occluder stands in front for a
    // while: image cells (kOccluderCellPx) around such points give no
    // brightness, edge or attraction rows for this many frames, so that the
    // body is not dragged along the occluder's texture and edges. Off (0) by
    // default: measured on CMU 131_01 it cut the error with a panel over the
    // legs (857 → 488 mm, frozen) but raised it without one (484 → 686 mm),
    // where a misplaced body marks false occluders (docs/tracker.md).
    int occluderMemoryFrames = 0;

    // The founding paper's method as written: frame-to-frame brightness
    // constraint only, least squares, no prior. The reference configuration.
    static TrackerConfig paper();
};

struct TrackResult {
    int frame = 0;
    int features = 0;
    int contourPoints = 0;
    int iterations = 0;
    float silhouetteOverlap = -1;  // IoU of the model and the foreground around it (−1 when unknown)
    float residualGrey = 0;        // robust scale of the brightness residuals
    float exposure = 1;            // the frame's exposure ÷ the background model's (1 when not measured)
    bool lost = false;
    bool recovered = false;        // loss declared, and re-acquisition took a candidate (recoverOnLoss)
    bool reacquireTried = false;   // re-acquisition ran this frame (poor fit, fair-fit check, or loss)
    bool reacquired = false;       // re-acquisition took another posture or moved the body (reacquireInterval)
    int featuresPerCapsule[kMaxCapsules] = {};
    // Per segment: observed after this frame, and the share of its points
    // that something else covered (−1 with too few points to judge).
    bool capsuleObserved[kMaxCapsules] = {};
    float capsuleCovered[kMaxCapsules] = {};
    // Per joint: its rotation was solved from the image (every capsule that
    // moves with it observed; joints without capsules follow their children).
    bool jointObserved[kMaxJoints] = {};
};

class GradientTracker {
public:
    // Copies the model; limits may be nullptr (no joint-limit term).
    Status configure(const Skeleton &skeleton, const BodyShape &shape, const ParameterLayout &layout,
                     const Camera &camera, const TrackerConfig &config, const JointLimits *limits);
    // The first frame and the pose the person has in it.
    Status initialize(const ImageView<const std::uint8_t> &frame, const Pose &initialPose);
    // Tracks one more frame; the estimate is pose().
    Status track(const ImageView<const std::uint8_t> &frame, TrackResult &result);

    const Pose &pose() const { return pose_; }
    // Puts the body at `current`, with `previous` as the frame before it
    // (the motion the next prediction carries on), as if the last frame had
    // been tracked there: the brightness of the surface points is sampled
    // again from the last frame at the new pose. For an estimate from
    // outside (a detector) and for the one-step error (eigentrack track
    // --one-step, docs/tracker.md). Between frames, after initialize().
    Status reseed(const Pose &current, const Pose &previous);
    // Replaces the rotations of the joints the last frame did not observe
    // (their completion); observed joints and the root are kept.
    void setHiddenRotations(const Pose &completed);
    bool isCapsuleObserved(int capsule) const { return capsuleObserved_[capsule]; }
    // Includes a posture prior in every solve (nullptr: none).
    void setPosturePrior(const PosturePrior *prior) { prior_ = prior; }
    const WorldPose &world() const { return world_; }
    const BodyModel &body() const { return body_; }
    const Pyramid &pyramid() const { return pyramid_; }
    const ForegroundPyramid &foreground() const { return foreground_; }
    const TrackerConfig &config() const { return config_; }
    const ParameterLayout &layout() const { return layout_; }
    int frameIndex() const { return frame_; }
    static constexpr std::size_t memoryBytes() { return sizeof(GradientTracker); }

private:
    struct Feature {
        int sample;
        int capsule;
        int joint;
    };
    struct Chain {
        int count;               // parameters (3 per entry)
        int params[kMaxChainLength + 1];  // first parameter index of each 3-block
        int joints[kMaxChainLength + 1];  // joint of each rotation block; −1 for the root translation
    };

    Status checkFrame(const ImageView<const std::uint8_t> &frame) const;
    Status buildForeground();
    void predict(Pose &predicted);
    void updateVisibility();
    void selectFeatures();
    void solveLevel(int level, int iterations, const Pose &predicted, TrackResult &result);
    int buildImageRows(int level, float &sigmaOut);
    // Divides the pyramid by the frame's exposure beyond the dead band.
    void compensateExposure(TrackResult &result);
    // The brightness the two brightness terms compare at level-0 point uv
    // on level k, and its gradient in level-k pixels (bandPass applied).
    bool sampleBrightness(int level, const Eigen::Vector2d &uv, float &value, float &gx, float &gy) const;
    int pyramidBuildLevels() const;
    int buildContourRows(int level);
    int buildAttractionRows(int level);
    // ends, bottoms, lowest: placeEndSpheres of the current pose.
    int buildFloorRows(int level, const Eigen::Vector3d *ends, const double *bottoms, int lowest);
    // The balance row (see TrackerConfig::balanceWeight), added to A and b
    // directly: it couples every joint that moves a capsule.
    void addBalanceRow(int level, const Eigen::Vector3d *ends, const double *bottoms);
    // The displacement along dir (world, horizontal) that puts the end
    // sphere at end (bottom height bottom) where the foreground's bottom
    // edge in its columns meets the floor, and its horizontal distance from
    // the camera; false without an edge.
    bool groundTarget(const Eigen::Vector3d &end, double bottom, double radiusUnits, Eigen::Vector3d &dir, double &shift,
                      double &distance) const;
    // Sub-pixel row of the bottom edge below the lowest foreground pixel v
    // of column u (level 0); −1 when the grey levels cannot tell.
    double coveredEdge(int u, int v) const;
    void measureGround(const Eigen::Vector3d *ends, const double *bottoms, int lowest);
    void addGroundRows(double meanInfo);
    bool addContourPoint(int level, int capsule, const Eigen::Vector3d &pCamera, const Eigen::Vector3d &centre);
    void addPriorRows(const Pose &predicted);
    void releaseTranslationFloor(double meanInfo, double translationInfo);
    void updateDepthAsk();
    void accumulate(int joint, const Eigen::Vector3d &pWorld, const Eigen::Vector3d &coupling, float residual,
                    float weight);
    void flushMoments();
    float robustWeight(float residual, float sigma) const;
    // The solved body's silhouette IoU, measured two ways: against the
    // foreground around the body (how well it fits its person: loss, the
    // log) and against all the foreground in the image (what it leaves
    // unexplained anywhere: re-acquisition's trigger, keyframes). −1 when
    // not measured.
    struct SilhouetteOverlap {
        float person = -1.0f;
        float image = -1.0f;
    };
    SilhouetteOverlap measureOverlap();
    void rememberFrame(bool keyframe);
    // The brightness half of rememberFrame: visibility at the current pose,
    // each visible point's previous brightness, its texture memory.
    void rememberBrightness(bool keyframe);
    void assessSegments(TrackResult &result);
    bool inOccluder(double u, double v) const;
    void markOccluder(double u, double v);
    // Re-acquisition (TrackerConfig::reacquireInterval): what was taken,
    // with pose_ and the body updated.
    enum class Reacquisition { None, Posture, Moved };
    Reacquisition reacquire();
    // The median |brightness − remembered texture| (level 0) of this frame's
    // feature points that face the camera in the current body; −1 with
    // fewer than 20 of them.
    float textureResidual();
    // Where the ray through level-0 pixel (u, v) meets the floor; false when
    // it does not, or beyond 100 body heights.
    bool floorPoint(double u, double v, Eigen::Vector3d &point) const;
    // Moves the root so that the body's mask (mask_, of the current body_)
    // lands on blob; false when the mask is empty or, with checkHeight,
    // when standing on the blob's bottom it is not about the blob's height.
    bool placeOnBlob(const ForegroundBlob &blob, bool checkHeight, Pose &pose);

    // Model.
    Skeleton skeleton_;
    BodyShape shape_;
    ParameterLayout layout_;
    Camera camera_;
    TrackerConfig config_;
    JointLimits limits_;
    bool haveLimits_ = false;
    const PosturePrior *prior_ = nullptr;
    double bodyHeight_ = 0;
    double floorHeight_ = 0;
    bool balanceKnown_ = false;
    double balanceOffset_ = 0;  // the initial pose's balance offset (see addBalanceRow)
    bool floorKnown_ = false;   // floorHeight_ (world y) set, from the first initial pose after configure()
    Chain chains_[kMaxJoints];
    SurfaceSample samples_[kMaxSurfaceSamples];
    int sampleCount_ = 0;

    // State.
    int frame_ = 0;
    Pose pose_, previousPose_, keyframePose_, initialPose_;
    // The root's displacement in the frame before the last (the last one is
    // pose_ − previousPose_).
    Eigen::Vector3d previousRootVelocity_ = Eigen::Vector3d::Zero();
    // How steadily the root has been moving, 0 … 1 (predict; releaseTranslationFloor).
    double steadyMotion_ = 0;
    // The trunk's smoothed depth request and the share of the depth floor it
    // releases (updateDepthAsk).
    double depthAsk_ = 0;
    double depthRelease_ = 0;
    // This frame's ground cue: the root's target along groundDir_ (the
    // translation's frame), when groundActive_.
    bool groundActive_ = false;
    double groundAsk_ = 0;
    Eigen::Vector3d groundDir_ = Eigen::Vector3d::Zero();
    double groundGoal_ = 0;
    WorldPose world_;
    BodyModel body_;
    Pyramid pyramid_;
    BackgroundModel background_;
    ForegroundPyramid foreground_;
    ImageBuffer<std::uint8_t, kMaxImagePixels> mask_;
    int failingFrames_ = 0;
    int framesSinceReacquire_ = 0;
    int framesSinceFairCheck_ = 0;  // reacquirePeriod's count
    double initialFill_ = 0;  // fill() of the initial pose's body mask
    bool capsuleObserved_[kMaxCapsules] = {};
    // Frames left during which each cell is known to show an occluder.
    std::uint8_t occluderCells_[kMaxOccluderCells] = {};
    int occluderColumns_ = 0, occluderRows_ = 0;
    int facingCount_[kMaxCapsules] = {};   // samples facing the camera, and of those
    int visibleCount_[kMaxCapsules] = {};  // the ones in the image and not behind the body
    int capsuleStreak_[kMaxCapsules] = {};
    // The capsule each one hangs from (of the nearest ancestor joint that
    // has one), -1 for none: a capsule too small to judge takes its verdict.
    int parentCapsule_[kMaxCapsules] = {};
    bool jointObserved_[kMaxJoints] = {};
    bool visible_[kMaxSurfaceSamples] = {};
    float score_[kMaxSurfaceSamples] = {};
    float previous_[kMaxSurfaceSamples][kMaxPyramidLevels] = {};
    bool previousValid_[kMaxSurfaceSamples] = {};
    float texture_[kMaxSurfaceSamples][kMaxPyramidLevels] = {};
    bool textureValid_[kMaxSurfaceSamples] = {};
    Feature features_[kMaxFeaturePoints];
    int featureCount_ = 0;

    // Per-iteration scratch.
    float residualT_[kMaxFeaturePoints], residualX_[kMaxFeaturePoints], value_[kMaxFeaturePoints];
    // Float is plenty for one row's geometry; the sums are formed in double.
    Eigen::Vector3f coupling_[kMaxFeaturePoints], pointWorld_[kMaxFeaturePoints];
    bool sampled_[kMaxFeaturePoints];
    bool occluded_[kMaxFeaturePoints];  // inside a remembered occluder
    float gain_[kMaxCapsules], bias_[kMaxCapsules];
    float sigmaTexture_ = 0, sigmaTemporal_ = 0;  // robust scales of the last image rows
    // The texture residual scale of confident frames: what "agrees" means.
    // Not this frame's own, which an occluder covering most of the body
    // would inflate until it agreed with itself.
    float typicalSigmaTexture_ = 0;
    float scratch_[kMaxFeaturePoints + kMaxContourPoints];
    int contourCount_ = 0;
    int contourJoint_[kMaxContourPoints];
    Eigen::Vector3f contourWorld_[kMaxContourPoints], contourCoupling_[kMaxContourPoints];
    float contourResidual_[kMaxContourPoints];
    using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPoseParams, kMaxPoseParams>;
    Matrix A_;
    PoseVector b_;
    // Per joint, the moments of h = (p × c, c) over its rows in one
    // iteration (accumulate), turned into A and b once (flushMoments).
    struct RowMoments {
        double upper[21];  // Σ w·h·hᵀ, upper triangle by rows
        double rhs[6];     // −Σ w·r·h
        bool inUse = false;
    };
    RowMoments moments_[kMaxJoints];
    // The trunk's joints, and the root-translation information and right-hand
    // side of their rows, summed while trunkMoments_ is set (flushMoments).
    bool trunk_[kMaxJoints] = {};
    bool trunkMoments_ = false;
    Eigen::Matrix3d trunkInfo_ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d trunkRhs_ = Eigen::Vector3d::Zero();
    int momentJoints_[kMaxJoints];
    int momentJointCount_ = 0;
    // Candidate bins of the unexplained-foreground search (buildAttractionRows).
    static constexpr int kAttractionGridSide = 64;
    std::int16_t attractionCellHead_[(kAttractionGridSide + 1) * (kAttractionGridSide + 1)];
    std::int16_t attractionNext_[kMaxContourPoints];
};

}  // namespace eigentrack
