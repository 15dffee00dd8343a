#include "eigentrack/surface_samples.hpp"

#include <algorithm>
#include <cmath>

namespace eigentrack {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Status generateSurfaceSamples(const BodyShape &shape, double spacing, SurfaceSample *out, int capacity, int &count)
{
    count = 0;
    if (!(spacing > 0)) return Status::error(EINVAL, "surface sample spacing must be positive");
    for (int ci = 0; ci < shape.count; ++ci) {
        const Capsule &c = shape.capsules[ci];
        const Eigen::Vector3d axisVec = c.b - c.a;
        const double length = axisVec.norm();
        // An orthonormal frame (d, e1, e2) around the axis; a zero-length
        // capsule is a sphere and any axis will do.
        const Eigen::Vector3d d = length > 1e-9 ? Eigen::Vector3d(axisVec / length) : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d e1 = d.unitOrthogonal();
        const Eigen::Vector3d e2 = d.cross(e1);
        const int around = std::clamp(static_cast<int>(std::lround(2 * kPi * c.radius / spacing)), 6, 64);
        const int along = std::max(1, static_cast<int>(std::lround(length / spacing)));
        // Caps are mostly buried in the neighbouring capsule: sample them half as densely.
        const int capRings = std::max(1, static_cast<int>(std::lround(0.25 * kPi * c.radius / spacing)));

        auto add = [&](const Eigen::Vector3d &centre, const Eigen::Vector3d &normal) -> bool {
            if (count >= capacity) return false;
            SurfaceSample &s = out[count++];
            s.capsule = static_cast<std::int16_t>(ci);
            s.joint = static_cast<std::int16_t>(c.joint);
            s.normal = normal.cast<float>();
            s.local = (centre + c.radius * normal).cast<float>();
            return true;
        };
        bool ok = true;
        for (int i = 0; i < along && ok; ++i) {
            const Eigen::Vector3d centre = c.a + (i + 0.5) / along * axisVec;
            const double phase = (i % 2) * kPi / around;  // stagger rings
            for (int k = 0; k < around && ok; ++k) {
                const double phi = 2 * kPi * k / around + phase;
                ok = add(centre, std::cos(phi) * e1 + std::sin(phi) * e2);
            }
        }
        // Caps: rings at polar angles from the rim towards each pole.
        for (int end = 0; end < 2 && ok; ++end) {
            const Eigen::Vector3d centre = end ? c.b : c.a;
            const Eigen::Vector3d pole = end ? d : Eigen::Vector3d(-d);
            for (int r = 0; r < capRings && ok; ++r) {
                const double theta = 0.5 * kPi * (r + 0.5) / capRings;  // from the rim (0) to the pole (π/2)
                const int n = std::max(1, static_cast<int>(std::lround(around * std::cos(theta))));
                for (int k = 0; k < n && ok; ++k) {
                    const double phi = 2 * kPi * (k + 0.5 * r) / n;
                    const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
                    ok = add(centre, std::cos(theta) * radial + std::sin(theta) * pole);
                }
            }
        }
        if (!ok)
            return Status::error(ERANGE, "capsule %d needs more than kMaxSurfaceSamples = %d surface samples at spacing %g",
                                 ci, capacity, spacing);
    }
    return Status::ok();
}

}  // namespace eigentrack
