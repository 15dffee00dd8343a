#include "eigentrack/shape.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "eigentrack/json.hpp"

namespace eigentrack {

namespace {

// The adult the unit estimate assumes, and anthropometric fractions of the
// standing height (Drillis & Contini) for what a BVH skeleton leaves out:
// the ankle joint stands above the sole, and a head without an End Site has
// its top unmarked.
constexpr double kAssumedHeightMm = 1700.0;
constexpr double kAnkleHeightFraction = 0.04;
constexpr double kHeadTopFraction = 0.12;

bool hasTorsoName(const char *name)
{
    static const char *const words[] = {"spine", "chest", "hips", "back", "pelvis", "torso", "abdomen", "waist"};
    for (const char *word : words)
        if (nameContains(name, word)) return true;
    return false;
}

// Straightened length from the root to every joint (the root's own OFFSET
// only places the body, so it does not count).
void chainLengths(const Skeleton &skeleton, double *length)
{
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        length[j] = joint.parent < 0 ? 0.0 : length[joint.parent] + joint.offset.norm();
    }
}

int commonAncestor(const Skeleton &skeleton, int a, int b)
{
    for (int j = a; j >= 0; j = skeleton.joint(j).parent)
        if (skeleton.isAncestorOrSelf(j, b)) return j;
    return -1;
}

double restVerticalExtent(const Skeleton &skeleton)
{
    Eigen::Vector3d position[kMaxJoints];
    double low = 0, high = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        position[j] = (joint.parent < 0 ? Eigen::Vector3d::Zero() : position[joint.parent]) + joint.offset;
        double y = position[j].y();
        if (j == 0) low = high = y;
        low = std::min(low, y);
        high = std::max(high, y);
        if (joint.hasEndSite) {
            y += joint.endSite.y();
            low = std::min(low, y);
            high = std::max(high, y);
        }
    }
    return high - low;
}

// Head top to foot along the bones, as if the body stood straight; 0 when
// the skeleton has no joint named like a head or a foot.
double straightenedHeight(const Skeleton &skeleton)
{
    double length[kMaxJoints];
    chainLengths(skeleton, length);
    int head = -1;
    for (int j = 0; j < skeleton.jointCount() && head < 0; ++j)
        if (nameContains(skeleton.joint(j).name, "head")) head = j;
    if (head < 0) return 0.0;

    double headTop = 0;
    for (int j = head; j < skeleton.jointCount(); ++j) {
        if (!skeleton.isAncestorOrSelf(head, j)) continue;
        const Joint &joint = skeleton.joint(j);
        const double end = joint.hasEndSite ? joint.endSite.norm() : 0.0;
        headTop = std::max(headTop, length[j] - length[head] + end);
    }

    auto isFoot = [&](int j) {
        return j >= 0 && (nameContains(skeleton.joint(j).name, "foot") ||
                          nameContains(skeleton.joint(j).name, "ankle"));
    };
    double chain = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        if (!isFoot(j) || isFoot(skeleton.joint(j).parent)) continue;  // the top joint of each foot
        const int top = commonAncestor(skeleton, head, j);
        if (top < 0 || top == j || top == head) continue;
        chain = std::max(chain, length[head] - length[top] + headTop + length[j] - length[top]);
    }
    if (chain <= 0) return 0.0;
    const double missing = kAnkleHeightFraction + (headTop > 0.02 * chain ? 0.0 : kHeadTopFraction);
    return chain / (1.0 - missing);
}

