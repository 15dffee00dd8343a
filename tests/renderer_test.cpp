#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "eigentrack/host/framing.hpp"
#include "eigentrack/host/motion.hpp"
#include "eigentrack/host/renderer.hpp"
#include "eigentrack/kinematics.hpp"
#include "test_data.hpp"

using namespace eigentrack;
using host::Renderer;
using host::RenderOptions;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kWidth = 320, kHeight = 240;

Skeleton oneJoint()
{
    Skeleton skeleton;
    Joint joint;
    std::strcpy(joint.name, "Body");
    EXPECT_TRUE(skeleton.addJoint(joint).isOk());
    return skeleton;
}

// At the world origin, looking along world −Z with world +Y up; pixel
// (160, 120) is the optical axis.
Camera lookingAlongMinusZ()
{
    Camera camera;
    camera.width = kWidth;
    camera.height = kHeight;
    camera.fx = camera.fy = 200;
    camera.cx = 160;
    camera.cy = 120;
    camera.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
    return camera;
}

Capsule capsule(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double radius)
{
    Capsule c;
    c.joint = 0;
    c.a = a;
    c.b = b;
    c.radius = radius;
    return c;
}

BodyShape shapeOf(std::initializer_list<Capsule> capsules)
{
    BodyShape shape;
    shape.mmPerUnit = 1;
    for (const Capsule &c : capsules) shape.capsules[shape.count++] = c;
    return shape;
}

RenderOptions noiseless()
{
    RenderOptions options;
    options.noiseSigma = 0;
    options.floor = false;
    return options;
}

// A horizontal capsule 500 mm in front of the camera: its image is the
// segment u ∈ [120, 200], v = 120, widened by 200·20/500 = 8 pixels.
const Capsule kHorizontal = capsule({-100, 0, -500}, {100, 0, -500}, 20);

double distanceToSegment(double u, double v, double u0, double u1, double v0)
{
    const double du = u < u0 ? u0 - u : (u > u1 ? u - u1 : 0.0);
    return std::hypot(du, v - v0);
}

double bilinear(const std::vector<std::uint8_t> &image, double u, double v)
{
    const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
    const double fx = u - x, fy = v - y;
    auto at = [&](int i, int j) { return static_cast<double>(image[static_cast<std::size_t>(j) * kWidth + i]); };
    return (1 - fy) * ((1 - fx) * at(x, y) + fx * at(x + 1, y)) + fy * ((1 - fx) * at(x, y + 1) + fx * at(x + 1, y + 1));
}

Eigen::Vector2d projectWorld(const Camera &camera, const Eigen::Vector3d &p)
{
    Eigen::Vector2d uv;
    EXPECT_TRUE(camera.project(camera.toCamera(p), uv));
    return uv;
}

}  // namespace

TEST(Renderer, CapsuleCoversExactlyItsProjection)
{
    const Skeleton skeleton = oneJoint();
    const Renderer renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), noiseless());
    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    std::vector<float> depth;
    renderer.render(Pose::rest(skeleton), 0, luma, &segment, &depth);
    ASSERT_EQ(segment.size(), static_cast<std::size_t>(kWidth * kHeight));

    EXPECT_EQ(segment[120 * kWidth + 160], 0);
    EXPECT_NEAR(depth[120 * kWidth + 160], 480.0, 1e-6);  // the front of the capsule
    EXPECT_EQ(segment[(120 + 7) * kWidth + 160], 0);       // within the radius
    EXPECT_EQ(segment[(120 + 10) * kWidth + 160], -1);     // beyond it
    EXPECT_EQ(segment[120 * kWidth + 206], 0);             // on the cap
    EXPECT_EQ(segment[120 * kWidth + 210], -1);
    EXPECT_TRUE(std::isinf(depth[0]));

    int wrong = 0;
    for (int v = 0; v < kHeight; ++v)
        for (int u = 0; u < kWidth; ++u) {
            // The silhouette's half-width is 8 px at the centre and up to
            // 8.2 px at the caps (off-axis spheres project to ellipses).
            const double d = distanceToSegment(u, v, 120, 200, 120);
            const int id = segment[v * kWidth + u];
            if ((d < 7.5 && id != 0) || (d > 8.7 && id != -1)) ++wrong;
        }
    EXPECT_EQ(wrong, 0);
}

