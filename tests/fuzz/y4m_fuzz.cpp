// Y4M on arbitrary bytes, both ways eigentrack reads it: Y4mReader from
// memory (header, every frame, seeking) and the HAL's Y4mSource on a file
// (the reader's stdio path, as eigentrackd and `track` use it), unpaced,
// looping when the input's size is odd. Both must agree on every frame.

#include <cerrno>
#include <cstring>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/hal/y4m_source.hpp"
#include "eigentrack/y4m.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

// Frames compared between the memory and the file path.
constexpr int kComparedFrames = 8;

struct MemoryRead {
    bool opened = false;
    int width = 0, height = 0;
    int count = 0;   // frameCount()
    int frames = 0;  // read without error
    std::uint32_t checksum[kComparedFrames] = {};
};

std::uint32_t checksumOf(const std::uint8_t *luma, int stride, int width, int height)
{
    std::uint32_t crc = 0;
    for (int y = 0; y < height; ++y)
        crc = crc32Update(crc, luma + static_cast<std::ptrdiff_t>(y) * stride, static_cast<std::size_t>(width));
    return crc;
}

MemoryRead readFromMemory(const std::uint8_t *data, std::size_t size)
{
    static Y4mReader reader;
    static ImageBuffer<std::uint8_t, kMaxImagePixels> luma;
    MemoryRead result;
    const Status opened = reader.openMemory(data, size, "fuzz.y4m");
    if (!opened) {
        fuzz::checkFailure(opened);
        FUZZ_CHECK(!reader.isOpen(), "reader stays open after '%s'", opened.message());
        return result;
    }
    result.opened = true;
    result.width = reader.width();
    result.height = reader.height();
    FUZZ_CHECK(reader.width() >= 1 && reader.width() <= kMaxImageWidth, "width %d", reader.width());
    FUZZ_CHECK(reader.height() >= 1 && reader.height() <= kMaxImageHeight, "height %d", reader.height());
    FUZZ_CHECK(reader.frameRateNum() > 0 && reader.frameRateDen() > 0, "frame rate %d:%d", reader.frameRateNum(),
               reader.frameRateDen());
    // frameCount() assumes every frame header is as long as the first one
    // (y4m.hpp), so it may differ from the frames that read.
    const int count = reader.frameCount();
    result.count = count;
    FUZZ_CHECK(count >= 0 && static_cast<std::size_t>(count) <= size, "frame count %d for %zu bytes", count, size);

    // Every frame takes at least one byte, so this ends.
    for (;;) {
        const Status status = reader.readFrame(luma);
        if (!status) {
            fuzz::checkFailure(status);
            break;
        }
        if (result.frames < kComparedFrames)
            result.checksum[result.frames] = checksumOf(luma.view().data, luma.view().stride, reader.width(),
                                                        reader.height());
        ++result.frames;
    }
    if (count > 0) {
        // Refused only past a frame header of another length (y4m.hpp).
        const Status seek = reader.seekFrame(count - 1);
        const bool irregular = !seek && seek.code() == -EINVAL &&
                               std::strstr(seek.message(), "cannot be located by arithmetic") != nullptr;
        FUZZ_CHECK(seek.isOk() || irregular, "seekFrame(%d) of %d: %s", count - 1, count, seek.message());
        if (irregular) {
            fuzz::checkFailure(seek);
            FUZZ_CHECK(reader.seekFrame(0).isOk(), "seekFrame(0) refused after an irregular frame header");
        } else {
            const Status last = reader.readFrame(luma);
            if (!last) fuzz::checkFailure(last);
        }
    }
    FUZZ_CHECK(!reader.seekFrame(count < 0 ? 0 : count), "seekFrame(%d) past the end succeeded", count);
    reader.close();
    return result;
}

void readFromFile(const std::uint8_t *data, std::size_t size, const MemoryRead &memory)
{
    static const char *const path = fuzz::scratchPath("y4m");
    static hal::Y4mSource once(path, hal::Y4mSourceOptions{false, false});
    static hal::Y4mSource looped(path, hal::Y4mSourceOptions{false, true});
    const bool loop = (size & 1) != 0;
    hal::Y4mSource *source = loop ? &looped : &once;
    fuzz::writeScratch("y4m", data, size);

    const Status opened = source->open(hal::SourceSettings{});
    // Looping needs a frame to go back to.
    const bool expectOpen = memory.opened && !(loop && memory.count == 0);
    FUZZ_CHECK(opened.isOk() == expectOpen, "file open '%s' disagrees with memory open (%d)", opened.message(),
               expectOpen);
    if (!opened) {
        fuzz::checkFailure(opened);
        return;
    }
    FUZZ_CHECK(source->width() == memory.width && source->height() == memory.height, "size %d x %d vs %d x %d",
               source->width(), source->height(), memory.width, memory.height);
    FUZZ_CHECK(source->start().isOk(), "start failed");
    const int turns = loop ? 2 * kComparedFrames : kComparedFrames + 1;
    for (int i = 0; i < turns; ++i) {
        Expected<hal::Frame> frame = source->waitFrame(0);
        if (!frame) {
            fuzz::checkFailure(frame.status());
            // Without looping the file ends where memory reading ended.
            FUZZ_CHECK(loop || i == memory.frames || i >= kComparedFrames, "file stops at frame %d ('%s'), memory at %d",
                       i, frame.status().message(), memory.frames);
            break;
        }
        const int index = memory.frames > 0 ? i % memory.frames : i;
        if (index < kComparedFrames && index < memory.frames) {
            const std::uint32_t crc = checksumOf(frame->luma, frame->stride, frame->width, frame->height);
            FUZZ_CHECK(crc == memory.checksum[index], "frame %d differs between the file and memory", i);
        }
        FUZZ_CHECK(source->release(*frame).isOk(), "release failed");
    }
    source->close();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const MemoryRead memory = readFromMemory(data, size);
    readFromFile(data, size, memory);
    return 0;
}
