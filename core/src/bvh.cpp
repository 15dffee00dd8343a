#include "eigentrack/bvh.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>

namespace eigentrack {

namespace {

bool isBlank(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r';
}

bool isDigit(char c)
{
    return c >= '0' && c <= '9';
}

char toLower(char c)
{
    return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool equalsIgnoringCase(const char *text, int length, const char *word)
{
    for (int i = 0; i < length; ++i)
        if (word[i] == '\0' || toLower(text[i]) != toLower(word[i])) return false;
    return word[length] == '\0';
}

bool startsWithIgnoringCase(const char *text, int length, const char *prefix)
{
    int i = 0;
    for (; prefix[i] != '\0'; ++i)
        if (i >= length || toLower(text[i]) != toLower(prefix[i])) return false;
    return true;
}

// Keeps the end of a long path: that is the part that tells files apart.
void copyName(char (&destination)[kMaxBvhNameInMessage], const char *name)
{
    if (name == nullptr) name = "(null)";
    const std::size_t length = std::strlen(name);
    const std::size_t room = sizeof(destination) - 1;
    if (length <= room) {
        std::memcpy(destination, name, length + 1);
        return;
    }
    std::memcpy(destination, "...", 3);
    std::memcpy(destination + 3, name + length - (room - 3), room - 3 + 1);
}

// A token quoted for an error message, shortened when it is very long.
struct Quoted {
    char text[48];
};

Quoted quote(const char *token, int length)
{
    Quoted q;
    if (length == 0) {
        std::snprintf(q.text, sizeof(q.text), "end of file");
        return q;
    }
    const int shown = 32;
    if (length > shown)
        std::snprintf(q.text, sizeof(q.text), "'%.*s...'", shown, token);
    else
        std::snprintf(q.text, sizeof(q.text), "'%.*s'", length, token);
    return q;
}

enum class NumberError { None, NotANumber, NonFinite, OutOfRange };

bool looksNonFinite(const char *p, const char *end)
{
    // nan, inf, infinity, and the MSVC spellings 1.#INF, -1.#IND, 1.#QNAN.
    if (startsWithIgnoringCase(p, static_cast<int>(end - p), "nan") ||
        startsWithIgnoringCase(p, static_cast<int>(end - p), "inf"))
        return true;
    return std::memchr(p, '#', static_cast<std::size_t>(end - p)) != nullptr;
}

// A decimal number: [+-] digits [. digits] [(e|E) [+-] digits], where the
// digits before or after the point may be missing but not both. The syntax is
// checked here so that from_chars never sees hex floats or nan.
NumberError parseNumber(const char *text, int length, double &value)
{
    const char *end = text + length;
    const char *p = text;
    if (p < end && (*p == '+' || *p == '-')) ++p;
    if (looksNonFinite(p, end)) return NumberError::NonFinite;
    int mantissaDigits = 0;
    while (p < end && isDigit(*p)) ++p, ++mantissaDigits;
    if (p < end && *p == '.') {
        ++p;
        while (p < end && isDigit(*p)) ++p, ++mantissaDigits;
    }
    if (mantissaDigits == 0) return NumberError::NotANumber;
    bool negativeExponent = false;
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        if (p < end && (*p == '+' || *p == '-')) negativeExponent = *p++ == '-';
        int exponentDigits = 0;
        while (p < end && isDigit(*p)) ++p, ++exponentDigits;
        if (exponentDigits == 0) return NumberError::NotANumber;
    }
    if (p != end) return NumberError::NotANumber;

    const char *first = *text == '+' ? text + 1 : text;
    const std::from_chars_result result = std::from_chars(first, end, value);
    if (result.ec == std::errc::result_out_of_range) {
        if (!negativeExponent) return NumberError::OutOfRange;
        value = *text == '-' ? -0.0 : 0.0;  // underflow: the nearest double is zero
        return NumberError::None;
    }
    if (result.ec != std::errc() || result.ptr != end) return NumberError::NotANumber;
    if (!std::isfinite(value)) return NumberError::OutOfRange;
    return NumberError::None;
}

bool parseCount(const char *text, int length, int &value)
{
    if (length == 0) return false;
    long long v = 0;
    for (int i = 0; i < length; ++i) {
        if (!isDigit(text[i])) return false;
        v = v * 10 + (text[i] - '0');
        if (v > INT_MAX) return false;
    }
    value = static_cast<int>(v);
    return true;
}

bool parseChannelName(const char *text, int length, Channel &channel)
{
    for (int c = 0; c <= static_cast<int>(Channel::Zrotation); ++c) {
        if (equalsIgnoringCase(text, length, channelName(static_cast<Channel>(c)))) {
            channel = static_cast<Channel>(c);
            return true;
        }
    }
    return false;
}

const char *describe(NumberError error)
{
    switch (error) {
    case NumberError::NonFinite: return "non-finite value";
    case NumberError::OutOfRange: return "value out of range";
    default: return "expected a number, got";
    }
}

}  // namespace

// ---------------------------------------------------------------- reading

Status BvhReader::open(const char *path)
{
    close();
    copyName(name_, path);
    file_ = std::fopen(path, "rb");
    if (file_ == nullptr) return Status::error(errno, "%s: cannot open: %s", name_, std::strerror(errno));
    Status status = start();
    if (!status) close();
    return status;
}

Status BvhReader::openMemory(const char *data, std::size_t size, const char *name)
{
    close();
    copyName(name_, name);
    memory_ = data != nullptr ? data : "";
    memorySize_ = data != nullptr ? size : 0;
    memoryPosition_ = 0;
    Status status = start();
    if (!status) close();
    return status;
}

void BvhReader::close()
{
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
    memory_ = nullptr;
    memorySize_ = memoryPosition_ = 0;
    open_ = false;
}

Status BvhReader::start()
{
    lineLength_ = lineNumber_ = cursor_ = 0;
    endOfInput_ = false;
    skeleton_ = Skeleton();
    frameCount_ = framesRead_ = 0;
    frameTime_ = 0.0;
    open_ = true;
    ET_TRY(parseHierarchy());
    return parseMotionHeader();
}

Status BvhReader::readFrame(double *channels)
{
    if (!open_) return Status::error(EBADF, "no BVH file is open");
    if (framesRead_ >= frameCount_)
        return Status::error(ERANGE, "%s: all %d frames have been read", name_, frameCount_);
    Status status = parseFrame(channels);
    if (!status) close();
    return status;
}

Status BvhReader::parseFrame(double *channels)
{
    const int expected = skeleton_.channelCount();
    Token token;
    for (;;) {  // the next line that is not blank
        bool endOfInput = false;
        ET_TRY(readLine(endOfInput));
        if (endOfInput)
            return errorAtLine(lineNumber_ > 0 ? lineNumber_ : 1, EINVAL,
                               "file ends after %d of %d frames (frame %d is missing)", framesRead_,
                               frameCount_, framesRead_);
        if (nextTokenOnLine(token)) break;
    }
    int count = 0;
    do {
        if (count < expected) {
            const NumberError error = parseNumber(token.text, token.length, channels[count]);
            if (error != NumberError::None)
                return errorAt(token.line, token.column, EINVAL, "frame %d: %s %s", framesRead_,
                               describe(error), quote(token.text, token.length).text);
        }
        ++count;
    } while (nextTokenOnLine(token));
    if (count != expected)
        return errorAtLine(lineNumber_, EINVAL, "frame %d has %d values, expected %d", framesRead_, count,
                           expected);
    ++framesRead_;
    return Status::ok();
}

// The HIERARCHY: one ROOT, parsed depth first so that joints land in file order.
Status BvhReader::parseHierarchy()
{
    Token token;
    ET_TRY(nextToken(token));
    if (token.length == 0) return errorAt(token.line, token.column, EINVAL, "empty file, expected HIERARCHY");
    if (!equalsIgnoringCase(token.text, token.length, "HIERARCHY"))
        return errorAt(token.line, token.column, EINVAL, "expected HIERARCHY, got %s",
                       quote(token.text, token.length).text);
    ET_TRY(nextToken(token));
    if (!equalsIgnoringCase(token.text, token.length, "ROOT"))
        return errorAt(token.line, token.column, EINVAL, "expected ROOT, got %s",
                       quote(token.text, token.length).text);
    ET_TRY(parseJoint(-1, token));

    ET_TRY(nextToken(token));
    if (token.length == 0)
        return errorAt(token.line, token.column, EINVAL, "missing MOTION section after the HIERARCHY");
    if (equalsIgnoringCase(token.text, token.length, "ROOT"))
        return errorAt(token.line, token.column, EINVAL, "a second ROOT is not supported (one skeleton per file)");
    if (!equalsIgnoringCase(token.text, token.length, "MOTION"))
        return errorAt(token.line, token.column, EINVAL, "expected MOTION, got %s",
                       quote(token.text, token.length).text);
    // Frames without values would have no lines to check "Frames:" against.
    if (skeleton_.channelCount() == 0)
        return errorAt(token.line, token.column, EINVAL, "the skeleton has no channels, so it cannot have MOTION");
    return Status::ok();
}

// ROOT/JOINT name { OFFSET … CHANNELS … children }. Recursion depth is
// bounded by kMaxJoints: every level adds a joint before it descends.
Status BvhReader::parseJoint(int parent, const Token &keyword)
{
    Token token;
    ET_TRY(parseJointHeader(parent, keyword, token));
    const int index = skeleton_.jointCount() - 1;
    for (;;) {
        if (equalsIgnoringCase(token.text, token.length, "JOINT")) {
            ET_TRY(parseJoint(index, token));
        } else if (equalsIgnoringCase(token.text, token.length, "End")) {
            ET_TRY(parseEndSite(index, token));
        } else if (token.length == 1 && token.text[0] == '}') {
            return Status::ok();
        } else if (token.length == 0) {
            return errorAt(token.line, token.column, EINVAL,
                           "end of file inside joint '%s' (line %d), expected '}'", skeleton_.joint(index).name,
                           jointLine_[index]);
        } else {
            return errorAt(token.line, token.column, EINVAL, "expected JOINT, End Site or '}' in joint '%s', got %s",
                           skeleton_.joint(index).name, quote(token.text, token.length).text);
        }
        ET_TRY(nextToken(token));
    }
}

// The name, '{', OFFSET and CHANNELS of a joint, which it then adds to the
// skeleton; next is the first token after them.
Status BvhReader::parseJointHeader(int parent, const Token &keyword, Token &next)
{
    const char *const kind = parent < 0 ? "ROOT" : "JOINT";
    // The name is the rest of the line (3ds Max writes "Bip01 L Thigh"),
    // without a trailing '{'.
    Token first;
    if (!nextTokenOnLine(first))
        return errorAt(keyword.line, keyword.column + keyword.length, EINVAL, "expected a joint name after %s", kind);
    Token last = first;
    Token beforeLast = first;
    Token token;
    while (nextTokenOnLine(token)) {
        beforeLast = last;
        last = token;
    }
    if (last.length == 1 && last.text[0] == '{') {
        if (last.column == first.column)
            return errorAt(first.line, first.column, EINVAL, "expected a joint name after %s, got '{'", kind);
        cursor_ = last.column - 1;  // the '{' is read again below
        last = beforeLast;
    }
    const int nameLength = last.column + last.length - first.column;
    if (nameLength >= kMaxJointNameLength)
        return errorAt(first.line, first.column, ERANGE,
                       "joint name %s is longer than kMaxJointNameLength - 1 = %d bytes",
                       quote(first.text, nameLength).text, kMaxJointNameLength - 1);
    Joint joint;
    joint.parent = parent;
    std::memcpy(joint.name, first.text, static_cast<std::size_t>(nameLength));
    joint.name[nameLength] = '\0';
    const int existing = skeleton_.find(joint.name);
    if (existing >= 0)
        return errorAt(first.line, first.column, EINVAL, "duplicate joint name '%s' (first declared on line %d)",
                       joint.name, jointLine_[existing]);

    ET_TRY(nextToken(token));
    if (!(token.length == 1 && token.text[0] == '{'))
        return errorAt(token.line, token.column, EINVAL, "expected '{' after %s name, got %s", kind,
                       quote(token.text, token.length).text);

    bool haveOffset = false;
    bool haveChannels = false;
    for (;;) {
        ET_TRY(nextToken(token));
        if (equalsIgnoringCase(token.text, token.length, "OFFSET")) {
            if (haveOffset)
                return errorAt(token.line, token.column, EINVAL, "second OFFSET in joint '%s'", joint.name);
            ET_TRY(parseOffset(joint.offset.data()));
            haveOffset = true;
        } else if (equalsIgnoringCase(token.text, token.length, "CHANNELS")) {
            if (haveChannels)
                return errorAt(token.line, token.column, EINVAL, "second CHANNELS in joint '%s'", joint.name);
            ET_TRY(parseChannels(token, joint));
            haveChannels = true;
        } else {
            break;
        }
    }
    if (!haveOffset)
        return errorAt(token.line, token.column, EINVAL, "expected OFFSET in joint '%s', got %s", joint.name,
                       quote(token.text, token.length).text);

    const Status added = skeleton_.addJoint(joint);
    if (!added) return errorAt(keyword.line, keyword.column, -added.code(), "%s", added.message());
    jointLine_[skeleton_.jointCount() - 1] = keyword.line;
    next = token;
    return Status::ok();
}

Status BvhReader::parseEndSite(int joint, const Token &keyword)
{
    Token token;
    if (!nextTokenOnLine(token) || !equalsIgnoringCase(token.text, token.length, "Site"))
        return errorAt(keyword.line, keyword.column, EINVAL, "expected 'End Site'");
    Joint &owner = skeleton_.joint(joint);
    if (owner.hasEndSite)
        return errorAt(keyword.line, keyword.column, EINVAL, "second End Site in joint '%s'", owner.name);
    ET_TRY(nextToken(token));
    if (!(token.length == 1 && token.text[0] == '{'))
        return errorAt(token.line, token.column, EINVAL, "expected '{' after End Site, got %s",
                       quote(token.text, token.length).text);
    ET_TRY(nextToken(token));
    if (!equalsIgnoringCase(token.text, token.length, "OFFSET"))
        return errorAt(token.line, token.column, EINVAL, "expected OFFSET in the End Site of joint '%s', got %s",
                       owner.name, quote(token.text, token.length).text);
    ET_TRY(parseOffset(owner.endSite.data()));
    ET_TRY(nextToken(token));
    if (!(token.length == 1 && token.text[0] == '}'))
        return errorAt(token.line, token.column, EINVAL, "expected '}' after the End Site OFFSET, got %s",
                       quote(token.text, token.length).text);
    owner.hasEndSite = true;
    return Status::ok();
}

Status BvhReader::parseOffset(double *xyz)
{
    for (int axis = 0; axis < 3; ++axis) ET_TRY(expectNumber("OFFSET", xyz[axis]));
    return Status::ok();
}

// CHANNELS n name… — the names must follow on the same line, exactly n of them.
Status BvhReader::parseChannels(const Token &keyword, Joint &joint)
{
    Token countToken;
    if (!nextTokenOnLine(countToken))
        return errorAt(keyword.line, keyword.column + keyword.length, EINVAL, "expected a channel count after CHANNELS");
    int count = 0;
    if (!parseCount(countToken.text, countToken.length, count))
        return errorAt(countToken.line, countToken.column, EINVAL, "expected a channel count after CHANNELS, got %s",
                       quote(countToken.text, countToken.length).text);
    if (count > kMaxChannelsPerJoint)
        return errorAt(countToken.line, countToken.column, ERANGE,
                       "CHANNELS %d: a joint has at most kMaxChannelsPerJoint = %d channels", count,
                       kMaxChannelsPerJoint);
    Token names[kMaxChannelsPerJoint];
    int listed = 0;
    Token token;
    while (nextTokenOnLine(token)) {
        if (listed < count) names[listed] = token;
        ++listed;
    }
    if (listed != count)
        return errorAt(countToken.line, countToken.column, EINVAL, "CHANNELS %d lists %d channel names", count,
                       listed);
    unsigned seen = 0;
    for (int i = 0; i < count; ++i) {
        Channel channel{};
        if (!parseChannelName(names[i].text, names[i].length, channel))
            return errorAt(names[i].line, names[i].column, EINVAL,
                           "unknown channel %s (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                           "Zrotation)",
                           quote(names[i].text, names[i].length).text);
        const unsigned bit = 1u << static_cast<int>(channel);
        if (seen & bit)
            return errorAt(names[i].line, names[i].column, EINVAL, "channel %s listed twice", channelName(channel));
        seen |= bit;
        joint.channels[i] = channel;
    }
    joint.channelCount = count;
    return Status::ok();
}