// ---------------------------------------------------------------------------
// Default capsules. Radii are proportional to bone length within bounds that
// are fractions of the standing height H, per kind of bone:
//
//   torso  r = 0.6·L  in [0.06, 0.085]·H  (bones from torso joints)
//   girdle r = 0.35·L in [0.04, 0.06]·H   (torso bones that lead into a
//          limb: hip and shoulder girdles, narrower than the trunk)
//   neck   r = 0.35·L in [0.025, 0.04]·H
//   head   r = 0.5·L  in [0.045, 0.06]·H, a near-sphere whose top reaches the head end
//   limb   r = 0.18·L for a joint hanging from a torso joint (thigh), 0.14·L
//          further out, in [0.02, 0.05]·H
//
// A torso joint is one named like spine/chest/hips/back/pelvis/torso/
// abdomen/waist, or a hub: a joint with three or more children that carries
// limbs (a chain of at least H/4 below it — which keeps a five-fingered hand
// out), where zero-OFFSET connectors (CMU's LHipJoint, LeftCollar) count as
// the joint they sit on. A leaf whose End Site is missing or zero (Bandai's
// Head, Hand_L, Toes_L) gets a capsule continuing its bone: 0.12·H long for a
// head, half its bone (within [0.03, 0.1]·H) otherwise — unless it only marks
// the end of its parent's bone (a name ending in "end", or a child of the
// head). Bones shorter than
// H/1000 (connectors) and the bone from an extra root whose only child has
// its own position channels (Bandai's joint_Root → Hips) get none.

enum class BoneKind { Torso, Girdle, Neck, Head, Limb };

struct ShapeRules {
    const Skeleton &skeleton;
    double height;
    double chainBelow[kMaxJoints];  // longest straightened chain below each joint

    ShapeRules(const Skeleton &s, double h) : skeleton(s), height(h)
    {
        for (int j = 0; j < kMaxJoints; ++j) chainBelow[j] = 0;
        for (int j = skeleton.jointCount() - 1; j >= 0; --j) {
            const Joint &joint = skeleton.joint(j);
            if (joint.hasEndSite) chainBelow[j] = std::max(chainBelow[j], joint.endSite.norm());
            if (joint.parent >= 0)
                chainBelow[joint.parent] = std::max(chainBelow[joint.parent], chainBelow[j] + joint.offset.norm());
        }
    }

    bool isZero(const Eigen::Vector3d &v) const { return v.norm() <= 1e-3 * height; }

    int carrier(int j) const
    {
        while (skeleton.joint(j).parent >= 0 && isZero(skeleton.joint(j).offset)) j = skeleton.joint(j).parent;
        return j;
    }

    bool isTorso(int j) const
    {
        if (j < 0) return false;
        const int c = carrier(j);
        if (hasTorsoName(skeleton.joint(j).name) || hasTorsoName(skeleton.joint(c).name)) return true;
        return skeleton.childCount(c) >= 3 && chainBelow[c] >= 0.25 * height;
    }

    bool isExtraRoot(int j) const
    {
        if (skeleton.joint(j).parent >= 0 || skeleton.childCount(j) != 1) return false;
        for (int c = j + 1; c < skeleton.jointCount(); ++c) {
            if (skeleton.joint(c).parent != j) continue;
            const Joint &child = skeleton.joint(c);
            for (int k = 0; k < child.channelCount; ++k)
                if (!isRotation(child.channels[k])) return true;
        }
        return false;
    }

    BoneKind kind(int j) const
    {
        if (isTorso(j)) return BoneKind::Torso;
        if (nameContains(skeleton.joint(j).name, "head")) return BoneKind::Head;
        if (nameContains(skeleton.joint(j).name, "neck")) return BoneKind::Neck;
        return BoneKind::Limb;
    }

    double clampH(double r, double low, double high) const
    {
        return std::min(std::max(r, low * height), high * height);
    }

    // The kind of the bone from joint j to its child (-1: its End Site).
    BoneKind boneKind(int j, int child) const
    {
        const BoneKind own = kind(j);
        if (own == BoneKind::Torso && child >= 0 && kind(child) == BoneKind::Limb) return BoneKind::Girdle;
        return own;
    }

