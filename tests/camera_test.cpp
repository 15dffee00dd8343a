#include "eigentrack/camera.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "eigentrack/pyramid.hpp"
#include "test_data.hpp"

using namespace eigentrack;

namespace {

// The example of docs/interfaces.md, verbatim.
const char *const kInterfacesExample = R"({
  "width": 320, "height": 240,
  "fx": 320.0, "fy": 320.0, "cx": 159.5, "cy": 119.5,
  "world_to_camera": {
    "R": [[1, 0, 0], [0, -1, 0], [0, 0, -1]],
    "t": [0.0, 100.0, 450.0]
  }
}
)";

std::string writeCamera(const std::string &text)
{
    static const std::string dir = test::makeTempDir("camera");
    return test::writeFile(dir + "/camera.json", text);
}

Camera exampleCamera()
{
    Expected<Camera> camera = loadCamera(writeCamera(kInterfacesExample).c_str());
    EXPECT_TRUE(camera.isOk()) << camera.status().message();
    return *camera;
}

// The error loading `text` gives, with the temporary path replaced by "camera.json".
std::string loadError(const std::string &text)
{
    const std::string path = writeCamera(text);
    Expected<Camera> camera = loadCamera(path.c_str());
    if (camera.isOk()) return "<ok>";
    std::string message = camera.status().message();
    if (message.compare(0, path.size(), path) == 0) message = "camera.json" + message.substr(path.size());
    return message;
}

}  // namespace

TEST(Camera, LoadsTheInterfacesExampleExactly)
{
    const Camera c = exampleCamera();
    EXPECT_EQ(c.width, 320);
    EXPECT_EQ(c.height, 240);
    EXPECT_EQ(c.fx, 320.0);
    EXPECT_EQ(c.fy, 320.0);
    EXPECT_EQ(c.cx, 159.5);
    EXPECT_EQ(c.cy, 119.5);
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    EXPECT_EQ(c.R, R);
    EXPECT_EQ(c.t, Eigen::Vector3d(0, 100, 450));
    EXPECT_EQ(c.centre(), Eigen::Vector3d(0, 100, 450));
}

TEST(Camera, ProjectsAKnownPoint)
{
    const Camera c = exampleCamera();
    const Eigen::Vector3d pCamera = c.toCamera(Eigen::Vector3d(10, 20, 30));
    EXPECT_EQ(pCamera, Eigen::Vector3d(10, 80, 420));
    Eigen::Vector2d uv;
    ASSERT_TRUE(c.project(pCamera, uv));
    EXPECT_DOUBLE_EQ(uv.x(), 320.0 * 10 / 420 + 159.5);
    EXPECT_DOUBLE_EQ(uv.y(), 320.0 * 80 / 420 + 119.5);
    // The world origin lies on the optical axis, 450 units ahead.
    ASSERT_TRUE(c.project(c.toCamera(Eigen::Vector3d(0, 100, 0)), uv));
    EXPECT_EQ(uv, Eigen::Vector2d(159.5, 119.5));
    EXPECT_FALSE(c.project(Eigen::Vector3d(1, 2, 0), uv));
    EXPECT_FALSE(c.project(Eigen::Vector3d(1, 2, -5), uv));
}

TEST(Camera, ProjectionJacobianMatchesCentralDifferences)
{
    Camera c = exampleCamera();
    c.fy = 300.0;  // keep fx and fy apart so that a swap would show
    std::mt19937 random(3);
    std::uniform_real_distribution<double> xy(-2, 2), depth(0.5, 10);
    for (int trial = 0; trial < 50; ++trial) {
        const Eigen::Vector3d p(xy(random), xy(random), depth(random));
        const Eigen::Matrix<double, 2, 3> J = c.projectionJacobian(p);
        for (int k = 0; k < 3; ++k) {
            const double h = 1e-6;
            Eigen::Vector2d plus, minus;
            ASSERT_TRUE(c.project(p + h * Eigen::Vector3d::Unit(k), plus));
            ASSERT_TRUE(c.project(p - h * Eigen::Vector3d::Unit(k), minus));
            const Eigen::Vector2d numeric = (plus - minus) / (2 * h);
            EXPECT_NEAR(J(0, k), numeric.x(), 1e-5 * (1 + std::abs(numeric.x()))) << trial << " " << k;
            EXPECT_NEAR(J(1, k), numeric.y(), 1e-5 * (1 + std::abs(numeric.y()))) << trial << " " << k;
        }
    }
}