// MOTION is followed by "Frames: N" and "Frame Time: t", then one frame per line.
Status BvhReader::parseMotionHeader()
{
    Token token;
    ET_TRY(nextToken(token));
    if (!startsWithIgnoringCase(token.text, token.length, "Frames:"))
        return errorAt(token.line, token.column, EINVAL, "expected 'Frames:' after MOTION, got %s",
                       quote(token.text, token.length).text);
    if (token.length > 7) {  // "Frames:195"
        token.text += 7;
        token.length -= 7;
        token.column += 7;
    } else {
        ET_TRY(nextToken(token));
    }
    if (!parseCount(token.text, token.length, frameCount_))
        return errorAt(token.line, token.column, EINVAL, "expected the frame count after 'Frames:', got %s",
                       quote(token.text, token.length).text);

    ET_TRY(nextToken(token));
    if (!equalsIgnoringCase(token.text, token.length, "Frame"))
        return errorAt(token.line, token.column, EINVAL, "expected 'Frame Time:', got %s",
                       quote(token.text, token.length).text);
    ET_TRY(nextToken(token));
    if (!startsWithIgnoringCase(token.text, token.length, "Time:"))
        return errorAt(token.line, token.column, EINVAL, "expected 'Frame Time:', got %s",
                       quote(token.text, token.length).text);
    if (token.length > 5) {  // "Time:0.0333"
        token.text += 5;
        token.length -= 5;
        token.column += 5;
    } else {
        ET_TRY(nextToken(token));
    }
    const NumberError error = parseNumber(token.text, token.length, frameTime_);
    if (error != NumberError::None)
        return errorAt(token.line, token.column, EINVAL, "Frame Time: %s %s", describe(error),
                       quote(token.text, token.length).text);
    if (!(frameTime_ > 0.0))
        return errorAt(token.line, token.column, EINVAL, "Frame Time must be positive, got %s",
                       quote(token.text, token.length).text);
    if (nextTokenOnLine(token))
        return errorAt(token.line, token.column, EINVAL, "unexpected %s after the frame time",
                       quote(token.text, token.length).text);
    return Status::ok();
}