TEST(Renderer, NearestCapsuleWins)
{
    const Skeleton skeleton = oneJoint();
    const Capsule vertical = capsule({0, -80, -400}, {0, 80, -400}, 15);
    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    std::vector<float> depth;

    Renderer(skeleton, shapeOf({kHorizontal, vertical}), lookingAlongMinusZ(), noiseless())
        .render(Pose::rest(skeleton), 0, luma, &segment, &depth);
    EXPECT_EQ(segment[120 * kWidth + 160], 1);
    EXPECT_NEAR(depth[120 * kWidth + 160], 385.0, 1e-6);
    EXPECT_EQ(segment[120 * kWidth + 140], 0);  // beside the near capsule
    EXPECT_EQ(segment[90 * kWidth + 160], 1);

    // The order in the shape does not matter, only the depth.
    Renderer(skeleton, shapeOf({vertical, kHorizontal}), lookingAlongMinusZ(), noiseless())
        .render(Pose::rest(skeleton), 0, luma, &segment, &depth);
    EXPECT_EQ(segment[120 * kWidth + 160], 0);
    EXPECT_EQ(segment[120 * kWidth + 140], 1);
}

TEST(Renderer, TextureMovesWithTheSegment)
{
    const Skeleton skeleton = oneJoint();
    const Camera camera = lookingAlongMinusZ();
    const Renderer renderer(skeleton, shapeOf({capsule({-150, 0, -500}, {150, 0, -500}, 30)}), camera, noiseless());
    const Pose rest = Pose::rest(skeleton);
    std::vector<std::uint8_t> before, after;
    renderer.render(rest, 0, before);

    // A rotation about the view axis and a translation in the image plane:
    // surface normals facing the camera keep facing it, so the shading of
    // those body-fixed points is unchanged and only the texture could differ.
    for (int motion = 0; motion < 2; ++motion) {
        Pose moved = rest;
        if (motion == 0) moved.rotation[0] = Eigen::Quaterniond(Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitZ()));
        else moved.translation[0] += Eigen::Vector3d(23, 11, 0);
        renderer.render(moved, 1, after);
        WorldPose world;
        forwardKinematics(skeleton, moved, world);

        double bodyFixed = 0, worldFixed = 0, sum = 0, sumSquares = 0;
        int n = 0;
        for (double x = -110; x <= 110; x += 5) {
            const Eigen::Vector3d local(x, 0, -470);  // front of the surface, normal +Z
            const Eigen::Vector2d uv0 = projectWorld(camera, local);
            const Eigen::Vector2d uv1 = projectWorld(camera, world.joint[0].apply(local));
            const double i0 = bilinear(before, uv0.x(), uv0.y()), i1 = bilinear(after, uv1.x(), uv1.y());
            EXPECT_NEAR(i1, i0, 2.0) << "x = " << x << ", motion " << motion;
            bodyFixed += std::abs(i1 - i0);
            worldFixed += std::abs(bilinear(after, uv0.x(), uv0.y()) - i0);
            sum += i0;
            sumSquares += i0 * i0;
            ++n;
        }
        const double spread = std::sqrt(sumSquares / n - (sum / n) * (sum / n));
        EXPECT_GT(spread, 8.0) << "the texture varies along the limb";
        EXPECT_GT(worldFixed, 4 * bodyFixed) << "the image did change, motion " << motion;
    }
}

