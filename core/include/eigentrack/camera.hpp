#pragma once
// Pinhole camera in the OpenCV convention (x right, y down, z forward; the
// top-left pixel's centre is (0, 0)), as in docs/interfaces: p_c = R·p_w + t,
// (u, v) = (fx·x/z + cx, fy·y/z + cy).

#include <Eigen/Core>

#include "eigentrack/status.hpp"

namespace eigentrack {

struct Camera {
    int width = 0;
    int height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world → camera
    Eigen::Vector3d t = Eigen::Vector3d::Zero();

    Eigen::Vector3d toCamera(const Eigen::Vector3d &pWorld) const { return R * pWorld + t; }
    // Camera centre in world coordinates.
    Eigen::Vector3d centre() const { return -R.transpose() * t; }
    // False when the point is not in front of the camera (z ≤ 1e-9).
    bool project(const Eigen::Vector3d &pCamera, Eigen::Vector2d &uv) const;
    // d(u, v)/d p_c = (1/z)·[fx 0 −(u−cx); 0 fy −(v−cy)] (the paper's form).
    Eigen::Matrix<double, 2, 3> projectionJacobian(const Eigen::Vector3d &pCamera) const;
    // Unit direction, in world coordinates, of the ray through pixel (u, v).
    Eigen::Vector3d rayDirection(double u, double v) const;
    // The same camera for an image scaled by s (pyramid level k: s = 2^-k),
    // keeping pixel centres consistent: u' = s·(u + 0.5) − 0.5, so
    // cx' = s·(cx + 0.5) − 0.5, fx' = s·fx. The size is width' = ⌈s·width⌉
    // (at least 1), which for s = 1/2 is the Pyramid's (width + 1) / 2 and
    // for s = 2^-k the same rule applied k times.
    Camera scaled(double s) const;
    // True when uv lies within [margin, width − 1 − margin] ×
    // [margin, height − 1 − margin]: between the outermost pixel centres,
    // where bilinear sampling needs no border rule.
    bool isInside(const Eigen::Vector2d &uv, double margin = 0) const;
};

// camera.json (docs/interfaces.md, docs/camera.md). Errors name the file,
// the line and column, and the member ("camera.json:3:9: 'fx' must be a
// number"); unknown members are ignored. Not re-entrant: the document is
// parsed in a static buffer (configuration is read at start-up).
Expected<Camera> loadCamera(const char *path);
// Writes every number in its shortest form that reads back exactly.
Status saveCamera(const char *path, const Camera &camera);

}  // namespace eigentrack