int BvhReader::nextByte()
{
    if (file_ != nullptr) return std::getc(file_);
    if (memoryPosition_ < memorySize_) return static_cast<unsigned char>(memory_[memoryPosition_++]);
    return EOF;
}

void BvhReader::unreadByte(int byte)
{
    if (file_ != nullptr)
        std::ungetc(byte, file_);
    else
        --memoryPosition_;
}

// Reads one line into line_ without its "\n", "\r\n" or "\r". At the end of
// the input the last line stays in place, so that errors can point past it.
Status BvhReader::readLine(bool &endOfInput)
{
    endOfInput = endOfInput_;
    if (endOfInput_) return Status::ok();
    int c = nextByte();
    if (c == EOF) {
        if (file_ != nullptr && std::ferror(file_))
            return errorAtLine(lineNumber_ + 1, EIO, "read failed: %s", std::strerror(errno));
        endOfInput_ = endOfInput = true;
        cursor_ = lineLength_;
        return Status::ok();
    }
    ++lineNumber_;
    lineLength_ = cursor_ = 0;
    while (c != EOF && c != '\n' && c != '\r') {
        if (lineLength_ == kMaxLineLength)
            return errorAt(lineNumber_, kMaxLineLength + 1, ERANGE, "line is longer than kMaxLineLength = %d bytes",
                           kMaxLineLength);
        if (c == '\0') return errorAt(lineNumber_, lineLength_ + 1, EINVAL, "unexpected NUL byte");
        line_[lineLength_++] = static_cast<char>(c);
        c = nextByte();
    }
    if (c == '\r') {
        const int after = nextByte();
        if (after != '\n' && after != EOF) unreadByte(after);
    }
    if (c == EOF && file_ != nullptr && std::ferror(file_))
        return errorAtLine(lineNumber_, EIO, "read failed: %s", std::strerror(errno));
    line_[lineLength_] = '\0';
    // A UTF-8 byte order mark is not part of the text.
    if (lineNumber_ == 1 && lineLength_ >= 3 && std::memcmp(line_, "\xEF\xBB\xBF", 3) == 0) cursor_ = 3;
    return Status::ok();
}

