#pragma once
// Reading and writing BVH motion files without the heap: the HIERARCHY is
// parsed into a Skeleton, the MOTION frames are streamed one at a time.
//
// Accepted input: "\n", "\r\n" or "\r" line ends, tabs and extra blanks
// anywhere, keywords and channel names in any letter case, joint names with
// inner blanks ("Bip01 L Thigh", as written by 3ds Max), a "{" on the line of
// its JOINT, one ROOT with JOINTs and End Sites nested to any depth, 0..6
// channels per joint in any order, numbers like ".0083333", "-0" and
// "1e-05". One MOTION frame per line; blank lines between frames are skipped
// and lines after the declared "Frames:" count are not read. A skeleton
// without any channel is rejected (its frames could not be checked).
//
// A reader holds a kMaxLineLength line buffer and a Skeleton (about 25 KB):
// give it static storage or the heap where stacks are small.
//
// Every error names the place: "<file>:<line>:<column>: <what>", or
// "<file>:<line>: <what>" when a whole frame line is at fault. Frames are
// numbered from 0.

#include <cstddef>
#include <cstdio>

#include "eigentrack/capacity.hpp"
#include "eigentrack/skeleton.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

// Longest file name kept for error messages; a longer path keeps its end
// ("...s/walk.bvh") so that the message still has room for what went wrong.
inline constexpr int kMaxBvhNameInMessage = kMaxStatusMessage / 2;

class BvhReader {
public:
    BvhReader() = default;
    ~BvhReader() { close(); }
    BvhReader(const BvhReader &) = delete;
    BvhReader &operator=(const BvhReader &) = delete;

    // Parses the HIERARCHY and the MOTION header; the frames follow through
    // readFrame(). Any error closes the reader.
    Status open(const char *path);
    // The same from a buffer that must outlive the reader; name is used in
    // error messages only.
    Status openMemory(const char *data, std::size_t size, const char *name);
    void close();
    bool isOpen() const { return open_; }

    const Skeleton &skeleton() const { return skeleton_; }
    int frameCount() const { return frameCount_; }  // as declared by "Frames:"
    double frameTime() const { return frameTime_; }  // seconds
    int framesRead() const { return framesRead_; }

    // Reads the next frame into channels[0 .. skeleton().channelCount()).
    // Fails when all frameCount() frames have been read, when the file ends
    // early (naming the missing frame) or on a malformed line.
    Status readFrame(double *channels);

private:
    struct Token {
        const char *text = nullptr;
        int length = 0;  // 0 at the end of the input
        int line = 0;
        int column = 0;
    };

    Status start();
    Status parseHierarchy();
    Status parseJoint(int parent, const Token &keyword);
    Status parseJointHeader(int parent, const Token &keyword, Token &next);
    Status parseEndSite(int joint, const Token &keyword);
    Status parseOffset(double *xyz);
    Status parseChannels(const Token &keyword, Joint &joint);
    Status parseMotionHeader();
    Status parseFrame(double *channels);

    int nextByte();
    void unreadByte(int byte);
    Status readLine(bool &endOfInput);
    Status nextToken(Token &token);  // may read further lines
    bool nextTokenOnLine(Token &token);
    Status expectNumber(const char *context, double &value);
    Status errorAt(int line, int column, int code, const char *format, ...)
        __attribute__((format(printf, 5, 6)));
    Status errorAtLine(int line, int code, const char *format, ...)
        __attribute__((format(printf, 4, 5)));

    bool open_ = false;
    std::FILE *file_ = nullptr;
    const char *memory_ = nullptr;
    std::size_t memorySize_ = 0;
    std::size_t memoryPosition_ = 0;
    char name_[kMaxBvhNameInMessage] = {};

    char line_[kMaxLineLength + 1] = {};
    int lineLength_ = 0;
    int lineNumber_ = 0;
    int cursor_ = 0;
    bool endOfInput_ = false;

    Skeleton skeleton_;
    int jointLine_[kMaxJoints] = {};  // where each joint was declared, for messages
    int frameCount_ = 0;
    double frameTime_ = 0.0;
    int framesRead_ = 0;
};

// Writes a BVH file frame by frame. The "Frames:" count is written padded to
// a fixed width and patched in place by flush() and close(), so that after
// flush() the file on disk is a complete BVH of the frames written so far,
// a power cut included (flush() syncs the frames, then the count).
// Numbers are written in their shortest form that reads back exactly.
class BvhWriter {
public:
    BvhWriter() = default;
    ~BvhWriter();
    BvhWriter(const BvhWriter &) = delete;
    BvhWriter &operator=(const BvhWriter &) = delete;

    // Writes the HIERARCHY of skeleton (same names, offsets, channel lists
    // and End Sites; tab indentation as Blender writes it) and the MOTION
    // header. The skeleton is not kept; only its channel count is.
    Status open(const char *path, const Skeleton &skeleton, double frameTime);
    // channels[0 .. skeleton.channelCount()); every value must be finite.
    Status writeFrame(const double *channels);
    Status flush();
    Status close();
    bool isOpen() const { return file_ != nullptr; }
    int framesWritten() const { return framesWritten_; }

private:
    Status patchFrameCount();
    Status writeFailed(const char *what);

    std::FILE *file_ = nullptr;
    std::fpos_t frameCountPosition_{};
    int channelCount_ = 0;
    int framesWritten_ = 0;
    char name_[kMaxBvhNameInMessage] = {};
};

}  // namespace eigentrack
