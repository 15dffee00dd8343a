#include "eigentrack/balance.hpp"

#include <algorithm>
#include <cmath>

namespace eigentrack {

namespace {

Eigen::Vector3d capsuleCentre(const Capsule &capsule, const WorldPose &world)
{
    return world.joint[capsule.joint].apply(0.5 * (capsule.a + capsule.b));
}

}  // namespace

int placeEndSpheres(const BodyShape &shape, const WorldPose &world, Eigen::Vector3d *centres, double *bottoms)
{
    int lowest = -1;
    for (int c = 0; c < shape.count; ++c) {
        const Capsule &capsule = shape.capsules[c];
        for (int e = 0; e < 2; ++e) {
            const int i = 2 * c + e;
            bottoms[i] = HUGE_VAL;
            centres[i].setZero();
            if (capsule.joint < 0) continue;
            centres[i] = world.joint[capsule.joint].apply(e ? capsule.b : capsule.a);
            bottoms[i] = centres[i].y() - capsule.radius;
            if (lowest < 0 || bottoms[i] < bottoms[lowest]) lowest = i;
        }
    }
    return lowest;
}

bool measureBalance(const BodyShape &shape, const WorldPose &world, const Camera &camera, const Eigen::Vector3d *ends,
                    const double *bottoms, double floorHeight, double contactHeight, Balance &out,
                    const bool *counted)
{
    out = Balance();
    if (contactHeight <= 0) return false;
    Eigen::Vector3d support = Eigen::Vector3d::Zero();
    for (int i = 0; i < 2 * shape.count; ++i) {
        if (bottoms[i] == HUGE_VAL || (counted && !counted[i / 2])) continue;
        out.weights[i] = std::clamp(2.0 - (bottoms[i] - floorHeight) / contactHeight, 0.0, 1.0);
        support += out.weights[i] * ends[i];
        out.supportWeight += out.weights[i];
    }
    if (out.supportWeight <= 0) return false;  // in the air: nothing to balance on
    support /= out.supportWeight;
    for (int c = 0; c < shape.count; ++c) {
        const Capsule &capsule = shape.capsules[c];
        if (capsule.joint < 0 || (counted && !counted[c])) continue;
        const double r = capsule.radius;
        out.masses[c] = M_PI * r * r * ((capsule.b - capsule.a).norm() + 4.0 / 3.0 * r);
        out.com += out.masses[c] * capsuleCentre(capsule, world);
        out.massTotal += out.masses[c];
    }
    if (out.massTotal <= 0) return false;
    out.com /= out.massTotal;
    out.depth = camera.R.row(2).transpose();
    out.depth.y() = 0;
    if (out.depth.norm() < 1e-6) return false;  // looking straight down: the image sees both floor axes
    out.depth.normalize();
    out.offset = out.depth.dot(out.com - support);
    return true;
}

void balanceGradient(const Skeleton &skeleton, const ParameterLayout &layout, const BodyShape &shape,
                     const WorldPose &world, const Eigen::Vector3d *ends, const Balance &balance, PoseVector &g)
{
    g.setZero(layout.count());
    if (balance.massTotal <= 0 || balance.supportWeight <= 0) return;
    PointJacobian J;
    for (int c = 0; c < shape.count; ++c) {
        if (balance.masses[c] <= 0) continue;
        const Capsule &capsule = shape.capsules[c];
        pointJacobian(skeleton, layout, world, capsule.joint, capsuleCentre(capsule, world), J);
        g.noalias() += (balance.masses[c] / balance.massTotal) * (J.transpose() * balance.depth);
    }
    for (int i = 0; i < 2 * shape.count; ++i) {
        if (balance.weights[i] <= 0) continue;
        pointJacobian(skeleton, layout, world, shape.capsules[i / 2].joint, ends[i], J);
        g.noalias() -= (balance.weights[i] / balance.supportWeight) * (J.transpose() * balance.depth);
    }
}

}  // namespace eigentrack