bool BvhReader::nextTokenOnLine(Token &token)
{
    while (cursor_ < lineLength_ && isBlank(line_[cursor_])) ++cursor_;
    if (cursor_ >= lineLength_) return false;
    const int start = cursor_;
    while (cursor_ < lineLength_ && !isBlank(line_[cursor_])) ++cursor_;
    token.text = line_ + start;
    token.length = cursor_ - start;
    token.line = lineNumber_;
    token.column = start + 1;
    return true;
}

Status BvhReader::nextToken(Token &token)
{
    for (;;) {
        if (nextTokenOnLine(token)) return Status::ok();
        bool endOfInput = false;
        ET_TRY(readLine(endOfInput));
        if (endOfInput) {
            token.text = line_ + lineLength_;
            token.length = 0;
            token.line = lineNumber_ > 0 ? lineNumber_ : 1;
            token.column = lineLength_ + 1;
            return Status::ok();
        }
    }
}

Status BvhReader::expectNumber(const char *context, double &value)
{
    Token token;
    ET_TRY(nextToken(token));
    const NumberError error = parseNumber(token.text, token.length, value);
    if (error == NumberError::NotANumber)
        return errorAt(token.line, token.column, EINVAL, "expected a number after %s, got %s", context,
                       quote(token.text, token.length).text);
    if (error != NumberError::None)
        return errorAt(token.line, token.column, EINVAL, "%s: %s %s", context, describe(error),
                       quote(token.text, token.length).text);
    return Status::ok();
}