TEST(Renderer, BackgroundIsTheSameInEveryFrame)
{
    const Skeleton skeleton = oneJoint();
    for (host::Lighting lighting : {host::Lighting::Fixed, host::Lighting::Moving}) {
        RenderOptions options = noiseless();
        options.lighting = lighting;
        const Renderer renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);
        Pose moved = Pose::rest(skeleton);
        moved.translation[0] = Eigen::Vector3d(40, -30, 0);
        std::vector<std::uint8_t> a, b;
        std::vector<std::int16_t> segmentA, segmentB;
        renderer.render(Pose::rest(skeleton), 0, a, &segmentA);
        renderer.render(moved, 37, b, &segmentB);
        // Pixels next to the body may hold a sample of it (anti-aliasing).
        auto nearBody = [&](const std::vector<std::int16_t> &segment, int u, int v) {
            for (int dv = -1; dv <= 1; ++dv)
                for (int du = -1; du <= 1; ++du) {
                    const int x = std::clamp(u + du, 0, kWidth - 1), y = std::clamp(v + dv, 0, kHeight - 1);
                    if (segment[y * kWidth + x] >= 0) return true;
                }
            return false;
        };
        int compared = 0, different = 0;
        double minimum = 255, maximum = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const int u = static_cast<int>(i % kWidth), v = static_cast<int>(i / kWidth);
            if (nearBody(segmentA, u, v) || nearBody(segmentB, u, v)) continue;
            ++compared;
            if (a[i] != b[i] || a[i] != std::lround(renderer.background()[i])) ++different;
            minimum = std::min<double>(minimum, a[i]);
            maximum = std::max<double>(maximum, a[i]);
        }
        EXPECT_GT(compared, kWidth * kHeight / 2);
        EXPECT_EQ(different, 0);
        EXPECT_GT(maximum - minimum, 20) << "the background is textured";
    }
}

TEST(Renderer, MovingLightChangesTheBodyOverTime)
{
    const Skeleton skeleton = oneJoint();
    RenderOptions options = noiseless();
    options.lighting = host::Lighting::Moving;
    options.lightPeriodFrames = 120;
    const Renderer renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);
    std::vector<std::uint8_t> a, b;
    std::vector<std::int16_t> segment;
    renderer.render(Pose::rest(skeleton), 0, a, &segment);
    renderer.render(Pose::rest(skeleton), 40, b);
    double change = 0;
    int n = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (segment[i] == 0) change += std::abs(a[i] - b[i]), ++n;
    EXPECT_GT(change / n, 10.0);
}

TEST(Renderer, NoiseIsDeterministicPerSeedAndFrame)
{
    const Skeleton skeleton = oneJoint();
    RenderOptions options = noiseless();
    const Renderer clean(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);
    options.noiseSigma = 2;
    options.seed = 5;
    const Renderer noisy(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);
    options.seed = 6;
    const Renderer otherSeed(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);

    const Pose pose = Pose::rest(skeleton);
    std::vector<std::uint8_t> reference, first, again, nextFrame, seeded;
    clean.render(pose, 3, reference);
    noisy.render(pose, 3, first);
    noisy.render(pose, 3, again);
    noisy.render(pose, 4, nextFrame);
    otherSeed.render(pose, 3, seeded);
    EXPECT_EQ(first, again);
    EXPECT_NE(first, nextFrame);
    EXPECT_NE(first, seeded);

    double sum = 0, sumSquares = 0;
    for (std::size_t i = 0; i < first.size(); ++i) {
        const double d = first[i] - reference[i];
        sum += d;
        sumSquares += d * d;
    }
    const double n = static_cast<double>(first.size());
    EXPECT_NEAR(sum / n, 0.0, 0.05);
    EXPECT_NEAR(std::sqrt(sumSquares / n), std::sqrt(4.0 + 1.0 / 12.0), 0.05);  // noise and rounding
}