    Capsule capsule(int j, int child, const Eigen::Vector3d &end) const
    {
        const double L = end.norm();
        Capsule c;
        c.joint = j;
        c.b = end;
        switch (boneKind(j, child)) {
        case BoneKind::Torso: c.radius = clampH(0.6 * L, 0.06, 0.085); break;
        case BoneKind::Girdle: c.radius = clampH(0.35 * L, 0.04, 0.06); break;
        case BoneKind::Neck: c.radius = clampH(0.35 * L, 0.025, 0.04); break;
        case BoneKind::Head:
            c.radius = clampH(0.5 * L, 0.045, 0.06);
            c.b = end * (std::max(L - c.radius, 0.5 * L) / L);
            c.a = 0.5 * c.b;
            break;
        case BoneKind::Limb: {
            const int parent = skeleton.joint(j).parent;
            const double k = parent >= 0 && isTorso(parent) ? 0.18 : 0.14;
            c.radius = clampH(k * L, 0.02, 0.05);
            break;
        }
        }
        return c;
    }
};

constexpr int kMaxDefaultCandidates = 2 * kMaxJoints;

// A leaf that only marks where its parent's bone ends ("HeadTop_End",
// "LeftToe_End") already has its volume in the parent's capsule.
bool isMarker(const Skeleton &skeleton, int j)
{
    const char *name = skeleton.joint(j).name;
    const std::size_t n = std::strlen(name);
    const bool endsWithEnd = n >= 3 && std::tolower(static_cast<unsigned char>(name[n - 3])) == 'e' &&
                             std::tolower(static_cast<unsigned char>(name[n - 2])) == 'n' &&
                             std::tolower(static_cast<unsigned char>(name[n - 1])) == 'd';
    return endsWithEnd || nameContains(skeleton.joint(skeleton.joint(j).parent).name, "head");
}

// Every default capsule in file order; returns how many.
int defaultCapsules(const Skeleton &skeleton, Capsule *out)
{
    const double height = estimateBodyHeight(skeleton);
    if (!(height > 0)) return 0;
    const ShapeRules rules(skeleton, height);
    int n = 0;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        const bool extraRoot = rules.isExtraRoot(j);
        int children = 0;
        for (int c = j + 1; c < skeleton.jointCount(); ++c) {
            if (skeleton.joint(c).parent != j) continue;
            ++children;
            if (!extraRoot && !rules.isZero(skeleton.joint(c).offset))
                out[n++] = rules.capsule(j, c, skeleton.joint(c).offset);
        }
        if (joint.hasEndSite && !rules.isZero(joint.endSite)) {
            out[n++] = rules.capsule(j, -1, joint.endSite);
        } else if (children == 0 && joint.parent >= 0 && !rules.isZero(joint.offset) && !isMarker(skeleton, j)) {
            const double bone = joint.offset.norm();
            const double length = rules.kind(j) == BoneKind::Head
                                      ? kHeadTopFraction * height
                                      : std::min(std::max(0.5 * bone, 0.03 * height), 0.1 * height);
            out[n++] = rules.capsule(j, -1, joint.offset * (length / bone));
        }
    }
    return n;
}

double capsuleSize(const Capsule &c) { return (c.b - c.a).norm() + 2 * c.radius; }

// ---------------------------------------------------------------------------
// shape.json

struct NamedUnit {
    const char *name;
    double mm;
};
constexpr NamedUnit kUnits[] = {{"mm", 1.0}, {"cm", 10.0}, {"m", 1000.0}, {"in", 25.4}};

Status readJointName(const JsonValue &value, char (&name)[kMaxJointNameLength])
{
    if (!value.isString()) return value.fail(EINVAL, "must be a string (a joint name)");
    if (value.stringLength() >= kMaxJointNameLength)
        return value.fail(EINVAL, "is no joint of the skeleton (longer than kMaxJointNameLength - 1 = %d bytes)",
                          kMaxJointNameLength - 1);
    return value.getString(name, kMaxJointNameLength);
}