Status BvhReader::errorAt(int line, int column, int code, const char *format, ...)
{
    char what[kMaxStatusMessage];
    va_list args;
    va_start(args, format);
    std::vsnprintf(what, sizeof(what), format, args);
    va_end(args);
    return Status::error(code, "%s:%d:%d: %s", name_, line, column, what);
}

Status BvhReader::errorAtLine(int line, int code, const char *format, ...)
{
    char what[kMaxStatusMessage];
    va_list args;
    va_start(args, format);
    std::vsnprintf(what, sizeof(what), format, args);
    va_end(args);
    return Status::error(code, "%s:%d: %s", name_, line, what);
}

// ---------------------------------------------------------------- writing

namespace {

// The shortest text that reads back as the same double ("-0" written as "0").
int formatNumber(double value, char (&text)[32])
{
    // cppcheck-suppress duplicateConditionalAssign ; not redundant: turns -0 into +0
    if (value == 0.0) value = 0.0;
    const std::to_chars_result result = std::to_chars(text, text + sizeof(text) - 1, value);
    *result.ptr = '\0';
    return static_cast<int>(result.ptr - text);
}

bool isWritableName(const char *name)
{
    const std::size_t length = std::strlen(name);
    if (length == 0 || isBlank(name[0]) || isBlank(name[length - 1])) return false;
    for (std::size_t i = 0; i < length; ++i)
        if (static_cast<unsigned char>(name[i]) < 0x20 && name[i] != '\t') return false;
    return !(length >= 1 && name[length - 1] == '{');
}

}  // namespace

