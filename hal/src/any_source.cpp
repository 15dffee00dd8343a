#include "eigentrack/hal/any_source.hpp"

#if EIGENTRACK_HAVE_LIBCAMERA
#include "eigentrack/hal/libcamera_source.hpp"
#endif

namespace eigentrack::hal {

#if EIGENTRACK_HAVE_LIBCAMERA
static_assert(sizeof(LibcameraSource) <= sizeof(V4l2Source), "AnySource's storage must hold a LibcameraSource");
#endif

Status AnySource::create(const SourceSpec &spec, const Y4mSourceOptions &fileOptions, const DeviceOps &deviceOps)
{
    reset();
    spec_ = spec;
    switch (spec_.kind) {
    case SourceKind::V4l2:
        source_ = new (storage_) V4l2Source(spec_.target, deviceOps);
        return Status::ok();
    case SourceKind::File:
        source_ = new (storage_) Y4mSource(spec_.target, fileOptions);
        return Status::ok();
    case SourceKind::Libcamera:
#if EIGENTRACK_HAVE_LIBCAMERA
        source_ = new (storage_) LibcameraSource(spec_.target);
        return Status::ok();
#else
        return Status::error(ENOTSUP, "libcamera:%s: this build has no libcamera support (libcamera-dev was not "
                                      "found)", spec_.target);
#endif
    }
    return Status::error(EINVAL, "unknown source kind");
}

void AnySource::reset()
{
    if (source_) source_->~FrameSource();
    source_ = nullptr;
}

}  // namespace eigentrack::hal
