#pragma once
// YUV4MPEG2 (.y4m) video, 8-bit, progressive, as written by
// `ffmpeg -f yuv4mpegpipe` and read by ffplay/mpv (docs/interfaces.md).
//
// Stream header: "YUV4MPEG2" then space-separated tags up to '\n':
//   W<width> H<height> F<num>:<den> I<p|?> A<n>:<d> C<colour> X<anything>
// W and H are required; F defaults to 25:1 when absent or F0:0 (ffmpeg's
// reading); A and X are ignored; I? is read as progressive; It/Ib/Im are
// refused. Colour spaces: 420jpeg, 420mpeg2, 420paldv, 420 (the default when
// C is absent), 422, 444, mono. Each frame is "FRAME[ params]\n" followed by
// the Y plane and, unless mono, the Cb and Cr planes; the tracker keeps only Y.

#include <cstdint>
#include <cstdio>

#include "eigentrack/image.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

enum class Y4mColour { Mono, Yuv420, Yuv422, Yuv444 };

// Longest stream header tag that is interpreted (W, H, F, I, C); A and X
// tags are skipped unread, and the whole header line is bounded by
// kMaxLineLength. Both are ERANGE errors naming the capacity.
inline constexpr int kMaxY4mTagLength = 64;

// Size of each chroma plane (0 × 0 for mono); odd sizes round up.
void y4mChromaSize(Y4mColour colour, int width, int height, int &chromaWidth, int &chromaHeight);

// readFrame's status at a clean end of the stream (code −ENODATA).
inline bool isEndOfStream(const Status &status)
{
    return status.code() == -ENODATA;
}

class Y4mReader {
public:
    Y4mReader() = default;
    ~Y4mReader() { close(); }
    Y4mReader(const Y4mReader &) = delete;
    Y4mReader &operator=(const Y4mReader &) = delete;

    // Opens a file ("-" is standard input) and parses its stream header.
    // Errors name the file and the byte offset; a frame larger than
    // kMaxImageWidth × kMaxImageHeight is refused naming the capacity.
    Status open(const char *path);
    // The same from bytes in memory (kept, not copied: they must outlive the
    // reader); name is used in messages.
    Status openMemory(const std::uint8_t *data, std::size_t size, const char *name);
    void close();

    // Reads the next frame's luma into a view of exactly width() × height().
    // At a clean end of the stream returns a Status with isEndOfStream();
    // a partial frame or a damaged "FRAME" marker is an error naming the
    // frame index and the byte offset.
    Status readFrame(const ImageView<std::uint8_t> &luma);
    template <std::size_t N>
    Status readFrame(ImageBuffer<std::uint8_t, N> &luma)
    {
        ET_TRY(luma.resize(width_, height_));
        return readFrame(luma.view());
    }

    // Positions the stream before frame `index` (0-based). Frames have a
    // fixed size, so this is arithmetic, assuming every frame's header is as
    // long as the first one's (true of every writer we know). Once a frame
    // with a header of another length has been read, seeking past it is
    // refused; before that, the next readFrame reports a bad marker. Needs a
    // seekable stream.
    Status seekFrame(int index);

    bool isOpen() const { return file_ != nullptr || memory_ != nullptr; }
    int width() const { return width_; }
    int height() const { return height_; }
    Y4mColour colour() const { return colour_; }
    const char *colourTag() const { return colourTag_; }  // e.g. "420jpeg", as in the header
    int frameRateNum() const { return fpsNum_; }
    int frameRateDen() const { return fpsDen_; }
    double frameRate() const { return static_cast<double>(fpsNum_) / fpsDen_; }
    // Whole frames in the stream, from its size; −1 when not seekable (a pipe).
    // A truncated last frame is not counted (reading it is an error).
    int frameCount() const;
    int nextFrameIndex() const { return nextFrame_; }
    // Bytes of picture data per frame (all planes) and of the stream header.
    std::int64_t frameDataBytes() const { return frameDataBytes_; }
    std::int64_t headerBytes() const { return dataStart_; }

private:
    Status parseHeader();
    Status parseHeaderTag(const char *tag, int length, std::int64_t offset);
    Status readFrameHeader(std::int64_t &length, bool &endOfStream);
    Status truncated() const;

