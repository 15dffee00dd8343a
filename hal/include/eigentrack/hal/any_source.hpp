#pragma once
// One frame source of any kind, built in place from a SourceSpec: the
// program that reads `v4l2:…`, `libcamera:…` or `file:…` from its
// configuration holds one of these (in static storage: it is as large as
// the largest source, about 600 KiB) instead of allocating.

#include <cstddef>
#include <new>

#include "eigentrack/hal/source_spec.hpp"
#include "eigentrack/hal/v4l2_source.hpp"
#include "eigentrack/hal/y4m_source.hpp"

namespace eigentrack::hal {

class AnySource {
public:
    AnySource() = default;
    ~AnySource() { reset(); }
    AnySource(const AnySource &) = delete;
    AnySource &operator=(const AnySource &) = delete;

    // Builds (does not open) the source the spec names; fileOptions apply
    // to `file:`, deviceOps to `v4l2:` (tests put a fake device there).
    // Fails for `libcamera:` in a build without libcamera.
    Status create(const SourceSpec &spec, const Y4mSourceOptions &fileOptions,
                  const DeviceOps &deviceOps = systemDeviceOps());
    void reset();

    FrameSource *get() { return source_; }
    FrameSource &operator*() { return *source_; }
    FrameSource *operator->() { return source_; }
    const SourceSpec &spec() const { return spec_; }

private:
    static constexpr std::size_t kStorage = sizeof(V4l2Source) > sizeof(Y4mSource) ? sizeof(V4l2Source) : sizeof(Y4mSource);

    SourceSpec spec_;  // the sources keep pointers to its target
    FrameSource *source_ = nullptr;
    alignas(std::max_align_t) unsigned char storage_[kStorage];
};

}  // namespace eigentrack::hal