BvhWriter::~BvhWriter()
{
    if (file_ != nullptr) (void)close();
}

Status BvhWriter::open(const char *path, const Skeleton &skeleton, double frameTime)
{
    if (file_ != nullptr) return Status::error(EBUSY, "%s: a BVH file is already open", name_);
    copyName(name_, path);
    if (!(std::isfinite(frameTime) && frameTime > 0.0))
        return Status::error(EINVAL, "%s: frame time must be positive and finite, got %g", name_, frameTime);
    if (skeleton.jointCount() == 0) return Status::error(EINVAL, "%s: the skeleton has no joints", name_);

    // BVH nests joints, so the file order must be depth first: every joint's
    // parent is the previous joint or one of its ancestors.
    for (int i = 0; i < skeleton.jointCount(); ++i) {
        const Joint &joint = skeleton.joint(i);
        if (!isWritableName(joint.name))
            return Status::error(EINVAL, "%s: joint %d has a name that cannot be written: '%s'", name_, i, joint.name);
        if (i > 0 && !skeleton.isAncestorOrSelf(joint.parent, i - 1))
            return Status::error(EINVAL, "%s: joint '%s' does not follow its parent depth first", name_, joint.name);
        if (!joint.offset.allFinite() || !joint.endSite.allFinite())
            return Status::error(EINVAL, "%s: joint '%s' has a non-finite offset", name_, joint.name);
    }

    file_ = std::fopen(path, "wb");
    if (file_ == nullptr) return Status::error(errno, "%s: cannot create: %s", name_, std::strerror(errno));
    channelCount_ = skeleton.channelCount();
    framesWritten_ = 0;

    char x[32], y[32], z[32];
    auto indent = [this](int depth) {
        for (int d = 0; d < depth; ++d) std::fputc('\t', file_);
    };
    auto writeOffset = [&](int depth, const Eigen::Vector3d &offset) {
        formatNumber(offset.x(), x);
        formatNumber(offset.y(), y);
        formatNumber(offset.z(), z);
        indent(depth);
        std::fprintf(file_, "OFFSET %s %s %s\n", x, y, z);
    };
    auto closeJoint = [&](int index, int depth) {
        const Joint &joint = skeleton.joint(index);
        if (joint.hasEndSite) {
            indent(depth + 1);
            std::fputs("End Site\n", file_);
            indent(depth + 1);
            std::fputs("{\n", file_);
            writeOffset(depth + 2, joint.endSite);
            indent(depth + 1);
            std::fputs("}\n", file_);
        }
        indent(depth);
        std::fputs("}\n", file_);
    };

    std::fputs("HIERARCHY\n", file_);
    int openJoints[kMaxJoints];  // the joints whose '}' is still to come
    int depth = 0;
    for (int i = 0; i < skeleton.jointCount(); ++i) {
        const Joint &joint = skeleton.joint(i);
        while (depth > 0 && openJoints[depth - 1] != joint.parent) {
            --depth;
            closeJoint(openJoints[depth], depth);
        }
        indent(depth);
        std::fprintf(file_, "%s %s\n", i == 0 ? "ROOT" : "JOINT", joint.name);
        indent(depth);
        std::fputs("{\n", file_);
        writeOffset(depth + 1, joint.offset);
        indent(depth + 1);
        std::fprintf(file_, "CHANNELS %d", joint.channelCount);
        for (int c = 0; c < joint.channelCount; ++c) std::fprintf(file_, " %s", channelName(joint.channels[c]));
        std::fputc('\n', file_);
        openJoints[depth++] = i;
    }
    while (depth > 0) {
        --depth;
        closeJoint(openJoints[depth], depth);
    }

    // The count is padded to the width of the largest int, so that patching
    // it never moves the bytes after it.
    std::fputs("MOTION\nFrames: ", file_);
    Status status;
    if (std::fgetpos(file_, &frameCountPosition_) != 0) status = writeFailed("cannot find the frame count position");
    std::fprintf(file_, "%-10d\n", 0);
    char frameTimeText[32];
    formatNumber(frameTime, frameTimeText);
    std::fprintf(file_, "Frame Time: %s\n", frameTimeText);
    if (status && std::ferror(file_)) status = writeFailed("write failed");
    if (!status) {
        std::fclose(file_);
        file_ = nullptr;
    }
    return status;
}