TEST(Renderer, ContrastAndBlur)
{
    const Skeleton skeleton = oneJoint();
    RenderOptions options = noiseless();
    std::vector<std::uint8_t> plain, low, blurred;
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options).render(Pose::rest(skeleton), 0, plain);
    options.contrast = 0.5;
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options).render(Pose::rest(skeleton), 0, low);
    options.contrast = 1;
    options.blurSigma = 2;
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options).render(Pose::rest(skeleton), 0, blurred);

    double variation = 0, blurredVariation = 0, mean = 0, blurredMean = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
        EXPECT_NEAR(low[i], 128 + 0.5 * (plain[i] - 128.0), 1.0);
        if (i % kWidth + 1 < kWidth) {
            variation += std::abs(plain[i + 1] - plain[i]);
            blurredVariation += std::abs(blurred[i + 1] - blurred[i]);
        }
        mean += plain[i];
        blurredMean += blurred[i];
    }
    EXPECT_LT(blurredVariation, 0.5 * variation);
    EXPECT_NEAR(blurredMean / plain.size(), mean / plain.size(), 0.5);
}

TEST(Renderer, ExposureDriftScalesEveryPixelByTheFramesGain)
{
    const Skeleton skeleton = oneJoint();
    RenderOptions options = noiseless();
    std::vector<std::uint8_t> plain, drifted;
    const Pose pose = Pose::rest(skeleton);
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options).render(pose, 25, plain);
    options.exposureDrift = 0.2;
    options.exposurePeriodFrames = 100;
    const Renderer renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), options);
    // A quarter period in: the gain is at its top, 1.2, body and background alike.
    renderer.render(pose, 25, drifted);
    int compared = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
        if (plain[i] > 200) continue;  // 1.2 × it would clip
        EXPECT_NEAR(drifted[i], 1.2 * plain[i], 1.0) << "pixel " << i;
        ++compared;
    }
    EXPECT_GT(compared, static_cast<int>(plain.size()) / 2);
    // At frame 0 (and every whole period) the gain is 1: the plain frame.
    std::vector<std::uint8_t> again, plainAgain;
    renderer.render(pose, 0, again);
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), noiseless()).render(pose, 0, plainAgain);
    EXPECT_EQ(again, plainAgain);
}

TEST(Renderer, CmuFrameSilhouetteIsWhereTheSkeletonProjects)
{
    host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    motion.frames.resize(120);  // the first second
    const Skeleton &skeleton = motion.skeleton;
    const BodyShape shape = defaultShape(skeleton);
    const Camera camera = host::frameCameraForMotion(shape, motion, kWidth, kHeight);
    RenderOptions options;
    const host::MotionExtent extent = host::measureMotion(shape, motion);
    options.floorHeight = extent.floorHeight;
    const Renderer renderer(skeleton, shape, camera, options);

    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    Pose pose = Pose::rest(skeleton);
    for (int f : {0, 60, 119}) {
        poseFromChannels(skeleton, motion.frames[f].data(), pose);
        const auto started = std::chrono::steady_clock::now();
        renderer.render(pose, f, luma, &segment);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
        std::printf("frame %d rendered in %.1f ms\n", f, ms);

        WorldPose world;
        forwardKinematics(skeleton, pose, world);
        for (const char *name : {"Hips", "Head", "lowerback", "Chest", "LeftKnee", "RightKnee"}) {
            const int j = skeleton.find(name);
            ASSERT_GE(j, 0) << name;
            const Eigen::Vector2d uv = projectWorld(camera, world.joint[j].t);
            const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
            ASSERT_TRUE(camera.isInside(uv)) << name;
            EXPECT_GE(segment[v * kWidth + u], 0) << name << " in frame " << f;
        }
        // The automatic framing keeps the whole body inside the image.
        int top = kHeight, bottom = -1, left = kWidth, right = -1;
        for (int v = 0; v < kHeight; ++v)
            for (int u = 0; u < kWidth; ++u)
                if (segment[v * kWidth + u] >= 0)
                    top = std::min(top, v), bottom = std::max(bottom, v), left = std::min(left, u),
                    right = std::max(right, u);
        EXPECT_GT(top, 0);
        EXPECT_LT(bottom, kHeight - 1);
        EXPECT_GT(left, 0);
        EXPECT_LT(right, kWidth - 1);
        EXPECT_GT(bottom - top, kHeight / 3) << "the body fills the frame";
    }
}

