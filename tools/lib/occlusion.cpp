#include "eigentrack/host/occlusion.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "eigentrack/json.hpp"

namespace eigentrack::host {
namespace {

std::string jsonEscaped(const char *text)
{
    std::string out;
    for (const char *c = text; *c; ++c) {
        if (*c == '"' || *c == '\\') out += '\\';
        out += *c;
    }
    return out;
}

// A piece of the file handed to the core's JSON reader on its own, and
// where it starts, so that messages can name the place in the whole file.
struct Piece {
    std::size_t begin = 0, end = 0;
};

void lineAndColumn(const std::string &text, std::size_t offset, int &line, int &column)
{
    line = 1;
    std::size_t lineStart = 0;
    for (std::size_t i = 0; i < offset && i < text.size(); ++i)
        if (text[i] == '\n') ++line, lineStart = i + 1;
    column = static_cast<int>(offset - lineStart) + 1;
}

// The core's "<name>:<line>:<column>: what" for a piece, moved to the
// piece's place in the file.
std::string placed(const std::string &message, const std::string &name, int line, int column)
{
    if (message.compare(0, name.size() + 1, name + ":") != 0) return message;
    char *end = nullptr;
    const char *p = message.c_str() + name.size() + 1;
    const long l = std::strtol(p, &end, 10);
    if (end == p || *end != ':') return message;
    const char *q = end + 1;
    const long c = std::strtol(q, &end, 10);
    if (end == q) return message;
    const long fileLine = l + line - 1, fileColumn = l == 1 ? c + column - 1 : c;
    return name + ":" + std::to_string(fileLine) + ":" + std::to_string(fileColumn) + end;
}

// The direct children of the array or object that opens at `open`:
// ranges between its commas at depth one, strings skipped. Sets `close` to
// the offset of the matching bracket.
std::vector<Piece> children(const std::string &text, std::size_t open, std::size_t &close, const std::string &name)
{
    std::vector<Piece> pieces;
    int depth = 0;
    bool inString = false;
    std::size_t start = open + 1;
    for (std::size_t i = open; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\') ++i;
            else if (c == '"') inString = false;
            continue;
        }
        if (c == '"') inString = true;
        else if (c == '{' || c == '[') ++depth;
        else if (c == '}' || c == ']') {
            if (--depth == 0) {
                if (text.find_first_not_of(" \t\r\n", start) < i) pieces.push_back({start, i});
                close = i;
                return pieces;
            }
        } else if (c == ',' && depth == 1) {
            pieces.push_back({start, i});
            start = i + 1;
        }
    }
    int line, column;
    lineAndColumn(text, open, line, column);
    throw std::runtime_error(name + ":" + std::to_string(line) + ":" + std::to_string(column) +
                             ": this bracket is never closed");
}

// Parses text[piece] on its own (wrapped in braces when it is an object
// member), throwing with the file's line and column.
void parsePiece(JsonDocument &document, const std::string &text, const Piece &piece, bool member,
                const std::string &name)
{
    const std::string body = member ? "{" + text.substr(piece.begin, piece.end - piece.begin) + "}"
                                    : text.substr(piece.begin, piece.end - piece.begin);
    int line, column;
    lineAndColumn(text, piece.begin, line, column);
    if (member) --column;  // the added brace
    const Status status = document.parse(body.data(), body.size(), name.c_str());
    if (!status.isOk()) throw std::runtime_error(placed(status.message(), name, line, column));
}

void check(const Status &status, const std::string &name, const std::string &text, const Piece &piece, bool member)
{
    if (status.isOk()) return;
    int line, column;
    lineAndColumn(text, piece.begin, line, column);
    if (member) --column;
    throw std::runtime_error(placed(status.message(), name, line, column));
}

}  // namespace

bool OcclusionTruth::isHidden(int frame, int joint) const
{
    if (frame < 0 || frame >= static_cast<int>(frames.size())) return false;
    for (const HiddenJoint &h : frames[frame])
        if (h.joint == joint) return true;
    return false;
}