TEST(Camera, RayDirectionProjectsBackToItsPixel)
{
    Camera c = exampleCamera();
    c.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    c.t = Eigen::Vector3d(5, -20, 300);
    c.fy = 310;
    std::mt19937 random(5);
    std::uniform_real_distribution<double> u(0, 319), v(0, 239), distance(10, 1000);
    for (int trial = 0; trial < 50; ++trial) {
        const double pu = u(random), pv = v(random);
        const Eigen::Vector3d ray = c.rayDirection(pu, pv);
        EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
        const Eigen::Vector3d pWorld = c.centre() + distance(random) * ray;
        Eigen::Vector2d uv;
        ASSERT_TRUE(c.project(c.toCamera(pWorld), uv));
        EXPECT_NEAR(uv.x(), pu, 1e-9);
        EXPECT_NEAR(uv.y(), pv, 1e-9);
    }
}

TEST(Camera, ScaledMatchesTwoTimesDecimationOfPixelCentres)
{
    Camera c = exampleCamera();
    c.width = 321;
    c.height = 239;
    c.cx = 160.25;
    c.cy = 118.75;
    const Camera half = c.scaled(0.5);
    EXPECT_EQ(half.width, 161);
    EXPECT_EQ(half.height, 120);
    EXPECT_EQ(half.fx, 160.0);
    // Level-1 pixel i lies between level-0 pixels 2i and 2i+1.
    EXPECT_EQ(half.cx, (c.cx - 0.5) / 2);
    EXPECT_EQ(half.cy, (c.cy - 0.5) / 2);

    std::mt19937 random(11);
    std::uniform_real_distribution<double> xy(-1, 1), depth(2, 5);
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Vector3d p(xy(random), xy(random), depth(random));
        Eigen::Vector2d uv0, uv1;
        ASSERT_TRUE(c.project(p, uv0));
        ASSERT_TRUE(half.project(p, uv1));
        EXPECT_NEAR(uv1.x(), (uv0.x() - 0.5) / 2, 1e-12);
        EXPECT_NEAR(uv1.y(), (uv0.y() - 0.5) / 2, 1e-12);
    }

    // Level k of the pyramid: the same sizes and centres as scaled(2^-k),
    // which equals halving k times.
    Camera repeated = c;
    for (int k = 1; k < kMaxPyramidLevels; ++k) {
        repeated = repeated.scaled(0.5);
        const Camera direct = c.scaled(1.0 / (1 << k));
        EXPECT_EQ(direct.width, Pyramid::levelExtent(c.width, k));
        EXPECT_EQ(direct.height, Pyramid::levelExtent(c.height, k));
        EXPECT_EQ(direct.width, repeated.width);
        EXPECT_EQ(direct.height, repeated.height);
        EXPECT_DOUBLE_EQ(direct.cx, repeated.cx);
        EXPECT_DOUBLE_EQ(direct.fy, repeated.fy);
        EXPECT_NEAR(direct.cx, Pyramid::toLevel(static_cast<float>(c.cx), k), 1e-5);
    }
    EXPECT_EQ(c.scaled(1.0).width, c.width);
    EXPECT_EQ(c.scaled(1.0).cx, c.cx);
}

TEST(Camera, IsInsideSpansThePixelCentres)
{
    const Camera c = exampleCamera();
    EXPECT_TRUE(c.isInside(Eigen::Vector2d(0, 0)));
    EXPECT_TRUE(c.isInside(Eigen::Vector2d(319, 239)));
    EXPECT_FALSE(c.isInside(Eigen::Vector2d(319.01, 100)));
    EXPECT_FALSE(c.isInside(Eigen::Vector2d(100, -0.01)));
    EXPECT_FALSE(c.isInside(Eigen::Vector2d(1.5, 100), 2));
    EXPECT_TRUE(c.isInside(Eigen::Vector2d(2, 237), 2));
}

TEST(Camera, SaveLoadRoundTripIsExact)
{
    Camera c;
    c.width = 640;
    c.height = 480;
    c.fx = 512.3456789012345;
    c.fy = 1.0 / 3.0 * 1500;
    c.cx = 319.5 + 1e-13;
    c.cy = 0.1;
    c.R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(-0.3, 0.9, 0.2).normalized()).toRotationMatrix();
    c.t = Eigen::Vector3d(-12.345678901234567, 1e-17, 4.5e6);
    const std::string path = writeCamera("");
    ASSERT_TRUE(saveCamera(path.c_str(), c).isOk());
    Expected<Camera> back = loadCamera(path.c_str());
    ASSERT_TRUE(back.isOk()) << back.status().message();
    EXPECT_EQ(back->width, c.width);
    EXPECT_EQ(back->height, c.height);
    EXPECT_EQ(back->fx, c.fx);
    EXPECT_EQ(back->fy, c.fy);
    EXPECT_EQ(back->cx, c.cx);
    EXPECT_EQ(back->cy, c.cy);
    EXPECT_EQ(back->R, c.R);
    EXPECT_EQ(back->t, c.t);

    const Camera example = exampleCamera();
    ASSERT_TRUE(saveCamera(path.c_str(), example).isOk());
    back = loadCamera(path.c_str());
    ASSERT_TRUE(back.isOk());
    EXPECT_EQ(back->R, example.R);

    c.fx = std::nan("");
    EXPECT_FALSE(saveCamera(path.c_str(), c).isOk());
}

