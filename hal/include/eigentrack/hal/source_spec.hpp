#pragma once
// Where frames come from, as a user writes it:
//   v4l2:/dev/video0     a V4L2 capture device
//   libcamera:0          a libcamera camera by index, or libcamera:<id>
//   file:clip.y4m        recorded frames (Y4M)

#include "eigentrack/status.hpp"

namespace eigentrack::hal {

enum class SourceKind { V4l2, Libcamera, File };

inline constexpr int kMaxSourceTarget = 256;

struct SourceSpec {
    SourceKind kind = SourceKind::File;
    char target[kMaxSourceTarget] = {};  // device path, camera index or id, file path
};

// Fails naming the text when the scheme is unknown or the target empty or
// longer than kMaxSourceTarget − 1 bytes.
Expected<SourceSpec> parseSourceSpec(const char *text);

const char *sourceKindName(SourceKind kind);

}  // namespace eigentrack::hal
