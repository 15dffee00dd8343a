#include "eigentrack/host/body_parts.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace eigentrack::host {

namespace {

struct SideName {
    BodySide side = BodySide::Centre;
    std::string counterpart;
    bool needsCounterpart = false;  // a bare lower-case l/r prefix proves nothing alone
};

std::string lower(const std::string &text)
{
    std::string out = text;
    for (char &c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

bool isUpper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }

// `word` ("left"/"right") spelt with the letter case of the `length`
// characters of `name` at `at`: Left → Right, LEFT → RIGHT, left → right.
std::string withCaseOf(const std::string &name, std::size_t at, std::size_t length, const std::string &word)
{
    const bool first = isUpper(name[at]);
    const bool all = first && length > 1 && isUpper(name[at + 1]);
    std::string out = word;
    for (std::size_t i = 0; i < out.size(); ++i)
        if (all || (first && i == 0)) out[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[i])));
    return out;
}

char swapSideLetter(char c)
{
    switch (c) {
    case 'L': return 'R';
    case 'R': return 'L';
    case 'l': return 'r';
    default: return 'l';
    }
}

BodySide sideOfLetter(char c) { return (c == 'L' || c == 'l') ? BodySide::Left : BodySide::Right; }

bool isSideLetter(char c) { return c == 'L' || c == 'R' || c == 'l' || c == 'r'; }

SideName parseSideName(const std::string &name)
{
    SideName result;
    const std::string folded = lower(name);
    const char *words[2] = {"left", "right"};
    for (int w = 0; w < 2; ++w) {
        const std::size_t at = folded.find(words[w]);
        if (at == std::string::npos) continue;
        const std::size_t length = std::string(words[w]).size();
        result.side = w == 0 ? BodySide::Left : BodySide::Right;
        result.counterpart = name.substr(0, at) + withCaseOf(name, at, length, words[1 - w]) + name.substr(at + length);
        return result;
    }
    const std::size_t n = name.size();
    // Hand_L, hand.l, Hand-L
    if (n >= 3 && (name[n - 2] == '_' || name[n - 2] == '.' || name[n - 2] == '-') && isSideLetter(name[n - 1])) {
        result.side = sideOfLetter(name[n - 1]);
        result.counterpart = name.substr(0, n - 1) + swapSideLetter(name[n - 1]);
        return result;
    }
    // "Bip01 L Thigh" (3ds Max)
    for (std::size_t i = 1; i + 2 < n; ++i)
        if (name[i - 1] == ' ' && (name[i] == 'L' || name[i] == 'R') && name[i + 1] == ' ') {
            result.side = sideOfLetter(name[i]);
            result.counterpart = name;
            result.counterpart[i] = swapSideLetter(name[i]);
            return result;
        }
    // LHipJoint, RFingers
    if (n >= 2 && (name[0] == 'L' || name[0] == 'R') && isUpper(name[1])) {
        result.side = sideOfLetter(name[0]);
        result.counterpart = swapSideLetter(name[0]) + name.substr(1);
        return result;
    }
    // lhand, rhand: only with the counterpart present
    if (n >= 2 && (name[0] == 'l' || name[0] == 'r')) {
        result.side = sideOfLetter(name[0]);
        result.counterpart = swapSideLetter(name[0]) + name.substr(1);
        result.needsCounterpart = true;
    }
    return result;
}

int depthOf(const Skeleton &skeleton, int joint)
{
    int depth = 0;
    for (int j = skeleton.joint(joint).parent; j >= 0; j = skeleton.joint(j).parent) ++depth;
    return depth;
}

std::vector<int> subtreeOf(const Skeleton &skeleton, int root)
{
    std::vector<int> joints;
    for (int j = 0; j < skeleton.jointCount(); ++j)
        if (skeleton.isAncestorOrSelf(root, j)) joints.push_back(j);
    return joints;
}

int countNamed(const Skeleton &skeleton, const std::vector<int> &joints, const std::vector<const char *> &words)
{
    int count = 0;
    for (int j : joints)
        for (const char *w : words)
            if (nameContains(skeleton.joint(j).name, w)) {
                ++count;
                break;
            }
    return count;
}

const std::vector<const char *> kArmWords = {"hand", "wrist", "elbow", "arm", "shoulder", "collar", "clavicle",
                                             "finger", "thumb"};
const std::vector<const char *> kLegWords = {"foot", "ankle", "knee", "leg", "hip", "toe", "thigh", "femur",
                                             "tibia", "calf"};

