#include "eigentrack/capsule_geometry.hpp"

#include <cmath>

namespace eigentrack {

namespace {

// Entry of the ray into the sphere (centre, r); false when it misses.
bool intersectSphere(const Eigen::Vector3d &o, const Eigen::Vector3d &d, const Eigen::Vector3d &centre, double r,
                     double &t)
{
    const Eigen::Vector3d oc = o - centre;
    const double b = oc.dot(d);
    const double c = oc.squaredNorm() - r * r;
    const double disc = b * b - c;
    if (disc < 0) return false;
    t = -b - std::sqrt(disc);
    return true;
}

}  // namespace

bool intersectRayCapsule(const Eigen::Vector3d &origin, const Eigen::Vector3d &direction, const CapsuleGeometry &capsule,
                         double tMin, double &tHit, Eigen::Vector3d *normal)
{
    // A capsule is convex, so the first surface point along the ray is the
    // smallest entry over the cylinder (clipped to the segment) and the two
    // end spheres.
    const Eigen::Vector3d axis = capsule.b - capsule.a;
    const double length2 = axis.squaredNorm();
    const double r = capsule.radius;
    double best = INFINITY;
    Eigen::Vector3d bestCentre = capsule.a;  // the axis point whose distance gives the normal

    if (length2 > 1e-24) {
        const Eigen::Vector3d oa = origin - capsule.a;
        const double ad = axis.dot(direction), aoa = axis.dot(oa);
        const double qa = length2 - ad * ad;
        const double qb = length2 * oa.dot(direction) - aoa * ad;
        const double qc = length2 * oa.squaredNorm() - aoa * aoa - r * r * length2;
        const double disc = qb * qb - qa * qc;
        if (qa > 1e-24 && disc >= 0) {
            const double t = (-qb - std::sqrt(disc)) / qa;
            const double s = (aoa + t * ad) / length2;
            if (s >= 0 && s <= 1 && t > tMin) {
                best = t;
                bestCentre = capsule.a + s * axis;
            }
        }
    }
    double t;
    if (intersectSphere(origin, direction, capsule.a, r, t) && t > tMin && t < best) {
        best = t;
        bestCentre = capsule.a;
    }
    if (intersectSphere(origin, direction, capsule.b, r, t) && t > tMin && t < best) {
        best = t;
        bestCentre = capsule.b;
    }
    if (!(best < INFINITY)) return false;
    tHit = best;
    if (normal) *normal = (origin + best * direction - bestCentre) / r;
    return true;
}

}  // namespace eigentrack