TEST(Renderer, PersonHeightInPixels)
{
    host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    motion.frames.resize(1);
    const BodyShape shape = defaultShape(motion.skeleton);
    host::FramingOptions framing;
    framing.personHeightPx = 80;
    const Camera camera = host::frameCameraForMotion(shape, motion, kWidth, kHeight, framing);
    RenderOptions options = noiseless();
    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    Pose pose = Pose::rest(motion.skeleton);
    poseFromChannels(motion.skeleton, motion.frames[0].data(), pose);
    Renderer(motion.skeleton, shape, camera, options).render(pose, 0, luma, &segment);
    int top = kHeight, bottom = -1;
    for (int v = 0; v < kHeight; ++v)
        for (int u = 0; u < kWidth; ++u)
            if (segment[v * kWidth + u] >= 0) top = std::min(top, v), bottom = std::max(bottom, v);
    EXPECT_NEAR(bottom - top + 1, 80, 6);
}

TEST(Framing, AzimuthPlacesTheCameraAroundThePerson)
{
    host::Motion motion = host::loadMotion(test::dataPath("cmu/131_01.bvh"));
    motion.frames.resize(30);
    const BodyShape shape = defaultShape(motion.skeleton);
    const host::MotionExtent extent = host::measureMotion(shape, motion);
    for (double azimuth : {0.0, 45.0, 90.0, 180.0}) {
        host::FramingOptions framing;
        framing.azimuthDeg = azimuth;
        framing.distanceMm = 3000;
        const Camera camera = host::frameCamera(extent, shape.mmPerUnit, kWidth, kHeight, framing);
        const Eigen::Vector3d offset = camera.centre() - extent.hipCentre;
        EXPECT_NEAR(std::hypot(offset.x(), offset.z()) * shape.mmPerUnit, 3000, 1e-6);
        // Horizontal optical axis through the hip centre.
        const Eigen::Vector3d c = camera.toCamera(Eigen::Vector3d(extent.hipCentre.x(), camera.centre().y(),
                                                                  extent.hipCentre.z()));
        EXPECT_NEAR(c.x(), 0, 1e-9);
        EXPECT_NEAR(c.y(), 0, 1e-9);
        EXPECT_GT(c.z(), 0);
        const Eigen::Vector3d towardCamera = Eigen::Vector3d(offset.x(), 0, offset.z()).normalized();
        EXPECT_NEAR(std::acos(std::clamp(towardCamera.dot(extent.forward), -1.0, 1.0)) / kDeg, azimuth, 1e-6);
        EXPECT_NEAR(camera.R.determinant(), 1.0, 1e-12);
    }
}

namespace {

host::Occluder boxAt(const Eigen::Vector3d &centre, const Eigen::Vector3d &halfSize,
                     host::OccluderTexture texture = host::OccluderTexture::Stripes)
{
    host::Occluder o;
    o.halfSize = halfSize;
    o.texture = texture;
    o.path = {{0.0, centre}};
    return o;
}

}  // namespace

