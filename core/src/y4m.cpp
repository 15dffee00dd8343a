// 64-bit file offsets on 32-bit targets (Raspberry Pi OS): long recordings
// pass 2 GB.
#define _FILE_OFFSET_BITS 64

#include "eigentrack/y4m.hpp"

#include <sys/stat.h>

#include <climits>
#include <cstring>

namespace eigentrack {

namespace {

constexpr char kMagic[] = "YUV4MPEG2";
constexpr int kMagicLength = 9;
constexpr char kFrameMarker[] = "FRAME";
constexpr int kFrameMarkerLength = 5;

void copyName(char *dst, std::size_t capacity, const char *name)
{
    // Keep the end of a long path: the file name is what identifies it.
    const std::size_t length = std::strlen(name);
    const char *start = length < capacity ? name : name + (length - (capacity - 1));
    std::snprintf(dst, capacity, "%s", start);
}

// Parses a decimal integer of 1..9 digits filling [text, text + length).
bool parseCount(const char *text, int length, int &value)
{
    if (length < 1 || length > 9) return false;
    value = 0;
    for (int i = 0; i < length; ++i) {
        if (text[i] < '0' || text[i] > '9') return false;
        value = value * 10 + (text[i] - '0');
    }
    return true;
}

// Parses "num:den".
bool parseRatio(const char *text, int length, int &num, int &den)
{
    const char *colon = static_cast<const char *>(std::memchr(text, ':', static_cast<std::size_t>(length)));
    if (colon == nullptr) return false;
    const int numLength = static_cast<int>(colon - text);
    return parseCount(text, numLength, num) && parseCount(colon + 1, length - numLength - 1, den);
}

// A decimal number too long for parseCount, after its leading zeros.
bool isHugeCount(const char *text, int length)
{
    int start = 0;
    while (start < length && text[start] == '0') ++start;
    for (int i = start; i < length; ++i)
        if (text[i] < '0' || text[i] > '9') return false;
    return length - start > 9;
}

bool tagIs(const char *tag, int length, const char *expected)
{
    return static_cast<std::size_t>(length) == std::strlen(expected) &&
           std::memcmp(tag, expected, static_cast<std::size_t>(length)) == 0;
}

}  // namespace

void y4mChromaSize(Y4mColour colour, int width, int height, int &chromaWidth, int &chromaHeight)
{
    switch (colour) {
    case Y4mColour::Mono: chromaWidth = chromaHeight = 0; return;
    case Y4mColour::Yuv420: chromaWidth = (width + 1) / 2; chromaHeight = (height + 1) / 2; return;
    case Y4mColour::Yuv422: chromaWidth = (width + 1) / 2; chromaHeight = height; return;
    case Y4mColour::Yuv444: chromaWidth = width; chromaHeight = height; return;
    }
    chromaWidth = chromaHeight = 0;
}

// ---------------------------------------------------------------- reader

Status Y4mReader::open(const char *path)
{
    close();
    if (std::strcmp(path, "-") == 0) {
        file_ = stdin;
        ownsFile_ = false;
        copyName(name_, sizeof(name_), "<stdin>");
    } else {
        file_ = std::fopen(path, "rb");
        if (file_ == nullptr) return Status::error(errno, "%s: cannot open: %s", path, std::strerror(errno));
        ownsFile_ = true;
        copyName(name_, sizeof(name_), path);
    }
    struct stat info;
    seekable_ = fstat(fileno(file_), &info) == 0 && S_ISREG(info.st_mode) && ftello(file_) == 0;
    pos_ = 0;
    Status status = parseHeader();
    if (!status) close();
    return status;
}

Status Y4mReader::openMemory(const std::uint8_t *data, std::size_t size, const char *name)
{
    close();
    static const std::uint8_t kEmpty = 0;
    memory_ = data != nullptr ? data : &kEmpty;
    memorySize_ = data != nullptr ? size : 0;
    seekable_ = true;
    pos_ = 0;
    copyName(name_, sizeof(name_), name);
    Status status = parseHeader();
    if (!status) close();
    return status;
}

void Y4mReader::close()
{
    if (file_ != nullptr && ownsFile_) std::fclose(file_);
    file_ = nullptr;
    ownsFile_ = false;
    memory_ = nullptr;
    memorySize_ = 0;
    seekable_ = false;
    width_ = height_ = 0;
    colour_ = Y4mColour::Yuv420;
    std::snprintf(colourTag_, sizeof(colourTag_), "420");
    fpsNum_ = 25;
    fpsDen_ = 1;
    dataStart_ = 0;
    frameHeaderBytes_ = 6;
    frameDataBytes_ = 0;
    nextFrame_ = 0;
    irregularHeaderFrame_ = -1;
}

Status Y4mReader::parseHeader()
{
    for (int i = 0; i < kMagicLength; ++i) {
        const int c = getByte();
        if (c < 0) return Status::error(EINVAL, "%s: not a YUV4MPEG2 stream: it ends at byte %d", name_, i);
        if (c != kMagic[i])
            return Status::error(EINVAL, "%s: not a YUV4MPEG2 stream: byte %d is 0x%02x, expected '%c'", name_, i,
                                 c, kMagic[i]);
    }
    char tag[kMaxY4mTagLength];
    int length = 0;
    std::int64_t tagStart = pos_;
    bool storing = true;  // false while skipping an A or X tag
    bool haveWidth = false, haveHeight = false;
    for (;;) {
        const std::int64_t offset = pos_;
        const int c = getByte();
        if (c < 0) return Status::error(EINVAL, "%s: stream header truncated at byte %lld", name_, (long long)offset);
        if (offset >= kMaxLineLength)
            return Status::error(ERANGE, "%s: stream header has no end of line within kMaxLineLength = %d bytes",
                                 name_, kMaxLineLength);
        if (c == ' ' || c == '\n') {
            if (length > 0) {
                ET_TRY(parseHeaderTag(tag, length, tagStart));
                haveWidth = haveWidth || tag[0] == 'W';
                haveHeight = haveHeight || tag[0] == 'H';
            }
            length = 0;
            storing = true;
            tagStart = pos_;
            if (c == '\n') break;
            continue;
        }
        if (offset == kMagicLength)
            return Status::error(EINVAL, "%s: not a YUV4MPEG2 stream: byte %d is 0x%02x, expected a space", name_,
                                 kMagicLength, c);
        if (c < 0x20 || c == 0x7f)
            return Status::error(EINVAL, "%s: unexpected byte 0x%02x at byte %lld of the stream header", name_, c,
                                 (long long)offset);
        if (length == 0) storing = c != 'A' && c != 'X';
        if (!storing) {
            if (length == 0) tag[length++] = static_cast<char>(c);  // the letter says which tag it was
            continue;
        }
        if (length == kMaxY4mTagLength)
            return Status::error(ERANGE, "%s: header tag at byte %lld is longer than kMaxY4mTagLength = %d bytes",
                                 name_, (long long)tagStart, kMaxY4mTagLength);
        tag[length++] = static_cast<char>(c);
    }
    if (!haveWidth) return Status::error(EINVAL, "%s: stream header has no W (width) tag", name_);
    if (!haveHeight) return Status::error(EINVAL, "%s: stream header has no H (height) tag", name_);
    dataStart_ = pos_;

    int chromaWidth = 0, chromaHeight = 0;
    y4mChromaSize(colour_, width_, height_, chromaWidth, chromaHeight);
    frameDataBytes_ = static_cast<std::int64_t>(width_) * height_ + 2 * static_cast<std::int64_t>(chromaWidth) * chromaHeight;

    // Learn the length of the first frame header, for seekFrame/frameCount.
    if (seekable_) {
        std::int64_t headerBytes = 0;
        bool endOfStream = false;
        if (readFrameHeader(headerBytes, endOfStream).isOk() && !endOfStream) frameHeaderBytes_ = headerBytes;
        if (!seekTo(dataStart_))
            return Status::error(EIO, "%s: cannot seek back to byte %lld", name_, (long long)dataStart_);
    }
    return Status::ok();
}

Status Y4mReader::parseHeaderTag(const char *tag, int length, std::int64_t offset)
{
    const char *value = tag + 1;
    const int valueLength = length - 1;
    switch (tag[0]) {
    case 'W':
        if (isHugeCount(value, valueLength))
            return Status::error(ERANGE, "%s: width %.*s (byte %lld) exceeds kMaxImageWidth = %d", name_, valueLength,
                                 value, (long long)offset, kMaxImageWidth);
        if (!parseCount(value, valueLength, width_) || width_ == 0)
            return Status::error(EINVAL, "%s: bad width tag '%.*s' at byte %lld", name_, length, tag, (long long)offset);
        if (width_ > kMaxImageWidth)
            return Status::error(ERANGE, "%s: width %d (byte %lld) exceeds kMaxImageWidth = %d", name_, width_,
                                 (long long)offset, kMaxImageWidth);
        return Status::ok();
    case 'H':
        if (isHugeCount(value, valueLength))
            return Status::error(ERANGE, "%s: height %.*s (byte %lld) exceeds kMaxImageHeight = %d", name_,
                                 valueLength, value, (long long)offset, kMaxImageHeight);
        if (!parseCount(value, valueLength, height_) || height_ == 0)
            return Status::error(EINVAL, "%s: bad height tag '%.*s' at byte %lld", name_, length, tag, (long long)offset);
        if (height_ > kMaxImageHeight)
            return Status::error(ERANGE, "%s: height %d (byte %lld) exceeds kMaxImageHeight = %d", name_, height_,
                                 (long long)offset, kMaxImageHeight);
        return Status::ok();
    case 'F': {
        int num = 0, den = 0;
        if (!parseRatio(value, valueLength, num, den) || (den == 0 && num != 0))
            return Status::error(EINVAL, "%s: bad frame rate tag '%.*s' at byte %lld", name_, length, tag,
                                 (long long)offset);
        if (num == 0) {
            num = 25;  // F0:0 is "unknown": ffmpeg's default
            den = 1;
        }
        fpsNum_ = num;
        fpsDen_ = den;
        return Status::ok();
    }
    case 'I':
        if (tagIs(tag, length, "Ip") || tagIs(tag, length, "I?")) return Status::ok();
        if (tagIs(tag, length, "It") || tagIs(tag, length, "Ib") || tagIs(tag, length, "Im"))
            return Status::error(ENOTSUP, "%s: interlaced video ('%.*s' at byte %lld) is not supported; progressive only",
                                 name_, length, tag, (long long)offset);
        return Status::error(EINVAL, "%s: bad interlacing tag '%.*s' at byte %lld", name_, length, tag,
                             (long long)offset);
    case 'C': {
        struct Known {
            const char *tag;
            Y4mColour colour;
        };
        static const Known known[] = {{"420jpeg", Y4mColour::Yuv420}, {"420mpeg2", Y4mColour::Yuv420},
                                      {"420paldv", Y4mColour::Yuv420}, {"420", Y4mColour::Yuv420},
                                      {"422", Y4mColour::Yuv422},     {"444", Y4mColour::Yuv444},
                                      {"mono", Y4mColour::Mono}};
        for (const Known &k : known) {
            if (tagIs(value, valueLength, k.tag)) {
                colour_ = k.colour;
                std::snprintf(colourTag_, sizeof(colourTag_), "%s", k.tag);
                return Status::ok();
            }
        }
        return Status::error(ENOTSUP,
                             "%s: colour space '%.*s' at byte %lld is not supported "
                             "(8-bit 420jpeg, 420mpeg2, 420paldv, 420, 422, 444, mono)",
                             name_, length, tag, (long long)offset);
    }
    case 'A':
    case 'X': return Status::ok();  // aspect and extensions do not change the pixels we read
    default:
        return Status::error(EINVAL, "%s: unknown header tag '%.*s' at byte %lld", name_, length, tag,
                             (long long)offset);
    }
}

// Reads "FRAME[ params]\n" at the current position; endOfStream when the
// stream ends cleanly before it.
Status Y4mReader::readFrameHeader(std::int64_t &length, bool &endOfStream)
{
    const std::int64_t start = pos_;
    endOfStream = false;
    for (int i = 0; i < kFrameMarkerLength; ++i) {
        const std::int64_t offset = pos_;
        const int c = getByte();
        if (c < 0) {
            if (i == 0) {
                endOfStream = true;
                return Status::ok();
            }
            return Status::error(EINVAL, "%s: frame %d header truncated at byte %lld", name_, nextFrame_,
                                 (long long)offset);
        }
        if (c != kFrameMarker[i])
            return Status::error(EINVAL, "%s: frame %d: bad FRAME marker at byte %lld (0x%02x; the frame starts at byte %lld)",
                                 name_, nextFrame_, (long long)offset, c, (long long)start);
    }
    for (;;) {
        const std::int64_t offset = pos_;
        const int c = getByte();
        if (c < 0)
            return Status::error(EINVAL, "%s: frame %d header truncated at byte %lld", name_, nextFrame_,
                                 (long long)offset);
        if (c == '\n') break;
        if (offset == start + kFrameMarkerLength && c != ' ')
            return Status::error(EINVAL, "%s: frame %d: bad FRAME marker at byte %lld (0x%02x; the frame starts at byte %lld)",
                                 name_, nextFrame_, (long long)offset, c, (long long)start);
        if (offset - start >= kMaxLineLength)
            return Status::error(ERANGE, "%s: frame %d header at byte %lld has no end of line within kMaxLineLength = %d bytes",
                                 name_, nextFrame_, (long long)start, kMaxLineLength);
    }
    length = pos_ - start;
    return Status::ok();
}

Status Y4mReader::truncated() const
{
    if (file_ != nullptr && std::ferror(file_))
        return Status::error(EIO, "%s: frame %d: read error at byte %lld", name_, nextFrame_, (long long)pos_);
    return Status::error(EINVAL, "%s: frame %d truncated at byte %lld (expected %lld bytes of frame data)", name_,
                         nextFrame_, (long long)pos_, (long long)frameDataBytes_);
}

Status Y4mReader::readFrame(const ImageView<std::uint8_t> &luma)
{
    if (!isOpen()) return Status::error(EBADF, "y4m: readFrame on a reader that is not open");
    if (luma.data == nullptr || !luma.sameSize(width_, height_) || luma.stride < width_)
        return Status::error(EINVAL, "%s: frame %d: destination is %d x %d (stride %d), the video %d x %d", name_,
                             nextFrame_, luma.width, luma.height, luma.stride, width_, height_);
    std::int64_t headerLength = 0;
    bool endOfStream = false;
    ET_TRY(readFrameHeader(headerLength, endOfStream));
    if (endOfStream)
        return Status::error(ENODATA, "%s: end of stream after %d frames (byte %lld)", name_, nextFrame_,
                             (long long)pos_);
    if (headerLength != frameHeaderBytes_ && irregularHeaderFrame_ < 0) irregularHeaderFrame_ = nextFrame_;

    const std::size_t rowBytes = static_cast<std::size_t>(width_);
    if (luma.stride == width_) {
        if (readBytes(luma.data, rowBytes * static_cast<std::size_t>(height_)) != rowBytes * height_)
            return truncated();
    } else {
        for (int y = 0; y < height_; ++y)
            if (readBytes(luma.row(y), rowBytes) != rowBytes) return truncated();
    }
    const std::int64_t chromaBytes = frameDataBytes_ - static_cast<std::int64_t>(width_) * height_;
    if (static_cast<std::int64_t>(skipBytes(chromaBytes)) != chromaBytes) return truncated();
    ++nextFrame_;
    return Status::ok();
}

Status Y4mReader::seekFrame(int index)
{
    if (!isOpen()) return Status::error(EBADF, "y4m: seekFrame on a reader that is not open");
    if (!seekable_)
        return Status::error(ESPIPE, "%s: cannot seek to frame %d: the stream is not seekable", name_, index);
    const int count = frameCount();
    if (index < 0 || index >= count)
        return Status::error(ERANGE, "%s: frame %d out of range (the video has %d frames)", name_, index, count);
    // The frames up to the irregular one are still where arithmetic says.
    if (irregularHeaderFrame_ >= 0 && index > irregularHeaderFrame_)
        return Status::error(EINVAL,
                             "%s: cannot seek to frame %d: frame %d's header is not %lld bytes long like the first "
                             "frame's, so the frames after it cannot be located by arithmetic",
                             name_, index, irregularHeaderFrame_, (long long)frameHeaderBytes_);
    const std::int64_t offset = dataStart_ + static_cast<std::int64_t>(index) * (frameHeaderBytes_ + frameDataBytes_);
    if (!seekTo(offset))
        return Status::error(EIO, "%s: cannot seek to frame %d at byte %lld", name_, index, (long long)offset);
    nextFrame_ = index;
    return Status::ok();
}

int Y4mReader::frameCount() const
{
    if (!isOpen() || !seekable_) return -1;
    const std::int64_t size = streamSize();
    if (size <= dataStart_) return 0;
    const std::int64_t count = (size - dataStart_) / (frameHeaderBytes_ + frameDataBytes_);
    return count > INT_MAX ? INT_MAX : static_cast<int>(count);
}

int Y4mReader::getByte()
{
    if (memory_ != nullptr) {
        if (pos_ >= static_cast<std::int64_t>(memorySize_)) return -1;
        return memory_[pos_++];
    }
    const int c = std::fgetc(file_);
    if (c != EOF) ++pos_;
    return c == EOF ? -1 : c;
}

std::size_t Y4mReader::readBytes(void *dst, std::size_t n)
{
    if (memory_ != nullptr) {
        const std::size_t available = memorySize_ - static_cast<std::size_t>(pos_);
        const std::size_t count = n < available ? n : available;
        std::memcpy(dst, memory_ + pos_, count);
        pos_ += static_cast<std::int64_t>(count);
        return count;
    }
    const std::size_t count = std::fread(dst, 1, n, file_);
    pos_ += static_cast<std::int64_t>(count);
    return count;
}

std::size_t Y4mReader::skipBytes(std::int64_t n)
{
    if (n <= 0) return 0;
    if (memory_ != nullptr) {
        const std::int64_t available = static_cast<std::int64_t>(memorySize_) - pos_;
        const std::int64_t count = n < available ? n : available;
        pos_ += count;
        return static_cast<std::size_t>(count);
    }
    if (seekable_ && fseeko(file_, static_cast<off_t>(n - 1), SEEK_CUR) == 0) {
        // Seeking past the end succeeds, so read the last byte to know it is there.
        if (std::fgetc(file_) != EOF) {
            pos_ += n;
            return static_cast<std::size_t>(n);
        }
        std::clearerr(file_);
        const std::int64_t end = streamSize();
        const std::int64_t target = end < pos_ ? pos_ : end;
        fseeko(file_, static_cast<off_t>(target), SEEK_SET);
        const std::int64_t count = target - pos_;
        pos_ = target;
        return static_cast<std::size_t>(count);
    }
    // A pipe: read and discard.
    std::uint8_t discard[1024];
    std::int64_t skipped = 0;
    while (skipped < n) {
        const std::int64_t want = n - skipped < static_cast<std::int64_t>(sizeof(discard)) ? n - skipped
                                                                                        : static_cast<std::int64_t>(sizeof(discard));
        const std::size_t got = readBytes(discard, static_cast<std::size_t>(want));
        skipped += static_cast<std::int64_t>(got);
        if (got < static_cast<std::size_t>(want)) break;
    }
    return static_cast<std::size_t>(skipped);
}

bool Y4mReader::seekTo(std::int64_t offset)
{
    if (memory_ != nullptr) {
        if (offset < 0 || offset > static_cast<std::int64_t>(memorySize_)) return false;
        pos_ = offset;
        return true;
    }
    if (!seekable_ || fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) return false;
    pos_ = offset;
    return true;
}

std::int64_t Y4mReader::streamSize() const
{
    if (memory_ != nullptr) return static_cast<std::int64_t>(memorySize_);
    struct stat info;
    if (file_ == nullptr || fstat(fileno(file_), &info) != 0) return -1;
    return static_cast<std::int64_t>(info.st_size);
}

// ---------------------------------------------------------------- writer

Status Y4mWriter::open(const char *path, int width, int height, int fpsNum, int fpsDen, Y4mColour colour)
{
    ET_TRY(close());
    if (width <= 0 || height <= 0)
        return Status::error(EINVAL, "%s: bad video size %d x %d", path, width, height);
    if (fpsNum <= 0 || fpsDen <= 0)
        return Status::error(EINVAL, "%s: bad frame rate %d/%d", path, fpsNum, fpsDen);
    const char *colourTags = "";
    switch (colour) {
    case Y4mColour::Mono: colourTags = "Cmono"; break;
    case Y4mColour::Yuv420: colourTags = "C420jpeg XYSCSS=420JPEG"; break;
    case Y4mColour::Yuv422: colourTags = "C422 XYSCSS=422"; break;
    case Y4mColour::Yuv444: colourTags = "C444 XYSCSS=444"; break;
    }
    if (std::strcmp(path, "-") == 0) {
        file_ = stdout;
        ownsFile_ = false;
    } else {
        file_ = std::fopen(path, "wb");
        if (file_ == nullptr) return Status::error(errno, "%s: cannot create: %s", path, std::strerror(errno));
        ownsFile_ = true;
    }
    copyName(name_, sizeof(name_), path);
    width_ = width;
    height_ = height;
    colour_ = colour;
    framesWritten_ = 0;
    if (std::fprintf(file_, "YUV4MPEG2 W%d H%d F%d:%d Ip A1:1 %s XCOLORRANGE=FULL\n", width, height, fpsNum, fpsDen,
                     colourTags) < 0) {
        Status status = writeFailed();
        (void)close();
        return status;
    }
    return Status::ok();
}

Status Y4mWriter::writeFailed() const
{
    return Status::error(EIO, "%s: write failed at frame %d: %s", name_, framesWritten_, std::strerror(errno));
}

Status Y4mWriter::writePlane(const ImageView<const std::uint8_t> &plane)
{
    const std::size_t rowBytes = static_cast<std::size_t>(plane.width);
    if (plane.stride == plane.width) {
        const std::size_t bytes = rowBytes * static_cast<std::size_t>(plane.height);
        if (std::fwrite(plane.data, 1, bytes, file_) != bytes) return writeFailed();
        return Status::ok();
    }
    for (int y = 0; y < plane.height; ++y)
        if (std::fwrite(plane.row(y), 1, rowBytes, file_) != rowBytes) return writeFailed();
    return Status::ok();
}

Status Y4mWriter::writeFrame(const ImageView<const std::uint8_t> &luma)
{
    if (file_ == nullptr) return Status::error(EBADF, "y4m: writeFrame on a writer that is not open");
    if (luma.data == nullptr || !luma.sameSize(width_, height_))
        return Status::error(EINVAL, "%s: frame %d: luma is %d x %d, the video %d x %d", name_, framesWritten_,
                             luma.width, luma.height, width_, height_);
    if (std::fputs("FRAME\n", file_) < 0) return writeFailed();
    ET_TRY(writePlane(luma));
    int chromaWidth = 0, chromaHeight = 0;
    y4mChromaSize(colour_, width_, height_, chromaWidth, chromaHeight);
    std::uint8_t grey[1024];
    std::memset(grey, 128, sizeof(grey));
    std::int64_t remaining = 2 * static_cast<std::int64_t>(chromaWidth) * chromaHeight;
    while (remaining > 0) {
        const std::size_t chunk = remaining < static_cast<std::int64_t>(sizeof(grey)) ? static_cast<std::size_t>(remaining)
                                                                                      : sizeof(grey);
        if (std::fwrite(grey, 1, chunk, file_) != chunk) return writeFailed();
        remaining -= static_cast<std::int64_t>(chunk);
    }
    ++framesWritten_;
    return Status::ok();
}

Status Y4mWriter::writeFrameYuv(const ImageView<const std::uint8_t> &y, const ImageView<const std::uint8_t> &u,
                                const ImageView<const std::uint8_t> &v)
{
    if (file_ == nullptr) return Status::error(EBADF, "y4m: writeFrameYuv on a writer that is not open");
    if (colour_ == Y4mColour::Mono) return writeFrame(y);
    int chromaWidth = 0, chromaHeight = 0;
    y4mChromaSize(colour_, width_, height_, chromaWidth, chromaHeight);
    if (y.data == nullptr || !y.sameSize(width_, height_))
        return Status::error(EINVAL, "%s: frame %d: Y plane is %d x %d, the video %d x %d", name_, framesWritten_,
                             y.width, y.height, width_, height_);
    if (u.data == nullptr || v.data == nullptr || !u.sameSize(chromaWidth, chromaHeight) ||
        !v.sameSize(chromaWidth, chromaHeight))
        return Status::error(EINVAL, "%s: frame %d: chroma planes are %d x %d and %d x %d, expected %d x %d", name_,
                             framesWritten_, u.width, u.height, v.width, v.height, chromaWidth, chromaHeight);
    if (std::fputs("FRAME\n", file_) < 0) return writeFailed();
    ET_TRY(writePlane(y));
    ET_TRY(writePlane(u));
    ET_TRY(writePlane(v));
    ++framesWritten_;
    return Status::ok();
}

Status Y4mWriter::close()
{
    if (file_ == nullptr) return Status::ok();
    const bool failed = std::ferror(file_) != 0;
    // cppcheck-suppress useClosedFile ; false positive: one of fclose and fflush runs, never both
    const int result = ownsFile_ ? std::fclose(file_) : std::fflush(file_);
    file_ = nullptr;
    ownsFile_ = false;
    if (failed || result != 0)
        return Status::error(EIO, "%s: writing failed (after %d frames): %s", name_, framesWritten_, std::strerror(errno));
    return Status::ok();
}

// ---------------------------------------------------------------- colour

Status rgbToYuv(const ImageView<const Rgb8> &rgb, Y4mColour colour, const ImageView<std::uint8_t> &y,
                const ImageView<std::uint8_t> &u, const ImageView<std::uint8_t> &v)
{
    if (rgb.empty()) return Status::error(EINVAL, "rgbToYuv: empty image");
    if (y.data == nullptr || !y.sameSize(rgb.width, rgb.height))
        return Status::error(EINVAL, "rgbToYuv: Y plane is %d x %d, the image %d x %d", y.width, y.height, rgb.width,
                             rgb.height);
    int chromaWidth = 0, chromaHeight = 0;
    y4mChromaSize(colour, rgb.width, rgb.height, chromaWidth, chromaHeight);
    if (colour != Y4mColour::Mono &&
        (u.data == nullptr || v.data == nullptr || !u.sameSize(chromaWidth, chromaHeight) ||
         !v.sameSize(chromaWidth, chromaHeight)))
        return Status::error(EINVAL, "rgbToYuv: chroma planes are %d x %d and %d x %d, expected %d x %d", u.width,
                             u.height, v.width, v.height, chromaWidth, chromaHeight);

    for (int row = 0; row < rgb.height; ++row) {
        const Rgb8 *in = rgb.row(row);
        std::uint8_t *out = y.row(row);
        for (int x = 0; x < rgb.width; ++x)
            out[x] = clampToByte(0.299f * in[x].r + 0.587f * in[x].g + 0.114f * in[x].b);
    }
    if (colour == Y4mColour::Mono) return Status::ok();

    // Chroma is linear in RGB, so the mean chroma of a block is the chroma of its mean colour.
    const int blockWidth = chromaWidth == rgb.width ? 1 : 2;
    const int blockHeight = chromaHeight == rgb.height ? 1 : 2;
    for (int cy = 0; cy < chromaHeight; ++cy) {
        for (int cx = 0; cx < chromaWidth; ++cx) {
            float r = 0, g = 0, b = 0;
            int n = 0;
            for (int dy = 0; dy < blockHeight; ++dy) {
                const int py = cy * blockHeight + dy;
                if (py >= rgb.height) break;
                for (int dx = 0; dx < blockWidth; ++dx) {
                    const int px = cx * blockWidth + dx;
                    if (px >= rgb.width) break;
                    const Rgb8 &p = rgb.at(px, py);
                    r += p.r;
                    g += p.g;
                    b += p.b;
                    ++n;
                }
            }
            const float scale = 1.0f / static_cast<float>(n);
            r *= scale;
            g *= scale;
            b *= scale;
            u.at(cx, cy) = clampToByte(128.0f - 0.168736f * r - 0.331264f * g + 0.5f * b);
            v.at(cx, cy) = clampToByte(128.0f + 0.5f * r - 0.418688f * g - 0.081312f * b);
        }
    }
    return Status::ok();
}

}  // namespace eigentrack
