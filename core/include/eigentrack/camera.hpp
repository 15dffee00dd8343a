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
    // keeping pixel centres consistent: u' = s·(u + 0.5) − 0.5.
    Camera scaled(double s) const;
    bool isInside(const Eigen::Vector2d &uv, double margin = 0) const;
};

// camera.json (docs/interfaces.md). Errors name the file and the line.
Expected<Camera> loadCamera(const char *path);
Status saveCamera(const char *path, const Camera &camera);

}  // namespace eigentrack