Status readUnits(const JsonValue &root, const Skeleton &skeleton, double &mmPerUnit)
{
    const JsonValue explicitScale = root.member("mm_per_unit");
    const JsonValue units = root.member("units");
    if (explicitScale.exists()) {
        ET_TRY(explicitScale.getNumber(mmPerUnit));
        if (!(mmPerUnit > 0)) return explicitScale.fail(EINVAL, "must be positive");
    }
    if (units.exists()) {
        double named = 0;
        for (const NamedUnit &unit : kUnits)
            if (units.equals(unit.name)) named = unit.mm;
        if (named == 0) return units.fail(EINVAL, "must be one of \"mm\", \"cm\", \"m\", \"in\"");
        if (!explicitScale.exists()) mmPerUnit = named;
    }
    if (!explicitScale.exists() && !units.exists()) mmPerUnit = estimateMmPerUnit(skeleton);
    return Status::ok();
}

Status readSegment(const JsonValue &segment, const Skeleton &skeleton, Capsule &capsule)
{
    if (!segment.isObject()) return segment.fail(EINVAL, "must be an object with 'joint', 'to' and 'radius'");
    JsonValue value;
    char name[kMaxJointNameLength];
    ET_TRY(segment.require("joint", value));
    ET_TRY(readJointName(value, name));
    const int joint = skeleton.find(name);
    if (joint < 0) return value.fail(EINVAL, "is '%s', which is no joint of the skeleton", name);
    const Joint &j = skeleton.joint(joint);
    capsule.joint = joint;

    capsule.a.setZero();
    const JsonValue from = segment.member("from");
    if (from.exists()) ET_TRY(from.getNumbers(capsule.a.data(), 3));

    Eigen::Vector3d end;
    JsonValue to;
    ET_TRY(segment.require("to", to));
    if (to.isString()) {
        char child[kMaxJointNameLength];
        ET_TRY(readJointName(to, child));
        const int c = skeleton.find(child);
        if (std::strcmp(child, "End Site") == 0) {
            if (!j.hasEndSite) return to.fail(EINVAL, "is 'End Site', but '%s' has none", name);
            end = j.endSite;
        } else if (c < 0) {
            return to.fail(EINVAL, "is '%s', which is no joint of the skeleton", child);
        } else if (skeleton.joint(c).parent != joint) {
            return to.fail(EINVAL, "is '%s', which is not a child of '%s'", child, name);
        } else {
            end = skeleton.joint(c).offset;
        }
    } else if (to.isArray()) {
        ET_TRY(to.getNumbers(end.data(), 3));
    } else {
        return to.fail(EINVAL, "must be a child joint's name or an [x, y, z] point");
    }

    const JsonValue length = segment.member("length");
    if (length.exists()) {
        double l = 0;
        ET_TRY(length.getNumber(l));
        if (!(l > 0)) return length.fail(EINVAL, "must be positive");
        // A zero direction continues the joint's own bone (a hand beyond
        // its wrist, a head above its neck).
        Eigen::Vector3d direction = end;
        if (direction.norm() == 0) direction = j.offset;
        if (direction.norm() == 0)
            return to.fail(EINVAL, "is a zero direction and '%s' has a zero OFFSET to continue", name);
        capsule.b = capsule.a + l * direction.normalized();
    } else {
        capsule.b = end;
    }

    ET_TRY(segment.require("radius", value));
    ET_TRY(value.getNumber(capsule.radius));
    if (!(capsule.radius > 0)) return value.fail(EINVAL, "must be positive");
    return Status::ok();
}

}  // namespace

double estimateBodyHeight(const Skeleton &skeleton)
{
    return std::max(restVerticalExtent(skeleton), straightenedHeight(skeleton));
}

double estimateMmPerUnit(const Skeleton &skeleton)
{
    const double height = estimateBodyHeight(skeleton);
    return height > 0 ? kAssumedHeightMm / height : 10.0;
}

