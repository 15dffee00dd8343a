// The one file that speaks libcamera. Built against Debian 12's 0.0.3; it
// keeps to calls that Raspberry Pi OS's newer libcamera (0.1 and later)
// has unchanged, so a difference between versions shows up here only.
#include "eigentrack/hal/libcamera_source.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <libcamera/libcamera.h>

#include "eigentrack/hal/luma_conversion.hpp"
#include "eigentrack/hal/spsc_queue.hpp"

namespace eigentrack::hal {

namespace lc = libcamera;

namespace {

constexpr int kMaxRequests = 8;

struct FormatChoice {
    lc::PixelFormat format;
    const char *name;
    bool packed;
    PackedFormat packedFormat;
};

// libcamera's RGB888 is DRM's: 24-bit little-endian R:G:B, bytes B G R.
const FormatChoice kFormats[] = {
    {lc::formats::R8, "R8", false, PackedFormat::Yuyv},
    {lc::formats::NV12, "NV12", false, PackedFormat::Yuyv},
    {lc::formats::NV21, "NV21", false, PackedFormat::Yuyv},
    {lc::formats::YUV420, "YUV420", false, PackedFormat::Yuyv},
    {lc::formats::YVU420, "YVU420", false, PackedFormat::Yuyv},
    {lc::formats::YUYV, "YUYV", true, PackedFormat::Yuyv},
    {lc::formats::UYVY, "UYVY", true, PackedFormat::Uyvy},
    {lc::formats::BGR888, "BGR888", true, PackedFormat::Rgb24},
    {lc::formats::RGB888, "RGB888", true, PackedFormat::Bgr24},
};

bool isIndex(const char *text)
{
    if (!*text) return false;
    for (const char *p = text; *p; ++p)
        if (*p < '0' || *p > '9') return false;
    return true;
}

}  // namespace

struct LibcameraSource::Impl {
    struct Mapping {
        void *address = nullptr;
        std::size_t length = 0;
        const std::uint8_t *luma = nullptr;
    };

    std::unique_ptr<lc::CameraManager> manager;
    std::shared_ptr<lc::Camera> camera;
    bool acquired = false;
    bool connected = false;
    std::unique_ptr<lc::CameraConfiguration> config;
    lc::Stream *stream = nullptr;
    std::unique_ptr<lc::FrameBufferAllocator> allocator;
    std::vector<std::unique_ptr<lc::Request>> requests;
    Mapping mappings[kMaxRequests];
    bool queued[kMaxRequests] = {};
    int stride = 0;
    std::size_t frameBytes = 0;
    PackedFormat packedFormat = PackedFormat::Yuyv;
    std::int64_t frameDurationUs = 0;
    bool running = false;

    // Shared with libcamera's thread.
    SpscQueue<int, 16> completed;
    std::atomic<bool> disconnected{false};
    std::atomic<long long> overflows{0};
    int eventFd = -1;