OcclusionTruth loadOcclusion(const std::string &path, const Skeleton &skeleton)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    const std::size_t open = text.find_first_not_of(" \t\r\n");
    if (open == std::string::npos || text[open] != '{')
        throw std::runtime_error(path + ":1:1: occlusion.json must hold one JSON object");
    std::size_t close = 0;
    const std::vector<Piece> members = children(text, open, close, path);

    auto document = std::make_unique<JsonDocument>();
    OcclusionTruth truth;
    bool haveFrames = false;
    for (const Piece &member : members) {
        const std::size_t keyStart = text.find_first_not_of(" \t\r\n", member.begin);
        if (text.compare(keyStart, 8, "\"frames\"") != 0) {
            parsePiece(*document, text, member, true, path);
            const JsonValue root = document->root();
            if (root.memberKey(0).equals("thresholds")) {
                const JsonValue t = root.memberValue(0);
                check(t.member("in_frame").getNumber(truth.thresholds.inFrame, 0, 1), path, text, member, true);
                check(t.member("visible").getNumber(truth.thresholds.visible, 0, 1), path, text, member, true);
            }
            continue;
        }
        const std::size_t array = text.find_first_not_of(" \t\r\n:", keyStart + 8);
        if (array >= member.end || text[array] != '[' || text.find(':', keyStart + 8) > array) {
            int line, column;
            lineAndColumn(text, keyStart, line, column);
            throw std::runtime_error(path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                                     ": 'frames' must be an array");
        }
        haveFrames = true;
        std::size_t arrayEnd = 0;
        for (const Piece &element : children(text, array, arrayEnd, path)) {
            parsePiece(*document, text, element, false, path);
            const JsonValue frame = document->root();
            const int index = static_cast<int>(truth.frames.size());
            int number = -1;
            check(frame.member("frame").getInteger(number, 0, 1 << 30), path, text, element, false);
            if (number != index)
                check(frame.member("frame").fail(EINVAL, "is %d, expected %d (frames in order from 0)", number, index),
                      path, text, element, false);
            const JsonValue list = frame.member("hidden");
            if (!list.isArray()) check(frame.fail(EINVAL, "needs a 'hidden' array"), path, text, element, false);
            std::vector<HiddenJoint> hidden;
            for (int i = 0; i < list.size(); ++i) {
                const JsonValue item = list[i];
                char name[kMaxJointNameLength];
                JsonValue value;
                check(item.require("joint", value), path, text, element, false);
                check(value.getString(name, sizeof name), path, text, element, false);
                HiddenJoint h;
                h.joint = skeleton.find(name);
                if (h.joint < 0) check(value.fail(ENOENT, "names no joint of the skeleton"), path, text, element, false);
                check(item.require("why", value), path, text, element, false);
                if (value.equals("self")) h.why = "self";
                else if (value.equals("occluder")) h.why = "occluder";
                else if (value.equals("out-of-frame")) h.why = "out-of-frame";
                else check(value.fail(EINVAL, "must be self, occluder or out-of-frame"), path, text, element, false);
                if (item.member("visible").exists())
                    check(item.member("visible").getNumber(h.visible, 0, 1), path, text, element, false);
                hidden.push_back(h);
            }
            truth.frames.push_back(std::move(hidden));
        }
    }
    if (!haveFrames) throw std::runtime_error(path + ": occlusion.json has no 'frames' array");
    return truth;
}

std::vector<HiddenJoint> hiddenJoints(const Skeleton &skeleton, const BodyShape &shape,
                                      const std::vector<CapsuleCoverage> &coverage,
                                      const OcclusionThresholds &thresholds)
{
    std::vector<HiddenJoint> hidden;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        bool hasCapsule = false;
        double inFrame = 0;
        int samples = 0, visibleSamples = 0, occludedSamples = 0;
        for (int k = 0; k < shape.count && k < static_cast<int>(coverage.size()); ++k) {
            if (shape.capsules[k].joint != j) continue;
            hasCapsule = true;
            inFrame = std::max(inFrame, coverage[k].inFrame);
            samples += coverage[k].samples;
            visibleSamples += coverage[k].visibleSamples;
            occludedSamples += coverage[k].occludedSamples;
        }
        if (!hasCapsule) continue;
        const double visible = samples > 0 ? static_cast<double>(visibleSamples) / samples : 0.0;
        if (inFrame < thresholds.inFrame) hidden.push_back({j, "out-of-frame", visible});
        else if (visible < thresholds.visible) {
            const int behindBodyOnly = samples - visibleSamples - occludedSamples;
            hidden.push_back({j, occludedSamples > 0 && occludedSamples >= behindBodyOnly ? "occluder" : "self", visible});
        }
    }
    return hidden;
}

OcclusionWriter::OcclusionWriter(const std::string &path, const OcclusionThresholds &thresholds) : path_(path)
{
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw std::runtime_error(path + ": cannot create (" + std::strerror(errno) + ")");
    std::fprintf(file_, "{\n  \"thresholds\": {\"in_frame\": %.17g, \"visible\": %.17g},\n  \"frames\": [",
                 thresholds.inFrame, thresholds.visible);
}

OcclusionWriter::~OcclusionWriter()
{
    if (file_) std::fclose(file_);
}

void OcclusionWriter::writeFrame(const Skeleton &skeleton, const std::vector<HiddenJoint> &hidden)
{
    if (!file_) throw std::runtime_error(path_ + ": written after close");
    std::fprintf(file_, "%s\n    {\"frame\": %d, \"hidden\": [", frames_ ? "," : "", frames_);
    for (std::size_t i = 0; i < hidden.size(); ++i)
        std::fprintf(file_, "%s{\"joint\": \"%s\", \"why\": \"%s\", \"visible\": %.3f}", i ? ", " : "",
                     jsonEscaped(skeleton.joint(hidden[i].joint).name).c_str(), hidden[i].why.c_str(),
                     hidden[i].visible);
    std::fputs("]}", file_);
    ++frames_;
}

void OcclusionWriter::close()
{
    if (!file_) return;
    std::fputs(frames_ ? "\n  ]\n}\n" : "]\n}\n", file_);
    const bool ok = !std::ferror(file_);
    std::FILE *file = file_;
    file_ = nullptr;
    if (std::fclose(file) != 0 || !ok) throw std::runtime_error(path_ + ": write failed");
}

}  // namespace eigentrack::host