    // Byte source: a FILE or memory, with the position tracked here so that
    // messages can name it even on pipes.
    int getByte();
    std::size_t readBytes(void *dst, std::size_t n);
    std::size_t skipBytes(std::int64_t n);
    bool seekTo(std::int64_t offset);
    std::int64_t streamSize() const;

    std::FILE *file_ = nullptr;
    bool ownsFile_ = false;
    bool seekable_ = false;
    const std::uint8_t *memory_ = nullptr;
    std::size_t memorySize_ = 0;
    std::int64_t pos_ = 0;
    char name_[128] = {};

    int width_ = 0;
    int height_ = 0;
    Y4mColour colour_ = Y4mColour::Yuv420;
    char colourTag_[16] = "420";
    int fpsNum_ = 25;
    int fpsDen_ = 1;
    std::int64_t dataStart_ = 0;
    std::int64_t frameHeaderBytes_ = 6;  // "FRAME\n"
    int irregularHeaderFrame_ = -1;      // first frame whose header is not frameHeaderBytes_ long
    std::int64_t frameDataBytes_ = 0;
    int nextFrame_ = 0;
};

class Y4mWriter {
public:
    Y4mWriter() = default;
    ~Y4mWriter() { (void)close(); }
    Y4mWriter(const Y4mWriter &) = delete;
    Y4mWriter &operator=(const Y4mWriter &) = delete;

    // Creates the file ("-" is standard output) and writes the stream header:
    // Cmono, C420jpeg, C422 or C444, progressive, square pixels, full range
    // (XCOLORRANGE=FULL, as rgbToYuv produces).
    Status open(const char *path, int width, int height, int fpsNum, int fpsDen, Y4mColour colour);
    // A frame from its luma; chroma planes, if any, are neutral grey (128).
    Status writeFrame(const ImageView<const std::uint8_t> &luma);
    // A frame from its planes, sized as y4mChromaSize says (u, v ignored for mono).
    Status writeFrameYuv(const ImageView<const std::uint8_t> &y, const ImageView<const std::uint8_t> &u,
                         const ImageView<const std::uint8_t> &v);
    // Flushes and closes; reports a failed write (disk full) that fclose sees.
    Status close();

    bool isOpen() const { return file_ != nullptr; }
    int framesWritten() const { return framesWritten_; }

private:
    Status writePlane(const ImageView<const std::uint8_t> &plane);
    Status writeFailed() const;

    std::FILE *file_ = nullptr;
    bool ownsFile_ = false;
    char name_[128] = {};
    int width_ = 0;
    int height_ = 0;
    Y4mColour colour_ = Y4mColour::Mono;
    int framesWritten_ = 0;
};

// BT.601 full range ("JPEG" YCbCr, what C420jpeg + XCOLORRANGE=FULL means):
//   Y  =       0.299    R + 0.587    G + 0.114    B
//   Cb = 128 − 0.168736 R − 0.331264 G + 0.5      B
//   Cr = 128 + 0.5      R − 0.418688 G − 0.081312 B
// rounded to nearest and clamped to 0..255.
struct Rgb8 {
    std::uint8_t r, g, b;
};

inline std::uint8_t clampToByte(float value)
{
    value += 0.5f;
    return static_cast<std::uint8_t>(value <= 0.0f ? 0.0f : (value >= 255.0f ? 255.0f : value));
}

inline void rgbToYuv(Rgb8 rgb, std::uint8_t &y, std::uint8_t &u, std::uint8_t &v)
{
    const float r = rgb.r, g = rgb.g, b = rgb.b;
    y = clampToByte(0.299f * r + 0.587f * g + 0.114f * b);
    u = clampToByte(128.0f - 0.168736f * r - 0.331264f * g + 0.5f * b);
    v = clampToByte(128.0f + 0.5f * r - 0.418688f * g - 0.081312f * b);
}

// Converts an RGB image into Y, Cb, Cr planes for the given Y4M colour: each
// subsampled chroma sample is the mean chroma of the 2 (422) or 2×2 (420)
// pixels it covers, the JPEG siting of C420jpeg. Plane sizes must match
// y4mChromaSize; u, v are ignored for mono.
Status rgbToYuv(const ImageView<const Rgb8> &rgb, Y4mColour colour, const ImageView<std::uint8_t> &y,
                const ImageView<std::uint8_t> &u, const ImageView<std::uint8_t> &v);

}  // namespace eigentrack
