#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "eigentrack/background_model.hpp"

using namespace eigentrack;

namespace {

// The body mask by its definition, one pixel at a time: covered when the
// pixel centre is within the radius (plus the margin) of a stadium's segment.
// rasterizeBodyMask must mark exactly these pixels.
void referenceMask(const BodyModel &body, float marginPx, ImageView<std::uint8_t> mask)
{
    for (int y = 0; y < mask.height; ++y) std::memset(mask.row(y), 0, static_cast<std::size_t>(mask.width));
    for (int i = 0; i < body.capsuleCount(); ++i) {
        Eigen::Vector2d a, b;
        double r;
        body.stadium(i, a, b, r);
        r += marginPx;
        const Eigen::Vector2d ab = b - a;
        const double len2 = std::max(ab.squaredNorm(), 1e-12);
        for (int y = 0; y < mask.height; ++y)
            for (int x = 0; x < mask.width; ++x) {
                const Eigen::Vector2d p(x, y);
                const double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
                if ((p - a - s * ab).squaredNorm() <= r * r) mask.at(x, y) = 255;
            }
    }
}

struct Scene {
    BodyShape shape;
    WorldPose world;  // every joint at the identity: capsules in camera coordinates
    Camera camera;

    Scene()
    {
        camera.width = 320;
        camera.height = 240;
        camera.fx = camera.fy = 250;
        camera.cx = 159.5;
        camera.cy = 119.5;
    }

    void add(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double radius)
    {
        Capsule &c = shape.capsules[shape.count++];
        c.joint = 0;
        c.a = a;
        c.b = b;
        c.radius = radius;
    }
};

struct Comparison {
    long covered = 0;    // pixels the reference marks
    long differing = 0;  // pixels where the two masks differ
};

Comparison compare(const Scene &scene, float marginPx)
{
    auto body = std::make_unique<BodyModel>();
    body->update(scene.shape, scene.world, scene.camera);
    // A stride wider than the image: what lies beyond a row must stay untouched.
    const int w = scene.camera.width, h = scene.camera.height, stride = w + 7;
    std::vector<std::uint8_t> fast(static_cast<std::size_t>(stride) * h, 17), slow(fast.size(), 17);
    rasterizeBodyMask(*body, marginPx, ImageView<std::uint8_t>(fast.data(), w, h, stride));
    referenceMask(*body, marginPx, ImageView<std::uint8_t>(slow.data(), w, h, stride));
    Comparison result;
    for (std::size_t i = 0; i < fast.size(); ++i) {
        result.covered += slow[i] == 255;
        result.differing += fast[i] != slow[i];
    }
    return result;
}

}  // namespace

TEST(BodyMask, RandomCapsulesEqualTheDefinition)
{
    std::mt19937 random(2026);
    std::uniform_real_distribution<double> lateral(-1.2, 1.2), depth(1.5, 6.0), radius(0.005, 0.2), unit(0, 1);
    long covered = 0;
    for (int scene = 0; scene < 40; ++scene) {
        Scene s;
        for (int c = 0; c < 16; ++c) {
            const Eigen::Vector3d a(lateral(random), lateral(random), depth(random));
            Eigen::Vector3d b(lateral(random), lateral(random), depth(random));
            const double kind = unit(random);
            // Nearly and exactly axis-parallel, a sphere, and ends that
            // project onto pixel centres: the special cases of the spans.
            if (kind < 0.1) b.y() = a.y() * b.z() / a.z() + 1e-7;
            else if (kind < 0.2) b.x() = a.x() * b.z() / a.z();
            else if (kind < 0.25) b = a;
            else if (kind < 0.3) b.y() = a.y();
            s.add(a, b, radius(random));
        }
        for (const float margin : {0.0f, 0.5f, 1.0f, 2.5f}) {
            const Comparison result = compare(s, margin);
            EXPECT_EQ(result.differing, 0) << "scene " << scene << ", margin " << margin;
            covered += result.covered;
        }
    }
    EXPECT_GT(covered, 100000);
}

TEST(BodyMask, GrazingRowsAndPixelCentreEndsEqualTheDefinition)
{
    // End points and radii on the pixel grid, so that span ends fall exactly
    // on pixel centres and discs touch rows at a single point.
    Scene s;
    s.camera.cx = 160;
    s.camera.cy = 120;
    s.camera.fx = s.camera.fy = 100;
    // At z = 1 a unit of x is 100 px: the ends at integer pixels, radius 5 px.
    s.add({-0.5, -0.3, 1}, {0.25, 0.45, 1}, 0.05);
    s.add({-1.0, 0.2, 1}, {1.0, 0.6, 1}, 0.03);
    s.add({0.3, -1.0, 1}, {0.7, 0.0, 1}, 0.04);
    for (const float margin : {0.0f, 1.0f, 0.5f}) {
        const Comparison result = compare(s, margin);
        EXPECT_EQ(result.differing, 0) << "margin " << margin;
        EXPECT_GT(result.covered, 1000);
    }
}

TEST(BodyMask, ACapsuleBehindTheCameraCoversTheWholeImage)
{
    Scene s;
    s.add({0, 0, 2}, {0.1, 0.1, 2}, 0.05);
    s.add({0, 0, -1}, {0, 0, 1}, 0.05);
    const Comparison result = compare(s, 1.0f);
    EXPECT_EQ(result.differing, 0);
    EXPECT_EQ(result.covered, 320 * 240);
}

TEST(BodyMask, ACapsuleMovedBehindTheCameraForgetsItsImageEnds)
{
    // Its old ends must not survive into the mask's float-to-int arithmetic.
    Scene s;
    s.add({0.3, 0.2, 2}, {0.4, 0.1, 2}, 0.05);
    auto body = std::make_unique<BodyModel>();
    body->update(s.shape, s.world, s.camera);
    s.shape.capsules[0].a = {0, 0, -1};
    body->update(s.shape, s.world, s.camera);
    Eigen::Vector2d a, b;
    double r = 0;
    body->stadium(0, a, b, r);
    EXPECT_EQ(a, Eigen::Vector2d::Zero());
    EXPECT_EQ(b, Eigen::Vector2d::Zero());
    EXPECT_EQ(r, 1e9);
}
