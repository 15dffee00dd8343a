#pragma once
// Balance: a standing person keeps the centre of mass over the feet. The
// tracker uses it along the one floor direction the image barely sees,
// the floor's share of the optical axis (docs/tracker.md, "Balance").

#include <Eigen/Core>

#include "eigentrack/camera.hpp"
#include "eigentrack/capacity.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/skeleton.hpp"

namespace eigentrack {

// The world centre and the height of the bottom of every capsule end sphere
// (a, then b, of each capsule); the index of the lowest, −1 when there is
// none. A capsule on no joint gets HUGE_VAL.
int placeEndSpheres(const BodyShape &shape, const WorldPose &world, Eigen::Vector3d *centres, double *bottoms);

struct Balance {
    Eigen::Vector3d com = Eigen::Vector3d::Zero();    // centre of the capsules' volumes, world
    Eigen::Vector3d depth = Eigen::Vector3d::Zero();  // the floor's share of the optical axis, unit
    double offset = 0;                                // depth·(com − support), skeleton units
    double massTotal = 0;
    double supportWeight = 0;
    double masses[kMaxCapsules] = {};          // each capsule's volume
    double weights[2 * kMaxCapsules] = {};     // each end sphere's share of the support
};

// The support is the end spheres on the floor (y = floorHeight): full
// weight up to contactHeight above it, none from twice that. False when
// nothing touches the floor or the camera looks straight down. counted:
// per capsule, whether its mass and end spheres count (nullptr: all).
bool measureBalance(const BodyShape &shape, const WorldPose &world, const Camera &camera, const Eigen::Vector3d *ends,
                    const double *bottoms, double floorHeight, double contactHeight, Balance &out,
                    const bool *counted = nullptr);

// d offset / d θ under the increments of pose.hpp, the support's weights
// held (they change only where a sphere fades out of contact).
void balanceGradient(const Skeleton &skeleton, const ParameterLayout &layout, const BodyShape &shape,
                     const WorldPose &world, const Eigen::Vector3d *ends, const Balance &balance, PoseVector &g);

}  // namespace eigentrack