    // On libcamera's thread: hand the request over, wake the consumer.
    void onRequestCompleted(lc::Request *request)
    {
        if (request->status() == lc::Request::RequestCancelled) return;
        if (!completed.push(static_cast<int>(request->cookie()))) overflows.fetch_add(1, std::memory_order_relaxed);
        const std::uint64_t one = 1;
        (void)!::write(eventFd, &one, sizeof(one));
    }
    void onDisconnected()
    {
        disconnected.store(true, std::memory_order_release);
        const std::uint64_t one = 1;
        (void)!::write(eventFd, &one, sizeof(one));
    }
};

Status LibcameraSource::open(const SourceSettings &settings)
{
    close();
    std::snprintf(name_, sizeof(name_), "libcamera:%s", target_);
    impl_ = new Impl;
    Impl &d = *impl_;
    d.eventFd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (d.eventFd < 0) return Status::error(errno, "%s: eventfd failed: %s", name_, std::strerror(errno));

    d.manager = std::make_unique<lc::CameraManager>();
    int ret = d.manager->start();
    if (ret < 0) return Status::error(-ret, "%s: CameraManager::start failed: %s", name_, std::strerror(-ret));
    const std::vector<std::shared_ptr<lc::Camera>> cameras = d.manager->cameras();
    if (isIndex(target_)) {
        const unsigned long index = std::strtoul(target_, nullptr, 10);
        if (index < cameras.size()) d.camera = cameras[index];
    } else {
        d.camera = d.manager->get(target_);
    }
    if (!d.camera)
        return Status::error(ENODEV, "%s: no such camera (libcamera %s sees %zu camera%s%s%s)", name_,
                             lc::CameraManager::version().c_str(), cameras.size(), cameras.size() == 1 ? "" : "s",
                             cameras.empty() ? "" : ", the first is ", cameras.empty() ? "" : cameras[0]->id().c_str());
    std::snprintf(name_, sizeof(name_), "libcamera:%s (%.60s)", target_, d.camera->id().c_str());
    ret = d.camera->acquire();
    if (ret < 0) return Status::error(-ret, "%s: Camera::acquire failed: %s", name_, std::strerror(-ret));
    d.acquired = true;

    const lc::StreamRoles roles{lc::StreamRole::Viewfinder};
    d.config = d.camera->generateConfiguration(roles);
    if (!d.config || d.config->size() != 1)
        return Status::error(ENOTSUP, "%s: Camera::generateConfiguration gave no viewfinder stream", name_);
    lc::StreamConfiguration &sc = d.config->at(0);
    const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
    const FormatChoice *choice = nullptr;
    for (const FormatChoice &f : kFormats) {
        for (const lc::PixelFormat &p : offered)
            if (p == f.format) choice = &f;
        if (choice) break;
    }
    if (!choice)
        return Status::error(ENOTSUP, "%s: the viewfinder offers none of R8, NV12, NV21, YUV420, YVU420, YUYV, UYVY, "
                                      "BGR888, RGB888", name_);
    sc.pixelFormat = choice->format;
    sc.size = lc::Size(static_cast<unsigned>(settings.width), static_cast<unsigned>(settings.height));
    if (sc.bufferCount > kMaxRequests) sc.bufferCount = kMaxRequests;
    if (d.config->validate() == lc::CameraConfiguration::Invalid)
        return Status::error(EINVAL, "%s: CameraConfiguration::validate: %s %d x %d is invalid", name_, choice->name,
                             settings.width, settings.height);
    if (sc.pixelFormat != choice->format)
        return Status::error(ENOTSUP, "%s: CameraConfiguration::validate replaced %s by %s", name_, choice->name,
                             sc.pixelFormat.toString().c_str());
    const int w = static_cast<int>(sc.size.width), h = static_cast<int>(sc.size.height);
    if (w <= 0 || h <= 0 || w > kMaxImageWidth || h > kMaxImageHeight)
        return Status::error(ERANGE, "%s: CameraConfiguration::validate chose %d x %d, beyond kMaxImageWidth x "
                                     "kMaxImageHeight = %d x %d", name_, w, h, kMaxImageWidth, kMaxImageHeight);
    ret = d.camera->configure(d.config.get());
    if (ret < 0) return Status::error(-ret, "%s: Camera::configure failed: %s", name_, std::strerror(-ret));

    d.stream = sc.stream();
    d.stride = static_cast<int>(sc.stride);
    d.packedFormat = choice->packedFormat;
    d.frameBytes = static_cast<std::size_t>(sc.stride) * sc.size.height;
    width_ = w;
    height_ = h;
    packed_ = choice->packed;
    std::snprintf(formatName_, sizeof(formatName_), "%s", choice->name);
    if (packed_)
        ET_TRY(copies_.resize(w, h));

    d.allocator = std::make_unique<lc::FrameBufferAllocator>(d.camera);
    ret = d.allocator->allocate(d.stream);
    if (ret < 0) return Status::error(-ret, "%s: FrameBufferAllocator::allocate failed: %s", name_, std::strerror(-ret));
    const std::vector<std::unique_ptr<lc::FrameBuffer>> &buffers = d.allocator->buffers(d.stream);
    if (buffers.size() < 2 || buffers.size() > static_cast<std::size_t>(kMaxRequests))
        return Status::error(ENOMEM, "%s: FrameBufferAllocator gave %zu buffers, need 2..%d", name_, buffers.size(),
                             kMaxRequests);
    for (std::size_t i = 0; i < buffers.size(); ++i) {
        std::unique_ptr<lc::Request> request = d.camera->createRequest(i);
        if (!request) return Status::error(ENOMEM, "%s: Camera::createRequest failed", name_);
        ret = request->addBuffer(d.stream, buffers[i].get());
        if (ret < 0) return Status::error(-ret, "%s: Request::addBuffer failed: %s", name_, std::strerror(-ret));
        // The luma plane is plane 0; map from the start of its dmabuf so
        // that the mapping's offset is page-aligned.
        const lc::FrameBuffer::Plane &plane = buffers[i]->planes()[0];
        const std::size_t length = plane.offset + plane.length;
        if (plane.length < d.frameBytes)
            return Status::error(EINVAL, "%s: buffer %zu plane 0 has %u bytes, a frame needs %zu", name_, i,
                                 plane.length, d.frameBytes);
        void *address = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
        if (address == MAP_FAILED) return Status::error(errno, "%s: mmap of buffer %zu failed: %s", name_, i, std::strerror(errno));
        d.mappings[i] = {address, length, static_cast<const std::uint8_t *>(address) + plane.offset};
        d.requests.push_back(std::move(request));
    }
    d.camera->requestCompleted.connect(&d, &Impl::onRequestCompleted);
    d.camera->disconnected.connect(&d, &Impl::onDisconnected);
    d.connected = true;

    fps_ = 0;
    const lc::ControlInfoMap &controls = d.camera->controls();
    if (settings.fps > 0 && controls.find(&lc::controls::FrameDurationLimits) != controls.end()) {
        d.frameDurationUs = std::llround(1e6 / settings.fps);
        fps_ = settings.fps;
    }
    return Status::ok();
}

Status LibcameraSource::start()
{
    if (!impl_ || !impl_->connected) return Status::error(EBADF, "%s: start() before open()", name_);
    Impl &d = *impl_;
    if (d.running) return Status::ok();
    lc::ControlList controls(lc::controls::controls);
    if (d.frameDurationUs > 0)
        controls.set(lc::controls::FrameDurationLimits,
                     lc::Span<const std::int64_t, 2>({d.frameDurationUs, d.frameDurationUs}));
    int ret = d.camera->start(&controls);
    if (ret < 0) return Status::error(-ret, "%s: Camera::start failed: %s", name_, std::strerror(-ret));
    d.running = true;
    sequenceGaps_.reset();
    copies_.releaseAll();
    for (std::size_t i = 0; i < d.requests.size(); ++i) {
        d.requests[i]->reuse(lc::Request::ReuseBuffers);
        ret = d.camera->queueRequest(d.requests[i].get());
        if (ret < 0) return Status::error(-ret, "%s: Camera::queueRequest failed: %s", name_, std::strerror(-ret));
        d.queued[i] = true;
    }
    return Status::ok();
}

Expected<Frame> LibcameraSource::waitFrame(int timeoutMs)
{
    if (!impl_ || !impl_->running) return Status::error(EINVAL, "%s: waitFrame() while not started", name_);
    Impl &d = *impl_;
    int copy = -1;
    if (packed_) {
        copy = copies_.free();
        if (copy < 0) return Status::error(EBUSY, "%s: both luma copies are held: release a frame first", name_);
    }
    const std::int64_t deadline = monotonicNowNs() + static_cast<std::int64_t>(timeoutMs) * 1000000LL;
    for (;;) {
        if (d.disconnected.load(std::memory_order_acquire))
            return Status::error(ENODEV, "%s: camera disconnected (unplugged?)", name_);
        int index = -1;
        if (!d.completed.pop(index)) {
            const std::int64_t left = deadline - monotonicNowNs();
            if (left <= 0) {
                if (timeoutMs > 0) ++stats_.timeouts;  // a zero timeout is a poll, not a wait
                return Status::error(ETIMEDOUT, "%s: no frame within %d ms", name_, timeoutMs);
            }
            pollfd pfd{d.eventFd, POLLIN, 0};
            const int ready = ::poll(&pfd, 1, static_cast<int>((left + 999999) / 1000000));
            if (ready < 0 && errno == EINTR) {
                ++stats_.interrupted;
            } else if (ready < 0) {
                return Status::error(errno, "%s: poll failed: %s", name_, std::strerror(errno));
            } else if (ready > 0) {
                std::uint64_t count;
                (void)!::read(d.eventFd, &count, sizeof(count));
            }
            continue;
        }
        if (index < 0 || index >= static_cast<int>(d.requests.size()))
            return Status::error(EIO, "%s: completed request %d of %zu", name_, index, d.requests.size());
        d.queued[index] = false;
        lc::Request *request = d.requests[index].get();
        lc::FrameBuffer *buffer = request->findBuffer(d.stream);
        const lc::FrameMetadata &meta = buffer->metadata();
        stats_.dropped += sequenceGaps_.next(meta.sequence);
        if (meta.status != lc::FrameMetadata::FrameSuccess) {
            ++stats_.errorFrames;
            Frame requeue;
            requeue.slot = index;
            const Status requeued = release(requeue);
            if (!requeued) {
                copies_.release(copy);
                return requeued;
            }
            return Status::error(EBADMSG, "%s: request %d completed with status %d (not FrameSuccess): frame %u "
                                          "skipped", name_, index, static_cast<int>(meta.status), meta.sequence);
        }
        Frame frame;
        frame.width = width_;
        frame.height = height_;
        frame.sequence = meta.sequence;
        frame.timestampNs = static_cast<std::int64_t>(meta.timestamp);  // CLOCK_MONOTONIC (V4L2's)
        if (packed_) {
            ET_TRY(copies_.deliver(copy, d.packedFormat, d.mappings[index].luma, d.stride, kCopySlot, frame, [&] {
                Frame requeue;
                requeue.slot = index;
                return release(requeue);
            }));
        } else {
            frame.luma = d.mappings[index].luma;
            frame.stride = d.stride;
            frame.slot = index;
        }
        ++stats_.frames;
        return frame;
    }
}

Status LibcameraSource::release(const Frame &frame)
{
    if (copies_.release(frame.slot - kCopySlot)) return Status::ok();
    if (!impl_ || frame.slot < 0 || frame.slot >= static_cast<int>(impl_->requests.size()) ||
        impl_->queued[frame.slot])
        return Status::error(EINVAL, "%s: release of frame %u, which is not held (slot %d)", name_, frame.sequence,
                             frame.slot);
    Impl &d = *impl_;
    if (!d.running) return Status::ok();
    lc::Request *request = d.requests[frame.slot].get();
    request->reuse(lc::Request::ReuseBuffers);
    const int ret = d.camera->queueRequest(request);
    if (ret == -ENODEV) return Status::error(ENODEV, "%s: Camera::queueRequest: camera disconnected", name_);
    if (ret < 0) return Status::error(-ret, "%s: Camera::queueRequest failed: %s", name_, std::strerror(-ret));
    d.queued[frame.slot] = true;
    return Status::ok();
}

Status LibcameraSource::stop()
{
    if (!impl_ || !impl_->running) return Status::ok();
    Impl &d = *impl_;
    d.running = false;
    const int ret = d.camera->stop();  // completes what is queued as cancelled
    int index;
    while (d.completed.pop(index)) {
    }
    for (bool &queued : d.queued) queued = false;
    copies_.releaseAll();
    if (ret < 0) return Status::error(-ret, "%s: Camera::stop failed: %s", name_, std::strerror(-ret));
    return Status::ok();
}

void LibcameraSource::close()
{
    if (!impl_) return;
    (void)stop();
    Impl &d = *impl_;
    if (d.connected) {
        d.camera->requestCompleted.disconnect(&d, &Impl::onRequestCompleted);
        d.camera->disconnected.disconnect(&d, &Impl::onDisconnected);
    }
    for (const Impl::Mapping &m : d.mappings)
        if (m.address) ::munmap(m.address, m.length);
    d.requests.clear();
    if (d.allocator && d.stream) (void)d.allocator->free(d.stream);
    d.allocator.reset();
    d.config.reset();
    if (d.acquired) (void)d.camera->release();
    d.camera.reset();
    if (d.manager) d.manager->stop();
    d.manager.reset();
    if (d.eventFd >= 0) ::close(d.eventFd);
    delete impl_;
    impl_ = nullptr;
}

}  // namespace eigentrack::hal
