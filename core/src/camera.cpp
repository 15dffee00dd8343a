#include "eigentrack/camera.hpp"

#include <Eigen/LU>
#include <cmath>

#include "eigentrack/capacity.hpp"
#include "eigentrack/json.hpp"

namespace eigentrack {

namespace {

// How far R may be from a rotation: files carry rounded decimals.
constexpr double kRotationTolerance = 1e-4;

Status readExtent(const JsonValue &root, const char *key, int capacity, const char *capacityName, int &out)
{
    JsonValue value;
    ET_TRY(root.require(key, value));
    double x = 0;
    ET_TRY(value.getNumber(x));
    if (x != std::floor(x)) return value.fail(EINVAL, "must be an integer");
    if (x < 1 || x > capacity)
        return value.fail(ERANGE, "= %.17g is outside 1..%s = %d", x, capacityName, capacity);
    out = static_cast<int>(x);
    return Status::ok();
}

Status readNumber(const JsonValue &object, const char *key, bool positive, double &out)
{
    JsonValue value;
    ET_TRY(object.require(key, value));
    ET_TRY(value.getNumber(out));
    if (positive && !(out > 0)) return value.fail(EINVAL, "must be positive");
    return Status::ok();
}

Status readRotation(const JsonValue &transform, Eigen::Matrix3d &R)
{
    JsonValue rows;
    ET_TRY(transform.require("R", rows));
    if (!rows.isArray() || rows.size() != 3) return rows.fail(EINVAL, "must be an array of 3 rows of 3 numbers");
    for (int r = 0; r < 3; ++r) {
        double row[3];
        ET_TRY(rows[r].getNumbers(row, 3));
        for (int c = 0; c < 3; ++c) R(r, c) = row[c];
    }
    const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (error > kRotationTolerance)
        return rows.fail(EINVAL, "is not orthonormal: the largest entry of |R^T R - I| is %.3g > %g", error,
                         kRotationTolerance);
    const double det = R.determinant();
    if (std::abs(det - 1.0) > kRotationTolerance)
        return rows.fail(EINVAL, "has determinant %.6g, not +1: it is a reflection, not a rotation", det);
    return Status::ok();
}

}  // namespace

bool Camera::project(const Eigen::Vector3d &pCamera, Eigen::Vector2d &uv) const
{
    if (!(pCamera.z() > 1e-9)) return false;
    uv = Eigen::Vector2d(fx * pCamera.x() / pCamera.z() + cx, fy * pCamera.y() / pCamera.z() + cy);
    return true;
}

Eigen::Matrix<double, 2, 3> Camera::projectionJacobian(const Eigen::Vector3d &pCamera) const
{
    const double inverseZ = 1.0 / pCamera.z();
    const double x = pCamera.x() * inverseZ;
    const double y = pCamera.y() * inverseZ;
    Eigen::Matrix<double, 2, 3> J;
    J << fx * inverseZ, 0, -fx * x * inverseZ,  //
        0, fy * inverseZ, -fy * y * inverseZ;
    return J;
}

Eigen::Vector3d Camera::rayDirection(double u, double v) const
{
    const Eigen::Vector3d dCamera((u - cx) / fx, (v - cy) / fy, 1.0);
    return (R.transpose() * dCamera).normalized();
}

Camera Camera::scaled(double s) const
{
    Camera c = *this;
    c.fx = s * fx;
    c.fy = s * fy;
    c.cx = s * (cx + 0.5) - 0.5;
    c.cy = s * (cy + 0.5) - 0.5;
    // The tiny slack keeps an exact product (s = 2^-k) from rounding up.
    c.width = static_cast<int>(std::ceil(s * width - 1e-9));
    c.height = static_cast<int>(std::ceil(s * height - 1e-9));
    if (c.width < 1) c.width = 1;
    if (c.height < 1) c.height = 1;
    return c;
}

bool Camera::isInside(const Eigen::Vector2d &uv, double margin) const
{
    return uv.x() >= margin && uv.x() <= width - 1 - margin && uv.y() >= margin && uv.y() <= height - 1 - margin;
}

Expected<Camera> loadCamera(const char *path)
{
    static JsonDocument document;
    ET_TRY(document.loadFile(path));
    const JsonValue root = document.root();
    if (!root.isObject()) return root.fail(EINVAL, "camera file must hold a JSON object");

    Camera camera;
    ET_TRY(readExtent(root, "width", kMaxImageWidth, "kMaxImageWidth", camera.width));
    ET_TRY(readExtent(root, "height", kMaxImageHeight, "kMaxImageHeight", camera.height));
    ET_TRY(readNumber(root, "fx", true, camera.fx));
    ET_TRY(readNumber(root, "fy", true, camera.fy));
    ET_TRY(readNumber(root, "cx", false, camera.cx));
    ET_TRY(readNumber(root, "cy", false, camera.cy));

    JsonValue transform;
    ET_TRY(root.require("world_to_camera", transform));
    if (!transform.isObject()) return transform.fail(EINVAL, "must be an object with 'R' and 't'");
    ET_TRY(readRotation(transform, camera.R));
    JsonValue t;
    ET_TRY(transform.require("t", t));
    ET_TRY(t.getNumbers(camera.t.data(), 3));
    return camera;
}

Status saveCamera(const char *path, const Camera &camera)
{
    char text[2048];
    JsonWriter json(text, sizeof(text), 2);
    json.beginObject();
    json.key("width");
    json.integer(camera.width);
    json.key("height");
    json.integer(camera.height);
    json.key("fx");
    json.number(camera.fx);
    json.key("fy");
    json.number(camera.fy);
    json.key("cx");
    json.number(camera.cx);
    json.key("cy");
    json.number(camera.cy);
    json.key("world_to_camera");
    json.beginObject();
    json.key("R");
    json.beginArray(true);
    for (int r = 0; r < 3; ++r) {
        const double row[3] = {camera.R(r, 0), camera.R(r, 1), camera.R(r, 2)};
        json.numbers(row, 3);
    }
    json.endArray();
    json.key("t");
    json.numbers(camera.t.data(), 3);
    json.endObject();
    json.endObject();
    return json.saveAs(path);
}

}  // namespace eigentrack