Status BvhWriter::writeFrame(const double *channels)
{
    if (file_ == nullptr) return Status::error(EBADF, "no BVH file is open for writing");
    for (int c = 0; c < channelCount_; ++c)
        if (!std::isfinite(channels[c]))
            return Status::error(EINVAL, "%s: frame %d, channel %d is not finite", name_, framesWritten_, c);
    char text[32];
    for (int c = 0; c < channelCount_; ++c) {
        const int length = formatNumber(channels[c], text);
        if (c > 0) std::fputc(' ', file_);
        std::fwrite(text, 1, static_cast<std::size_t>(length), file_);
    }
    if (std::fputc('\n', file_) == EOF || std::ferror(file_)) return writeFailed("write failed");
    ++framesWritten_;
    return Status::ok();
}

Status BvhWriter::patchFrameCount()
{
    std::fpos_t end;
    if (std::fgetpos(file_, &end) != 0 || std::fsetpos(file_, &frameCountPosition_) != 0)
        return writeFailed("cannot seek to the frame count");
    std::fprintf(file_, "%-10d", framesWritten_);
    if (std::fsetpos(file_, &end) != 0 || std::ferror(file_)) return writeFailed("cannot update the frame count");
    return Status::ok();
}

Status BvhWriter::flush()
{
    if (file_ == nullptr) return Status::error(EBADF, "no BVH file is open for writing");
    // The frames reach the disk before the count that covers them, so that
    // a power cut at any moment leaves a count no larger than the frames
    // stored (the reader ignores lines after the last counted frame).
    if (std::fflush(file_) != 0) return writeFailed("flush failed");
    if (::fdatasync(::fileno(file_)) != 0 && errno != EINVAL) return writeFailed("fdatasync failed");
    ET_TRY(patchFrameCount());
    if (std::fflush(file_) != 0) return writeFailed("flush failed");
    if (::fdatasync(::fileno(file_)) != 0 && errno != EINVAL) return writeFailed("fdatasync failed");
    return Status::ok();
}

Status BvhWriter::close()
{
    if (file_ == nullptr) return Status::ok();
    Status status = patchFrameCount();
    const bool closeFailed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (status && closeFailed) status = Status::error(errno, "%s: close failed: %s", name_, std::strerror(errno));
    return status;
}

Status BvhWriter::writeFailed(const char *what)
{
    return Status::error(errno != 0 ? errno : EIO, "%s: %s after %d frames: %s", name_, what, framesWritten_,
                         std::strerror(errno));
}

}  // namespace eigentrack