int limbRoot(const Skeleton &skeleton, BodySide side, bool arm)
{
    struct Candidate {
        int joint;
        int depth;
        int armScore;
        int legScore;
    };
    std::vector<Candidate> candidates;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const int parent = skeleton.joint(j).parent;
        if (parent < 0 || jointSide(skeleton, j) != side || jointSide(skeleton, parent) == side) continue;
        const std::vector<int> subtree = subtreeOf(skeleton, j);
        candidates.push_back({j, depthOf(skeleton, j), countNamed(skeleton, subtree, kArmWords),
                              countNamed(skeleton, subtree, kLegWords)});
    }
    const char *sideName = side == BodySide::Left ? "left" : "right";
    const char *limbName = arm ? "arm" : "leg";
    // By name: the candidate whose subtree most clearly speaks of this limb.
    int best = -1, bestMargin = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
        const int margin = arm ? candidates[c].armScore - candidates[c].legScore
                               : candidates[c].legScore - candidates[c].armScore;
        if (margin > bestMargin) {
            bestMargin = margin;
            best = static_cast<int>(c);
        }
    }
    if (best >= 0) return candidates[static_cast<std::size_t>(best)].joint;
    // By structure: of exactly two limbs on a side, the arm hangs further from the root.
    if (candidates.size() == 2) {
        const bool firstDeeper = candidates[0].depth > candidates[1].depth;
        if (candidates[0].depth != candidates[1].depth) return candidates[(firstDeeper == arm) ? 0 : 1].joint;
    }
    throw std::runtime_error(std::string("cannot find the ") + sideName + " " + limbName +
                             " of the skeleton: no " + sideName + "-side joint chain whose names speak of an " +
                             limbName + " (and not two chains on that side to tell apart by depth)");
}

int headNeckRoot(const Skeleton &skeleton)
{
    for (const char *word : {"neck", "head"}) {
        int best = -1;
        for (int j = 0; j < skeleton.jointCount(); ++j)
            if (skeleton.joint(j).parent >= 0 && jointSide(skeleton, j) == BodySide::Centre &&
                nameContains(skeleton.joint(j).name, word) &&
                (best < 0 || depthOf(skeleton, j) < depthOf(skeleton, best)))
                best = j;
        if (best >= 0) return best;
    }
    throw std::runtime_error("cannot find the head and neck of the skeleton: no centre joint named neck or head");
}

}  // namespace

BodySide jointSide(const Skeleton &skeleton, int joint)
{
    const SideName parsed = parseSideName(skeleton.joint(joint).name);
    if (parsed.needsCounterpart && skeleton.find(parsed.counterpart.c_str()) < 0) return BodySide::Centre;
    return parsed.side;
}

int counterpartJoint(const Skeleton &skeleton, int joint)
{
    const SideName parsed = parseSideName(skeleton.joint(joint).name);
    if (parsed.side == BodySide::Centre) return -1;
    return skeleton.find(parsed.counterpart.c_str());
}

const char *bodyPartName(BodyPart part)
{
    switch (part) {
    case BodyPart::LeftArm: return "left arm";
    case BodyPart::RightArm: return "right arm";
    case BodyPart::LeftLeg: return "left leg";
    case BodyPart::RightLeg: return "right leg";
    case BodyPart::HeadNeck: return "head and neck";
    }
    return "?";
}

int bodyPartRoot(const Skeleton &skeleton, BodyPart part)
{
    switch (part) {
    case BodyPart::LeftArm: return limbRoot(skeleton, BodySide::Left, true);
    case BodyPart::RightArm: return limbRoot(skeleton, BodySide::Right, true);
    case BodyPart::LeftLeg: return limbRoot(skeleton, BodySide::Left, false);
    case BodyPart::RightLeg: return limbRoot(skeleton, BodySide::Right, false);
    case BodyPart::HeadNeck: return headNeckRoot(skeleton);
    }
    throw std::logic_error("unknown body part");
}

std::vector<int> bodyPartJoints(const Skeleton &skeleton, BodyPart part)
{
    const int root = bodyPartRoot(skeleton, part);
    std::vector<int> joints;
    for (int j : subtreeOf(skeleton, root)) {
        if (part == BodyPart::HeadNeck) {
            // A shoulder that hangs from the neck belongs to its arm, not to the head.
            bool belowSideJoint = false;
            for (int a = j; a != root; a = skeleton.joint(a).parent)
                if (jointSide(skeleton, a) != BodySide::Centre) belowSideJoint = true;
            if (belowSideJoint) continue;
        }
        joints.push_back(j);
    }
    return joints;
}

BodyMask bodyMaskByName(const std::string &name)
{
    static const std::vector<BodyMask> kMasks = {
        {"left-arm", {BodyPart::LeftArm}},
        {"right-arm", {BodyPart::RightArm}},
        {"left-leg", {BodyPart::LeftLeg}},
        {"right-leg", {BodyPart::RightLeg}},
        {"both-arms", {BodyPart::LeftArm, BodyPart::RightArm}},
        {"both-legs", {BodyPart::LeftLeg, BodyPart::RightLeg}},
        {"head-neck", {BodyPart::HeadNeck}},
    };
    std::string known;
    for (const BodyMask &mask : kMasks) {
        if (mask.name == name) return mask;
        known += (known.empty() ? "" : ", ") + mask.name;
    }
    throw std::runtime_error("unknown body mask '" + name + "' (known: " + known + ")");
}

std::vector<BodyMask> defaultBodyMasks()
{
    return {bodyMaskByName("left-arm"), bodyMaskByName("right-leg"), bodyMaskByName("both-arms"),
            bodyMaskByName("head-neck")};
}

std::vector<int> bodyMaskJoints(const Skeleton &skeleton, const BodyMask &mask)
{
    std::vector<int> joints;
    for (BodyPart part : mask.parts)
        for (int j : bodyPartJoints(skeleton, part))
            if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
    std::sort(joints.begin(), joints.end());
    return joints;
}

}  // namespace eigentrack::host