TEST(Camera, ErrorsNameFileLineAndMember)
{
    EXPECT_EQ(loadError(R"({
  "width": 320, "height": 240,
  "fx": 320.0, "fy": 320.0, "cx": 159.5, "cy": 119.5,
  "world_to_camera": {
    "R": [[1, 0, 0], [0, 1.01, 0], [0, 0, 1]],
    "t": [0, 0, 0]
  }
})"),
              "camera.json:5:10: 'world_to_camera.R' is not orthonormal: the largest entry of |R^T R - I| is 0.0201 "
              "> 0.0001");
    EXPECT_EQ(loadError(R"({
  "width": 320, "height": 240,
  "fx": 320.0, "fy": 320.0, "cx": 159.5, "cy": 119.5,
  "world_to_camera": {
    "R": [[1, 0, 0], [0, 1, 0], [0, 0, -1]],
    "t": [0, 0, 0]
  }
})"),
              "camera.json:5:10: 'world_to_camera.R' has determinant -1, not +1: it is a reflection, not a rotation");
    EXPECT_EQ(loadError(R"({
  "width": 320, "height": 240,
  "fy": 320.0, "cx": 159.5, "cy": 119.5
})"),
              "camera.json:1:1: missing 'fx'");
    EXPECT_EQ(loadError("{\n  \"width\": 0, \"height\": 240\n}"),
              "camera.json:2:12: 'width' = 0 is outside 1..kMaxImageWidth = 640");
    EXPECT_EQ(loadError("{\n  \"width\": 10000, \"height\": 240\n}"),
              "camera.json:2:12: 'width' = 10000 is outside 1..kMaxImageWidth = 640");
    EXPECT_EQ(loadError("{\"width\": 320, \"height\": 481}"),
              "camera.json:1:26: 'height' = 481 is outside 1..kMaxImageHeight = 480");
    EXPECT_EQ(loadError("{\"width\": 320.5, \"height\": 240}"), "camera.json:1:11: 'width' must be an integer");
    EXPECT_EQ(loadError("{\n  \"width\": 320, \"height\": 240,\n  \"fx\": \"320\"\n}"),
              "camera.json:3:9: 'fx' must be a number");
    EXPECT_EQ(loadError("{\"width\": 320, \"height\": 240, \"fx\": 0, \"fy\": 1, \"cx\": 0, \"cy\": 0}"),
              "camera.json:1:37: 'fx' must be positive");
    EXPECT_EQ(loadError(R"({"width": 320, "height": 240, "fx": 1, "fy": 1, "cx": 0, "cy": 0,
  "world_to_camera": {"R": [[1, 0, 0], [0, 1], [0, 0, 1]], "t": [0, 0, 0]}})"),
              "camera.json:2:40: 'world_to_camera.R[1]' must be an array of 3 numbers");
    EXPECT_EQ(loadError(R"({"width": 320, "height": 240, "fx": 1, "fy": 1, "cx": 0, "cy": 0,
  "world_to_camera": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, null, 0]}})"),
              "camera.json:2:72: 'world_to_camera.t[1]' must be a number");
    EXPECT_EQ(loadError(R"({"width": 320, "height": 240, "fx": 1, "fy": 1, "cx": 0, "cy": 0,
  "world_to_camera": {"t": [0, 0, 0]}})"),
              "camera.json:2:22: missing 'world_to_camera.R'");
    EXPECT_EQ(loadError("[1]"), "camera.json:1:1: camera file must hold a JSON object");
    EXPECT_EQ(loadError("{\n  \"width\": 320,\n}"), "camera.json:2:15: trailing comma in object");
}

TEST(Camera, UnknownMembersAreIgnored)
{
    const std::string path = writeCamera(R"({"comment": "lab camera", "width": 2, "height": 1,
        "fx": 1, "fy": 1, "cx": 0.5, "cy": 0, "distortion": [0, 0, 0],
        "world_to_camera": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 1], "note": {}}})");
    Expected<Camera> c = loadCamera(path.c_str());
    ASSERT_TRUE(c.isOk()) << c.status().message();
    EXPECT_EQ(c->width, 2);
    EXPECT_EQ(c->t.z(), 1.0);
}

TEST(Camera, MissingFileIsAnError)
{
    Expected<Camera> c = loadCamera("/nonexistent/camera.json");
    ASSERT_FALSE(c.isOk());
    EXPECT_EQ(c.status().code(), -ENOENT);
    EXPECT_NE(std::string(c.status().message()).find("/nonexistent/camera.json: cannot open"), std::string::npos);
}
