#pragma once
// Scoring tracked motion against the truth, frame by frame (docs/evaluation.md):
// 3D position errors of joint origins and End Sites in millimetres, geodesic
// angle errors of joint rotations in degrees, and their statistics.

#include <iosfwd>
#include <string>
#include <vector>

#include "eigentrack/host/motion.hpp"

namespace eigentrack::host {

// A point whose position is scored: a joint's origin or one of its End Sites.
struct ScoredPoint {
    std::string name;  // the joint's name, or "<joint>_end" for its End Site
    int joint = -1;
    bool endSite = false;  // End Sites have a position but no rotation of their own
};

// The documented default set: from the body's root (ParameterLayout's root
// joint, so an extra root such as Bandai's joint_Root is left out) down,
// every joint whose origin does not coincide with its parent's in the rest
// pose (non-zero OFFSET; the body's root is always kept), then every End
// Site with a non-zero OFFSET.
std::vector<ScoredPoint> defaultScoredPoints(const Skeleton &skeleton);

// Looks up "Name" or "Name_end"; throws std::runtime_error for unknown names.
ScoredPoint scoredPointByName(const Skeleton &skeleton, const std::string &name);

struct EvaluationOptions {
    double mmPerUnit = 0;               // millimetres per skeleton unit; must be > 0
    std::vector<std::string> joints;    // score exactly these points; empty: defaultScoredPoints()
    std::vector<std::string> exclude;   // then leave these out
    int firstFrame = 0;                 // frame range, inclusive, 0-based
    int lastFrame = -1;                 // -1: the last frame
    bool allowLengthMismatch = false;   // score the common prefix instead of failing
};

struct ErrorStatistics {
    double mean = 0;
    double median = 0;
    double p95 = 0;
    double max = 0;
};

// Percentile p in [0, 100] with linear interpolation between closest ranks
// (numpy's default): position p/100·(n−1) in the sorted values. Throws
// std::invalid_argument on an empty list.
double percentile(std::vector<double> values, double p);
ErrorStatistics summarise(const std::vector<double> &values);

struct FrameErrors {
    int frame = 0;       // index in the MOTION of both files
    double time = 0;     // frame · truth frame time, seconds
    double mpjpeMm = 0;             // mean of positionMm
    double meanGlobalAngleDeg = 0;  // mean of globalAngleDeg
    double meanLocalAngleDeg = 0;   // mean of localAngleDeg
    std::vector<double> positionMm;      // per scored point (Evaluation::points)
    // The same after moving the tracked body so that its root (bodyRoot, scored
    // or not) sits on the true one: the posture's error without the root's
    // translation error, which a monocular tracker gets mostly from depth.
    std::vector<double> rootAlignedMm;
    double rootAlignedMpjpeMm = 0;       // mean of rootAlignedMm
    std::vector<double> globalAngleDeg;  // per rotation-scored joint (Evaluation::angleJoints)
    std::vector<double> localAngleDeg;
};

struct Evaluation {
    double mmPerUnit = 0;
    std::vector<ScoredPoint> points;  // scored for position
    std::vector<ScoredPoint> angleJoints;  // the joints among them, scored for rotation
    std::vector<FrameErrors> frames;
    ErrorStatistics mpjpeMm;          // over the frames' MPJPE
    ErrorStatistics rootAlignedMpjpeMm;  // over the frames' root-aligned MPJPE
    ErrorStatistics globalAngleDeg;   // over the frames' mean global angle error
    ErrorStatistics localAngleDeg;
    std::vector<double> pointMeanMm;  // per point, mean over the frames
    std::vector<double> jointMeanGlobalDeg;  // per angle joint
    std::vector<double> jointMeanLocalDeg;
    int truthFrameCount = 0;
    int trackedFrameCount = 0;
    bool lengthMismatch = false;  // only the common prefix was scored
};

// Throws std::runtime_error unless the two skeletons have the same joints:
// the same names and parents in the same order, End Sites on the same joints.
void checkSameSkeleton(const Skeleton &truth, const Skeleton &tracked);

// Compares two motions on the same skeleton (same joint names and parents,
// in the same order; offsets and channel lists may differ, each motion is
// posed on its own skeleton). Throws std::runtime_error for mismatched
// skeletons, frame counts (unless allowed), unknown names or bad ranges.
Evaluation evaluate(const Motion &truth, const Motion &tracked, const EvaluationOptions &options);

// Per-frame errors: frame,time,mpjpe_mm,angle_deg,local_angle_deg, then
// <point>_mm for every point, <joint>_deg and <joint>_local_deg for every
// angle joint.
void writeErrorsCsv(std::ostream &out, const Evaluation &evaluation);
// The summary statistics and per-joint means as a JSON object.
void writeSummaryJson(std::ostream &out, const Evaluation &evaluation);

// The n points with the largest mean position error, worst first, as
// indices into Evaluation::points.
std::vector<int> worstPoints(const Evaluation &evaluation, int n);

}  // namespace eigentrack::host