TEST(Renderer, OccluderIsDrawnInDepthOrderWithTheBody)
{
    const Skeleton skeleton = oneJoint();
    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    std::vector<float> depth;
    std::vector<host::CapsuleCoverage> coverage;
    // A 40 mm wide panel in front of the capsule's middle: at 300 mm its
    // image is u ∈ [146.7, 173.3].
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), noiseless(),
             {boxAt({0, 0, -305}, {20, 50, 5})})
        .render(Pose::rest(skeleton), 0, luma, &segment, &depth, &coverage);
    EXPECT_EQ(segment[120 * kWidth + 160], host::kOccluderPixel);
    EXPECT_NEAR(depth[120 * kWidth + 160], 300.0, 1e-4);
    EXPECT_EQ(segment[120 * kWidth + 140], 0);   // the capsule beside it
    EXPECT_EQ(segment[95 * kWidth + 160], host::kOccluderPixel);  // above the capsule (v from 86.7 to 153.3)
    EXPECT_EQ(segment[20 * kWidth + 160], -1);
    ASSERT_EQ(coverage.size(), 1u);
    EXPECT_GT(coverage[0].occludedSamples, 0);
    EXPECT_EQ(coverage[0].occludedSamples + coverage[0].visibleSamples, coverage[0].samples);

    // Behind the capsule it shows only around it.
    Renderer(skeleton, shapeOf({kHorizontal}), lookingAlongMinusZ(), noiseless(),
             {boxAt({0, 0, -705}, {20, 100, 5})})
        .render(Pose::rest(skeleton), 0, luma, &segment, &depth, &coverage);
    EXPECT_EQ(segment[120 * kWidth + 160], 0);
    EXPECT_EQ(segment[95 * kWidth + 160], host::kOccluderPixel);
    EXPECT_EQ(coverage[0].occludedSamples, 0);
    EXPECT_EQ(coverage[0].visibleSamples, coverage[0].samples);
}

TEST(Renderer, FloorHidesThePartOfAnOccluderBelowIt)
{
    // The camera 1 m above a floor at y = −1000, looking along −Z; a box
    // reaching from y = −1500 to −500 at 2 m: the floor is nearer than the
    // box's front face below v = 120 + 200 · 1000 / 1990.
    const Skeleton skeleton = oneJoint();
    RenderOptions options = noiseless();
    options.floor = true;
    options.floorHeight = -1000;
    options.wallDistanceMm = 6000;
    const Renderer renderer(skeleton, shapeOf({capsule({0, 5000, -500}, {0, 5000, -500}, 1)}), lookingAlongMinusZ(),
                            options, {boxAt({0, -1000, -2000}, {300, 500, 10})});
    std::vector<std::uint8_t> luma;
    std::vector<std::int16_t> segment;
    renderer.render(Pose::rest(skeleton), 0, luma, &segment);
    const int floorRow = static_cast<int>(std::ceil(120 + 200.0 * 1000 / 1990));
    EXPECT_EQ(segment[(floorRow - 3) * kWidth + 160], host::kOccluderPixel);
    EXPECT_EQ(segment[(floorRow + 3) * kWidth + 160], -1);
}

TEST(Renderer, OccluderTexturesAreStrongAndMoveWithThePath)
{
    const Skeleton skeleton = oneJoint();
    const BodyShape nothing = shapeOf({capsule({0, 5000, -500}, {0, 5000, -500}, 1)});
    for (host::OccluderTexture texture :
         {host::OccluderTexture::Stripes, host::OccluderTexture::Checks, host::OccluderTexture::Noise}) {
        host::Occluder o = boxAt({0, 0, -1000}, {400, 300, 10}, texture);
        o.path = {{0.0, {0, 0, -1000}}, {1.0, {60, 0, -1000}}};  // 12 px per second at 990 mm
        RenderOptions options = noiseless();
        options.framesPerSecond = 10;
        const Renderer renderer(skeleton, nothing, lookingAlongMinusZ(), options, {o});
        std::vector<std::uint8_t> first, later;
        renderer.render(Pose::rest(skeleton), 0, first);
        renderer.render(Pose::rest(skeleton), 5, later);  // 0.5 s: 30 mm, about 6 px
        double sum = 0, squares = 0, shifted = 0, fixed = 0;
        int n = 0;
        for (int v = 80; v < 160; v += 3)
            for (int u = 100; u < 200; u += 3) {
                const double g = first[v * kWidth + u];
                sum += g, squares += g * g, ++n;
                shifted += std::abs(later[v * kWidth + u + 6] - g);
                fixed += std::abs(later[v * kWidth + u] - g);
            }
        const double spread = std::sqrt(squares / n - (sum / n) * (sum / n));
        EXPECT_GT(spread, 30.0) << host::occluderTextureName(texture);
        EXPECT_LT(shifted, 0.25 * fixed) << host::occluderTextureName(texture) << ": the texture moves with the box";
    }
}
