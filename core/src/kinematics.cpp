#include "eigentrack/kinematics.hpp"

namespace eigentrack {

void forwardKinematics(const Skeleton &skeleton, const Pose &pose, WorldPose &world)
{
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const RigidTransform local{pose.rotation[j].toRotationMatrix(), pose.translation[j]};
        const int parent = skeleton.joint(j).parent;
        world.joint[j] = parent < 0 ? local : world.joint[parent] * local;
    }
}

void pointJacobian(const Skeleton &skeleton, const ParameterLayout &layout, const WorldPose &world, int joint,
                   const Eigen::Vector3d &pWorld, PointJacobian &J)
{
    J.setZero(3, layout.count());
    const int root = layout.rootJoint();
    // R_j ← R_j·exp(ω) moves p by (R^w_j·ω) × (p − o_j): column a is
    // R^w_j e_a × (p − o_j). Only the chain from the joint up to the root acts.
    for (int j = joint; j >= 0; j = skeleton.joint(j).parent) {
        const int offset = layout.rotationOffset(j);
        if (offset >= 0) {
            const Eigen::Vector3d lever = pWorld - world.joint[j].t;
            for (int a = 0; a < 3; ++a) J.col(offset + a) = world.joint[j].R.col(a).cross(lever);
        }
        if (j == root) break;
    }
    if (layout.translationOffset() >= 0 && skeleton.isAncestorOrSelf(root, joint)) {
        const int parent = skeleton.joint(root).parent;
        J.middleCols<3>(layout.translationOffset()) =
            parent < 0 ? Eigen::Matrix3d::Identity() : world.joint[parent].R;
    }
}

}  // namespace eigentrack
