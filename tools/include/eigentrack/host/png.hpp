#pragma once
// A dependency-free PNG writer for looking at images (renders, feature
// overlays, residual maps): 8-bit grey, grey+alpha, RGB or RGBA, stored with
// uncompressed deflate blocks. Files are larger than zlib's but every viewer
// reads them and nothing needs to be installed.

#include <cstdint>
#include <string>
#include <vector>

namespace eigentrack::host {

// Writes width × height pixels of `channels` (1 grey, 2 grey+alpha, 3 RGB,
// 4 RGBA) bytes each, row by row from the top. Throws std::runtime_error
// naming the path when the file cannot be written or the sizes disagree.
void writePng(const std::string &path, int width, int height, int channels, const std::uint8_t *pixels);
void writePng(const std::string &path, int width, int height, int channels, const std::vector<std::uint8_t> &pixels);

// The PNG file's bytes, for callers that store or send it themselves.
std::vector<std::uint8_t> encodePng(int width, int height, int channels, const std::uint8_t *pixels);

}  // namespace eigentrack::host
