#include "eigentrack/hal/source_spec.hpp"

#include <cstdio>
#include <cstring>

namespace eigentrack::hal {

namespace {

struct Scheme {
    const char *prefix;
    SourceKind kind;
};

constexpr Scheme kSchemes[] = {
    {"v4l2:", SourceKind::V4l2},
    {"libcamera:", SourceKind::Libcamera},
    {"file:", SourceKind::File},
};

}  // namespace

const char *sourceKindName(SourceKind kind)
{
    switch (kind) {
    case SourceKind::V4l2: return "v4l2";
    case SourceKind::Libcamera: return "libcamera";
    case SourceKind::File: return "file";
    }
    return "?";
}

Expected<SourceSpec> parseSourceSpec(const char *text)
{
    for (const Scheme &scheme : kSchemes) {
        const std::size_t n = std::strlen(scheme.prefix);
        if (std::strncmp(text, scheme.prefix, n) != 0) continue;
        const char *target = text + n;
        const std::size_t length = std::strlen(target);
        if (length == 0) return Status::error(EINVAL, "source '%s': nothing after '%s'", text, scheme.prefix);
        if (length >= static_cast<std::size_t>(kMaxSourceTarget))
            return Status::error(ERANGE, "source '%.40s...': %zu bytes after '%s' exceed kMaxSourceTarget = %d", text,
                                 length, scheme.prefix, kMaxSourceTarget - 1);
        SourceSpec spec;
        spec.kind = scheme.kind;
        std::memcpy(spec.target, target, length + 1);
        return spec;
    }
    return Status::error(EINVAL, "source '%s': expected v4l2:/dev/videoN, libcamera:N or file:clip.y4m", text);
}

}  // namespace eigentrack::hal