Status defaultShape(const Skeleton &skeleton, BodyShape &shape)
{
    Capsule candidates[kMaxDefaultCandidates];
    const int n = defaultCapsules(skeleton, candidates);
    if (n > kMaxCapsules)
        return Status::error(ERANGE, "the default shape of this skeleton needs %d capsules, more than kMaxCapsules = %d",
                             n, kMaxCapsules);
    shape = BodyShape();
    shape.mmPerUnit = estimateMmPerUnit(skeleton);
    shape.count = n;
    for (int i = 0; i < n; ++i) shape.capsules[i] = candidates[i];
    return Status::ok();
}

BodyShape defaultShape(const Skeleton &skeleton)
{
    Capsule candidates[kMaxDefaultCandidates];
    int n = defaultCapsules(skeleton, candidates);
    // Too many bones: drop the smallest capsules (fingers, toes) first, in
    // place, keeping the file order of the rest.
    while (n > kMaxCapsules) {
        int smallest = 0;
        for (int i = 1; i < n; ++i)
            if (capsuleSize(candidates[i]) < capsuleSize(candidates[smallest])) smallest = i;
        for (int i = smallest; i + 1 < n; ++i) candidates[i] = candidates[i + 1];
        --n;
    }
    BodyShape shape;
    shape.mmPerUnit = estimateMmPerUnit(skeleton);
    shape.count = n;
    for (int i = 0; i < n; ++i) shape.capsules[i] = candidates[i];
    return shape;
}

Expected<BodyShape> loadShape(const char *path, const Skeleton &skeleton)
{
    static JsonDocument document;
    ET_TRY(document.loadFile(path));
    const JsonValue root = document.root();
    if (!root.isObject()) return root.fail(EINVAL, "shape file must hold a JSON object");

    BodyShape shape;
    ET_TRY(readUnits(root, skeleton, shape.mmPerUnit));
    JsonValue segments;
    ET_TRY(root.require("segments", segments));
    if (!segments.isArray()) return segments.fail(EINVAL, "must be an array of segments");
    if (segments.size() == 0) return segments.fail(EINVAL, "must hold at least one segment");
    if (segments.size() > kMaxCapsules)
        return segments.fail(ERANGE, "has %d segments, more than kMaxCapsules = %d", segments.size(), kMaxCapsules);
    for (int i = 0; i < segments.size(); ++i) ET_TRY(readSegment(segments[i], skeleton, shape.capsules[i]));
    shape.count = segments.size();
    return shape;
}

Status saveShape(const char *path, const Skeleton &skeleton, const BodyShape &shape)
{
    if (shape.count < 0 || shape.count > kMaxCapsules)
        return Status::error(ERANGE, "%s: shape has %d capsules (kMaxCapsules = %d)", path, shape.count, kMaxCapsules);
    for (int i = 0; i < shape.count; ++i) {
        const int joint = shape.capsules[i].joint;
        if (joint < 0 || joint >= skeleton.jointCount())
            return Status::error(EINVAL, "%s: capsule %d belongs to joint %d, but the skeleton has %d joints", path,
                                 i, joint, skeleton.jointCount());
    }
    static char text[kMaxJsonBytes];
    JsonWriter json(text, sizeof(text), 2);
    json.beginObject();
    for (const NamedUnit &unit : kUnits) {
        if (shape.mmPerUnit == unit.mm) {
            json.key("units");
            json.string(unit.name);
        }
    }
    json.key("mm_per_unit");
    json.number(shape.mmPerUnit);
    json.key("segments");
    json.beginArray();
    for (int i = 0; i < shape.count; ++i) {
        const Capsule &c = shape.capsules[i];
        json.beginObject(true);
        json.key("joint");
        json.string(skeleton.joint(c.joint).name);
        if (!c.a.isZero(0)) {
            json.key("from");
            json.numbers(c.a.data(), 3);
        }
        json.key("to");
        json.numbers(c.b.data(), 3);
        json.key("radius");
        json.number(c.radius);
        json.endObject();
    }
    json.endArray();
    json.endObject();
    return json.saveAs(path);
}

}  // namespace eigentrack
