#pragma once
// What the fuzz targets share: the input as a file, for the readers that
// only take a path (as eigentrackd and the tools call them), and a check
// that turns a broken invariant into a finding.

#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "eigentrack/status.hpp"

namespace eigentrack::fuzz {

// A finding: the parser accepted something it should not have, or two ways
// of reading the same bytes disagree. abort() makes libFuzzer save the input.
#define FUZZ_CHECK(condition, ...)                                           \
    do {                                                                     \
        if (!(condition)) {                                                  \
            std::fprintf(stderr, "FUZZ_CHECK(%s) failed at %s:%d: ", #condition, __FILE__, __LINE__); \
            std::fprintf(stderr, __VA_ARGS__);                               \
            std::fputc('\n', stderr);                                        \
            std::abort();                                                    \
        }                                                                    \
    } while (0)

// Every failure must say what went wrong.
inline void checkFailure(const Status &status)
{
    FUZZ_CHECK(status.code() < 0, "failure with code %d", status.code());
    FUZZ_CHECK(status.message()[0] != '\0', "failure (code %d) without a message", status.code());
}

inline constexpr int kMaxScratchFiles = 4;
inline char scratchPaths[kMaxScratchFiles][256];
inline const char *scratchTags[kMaxScratchFiles] = {};

inline void removeScratchFiles()
{
    for (int i = 0; i < kMaxScratchFiles && scratchTags[i] != nullptr; ++i) ::unlink(scratchPaths[i]);
}

// A per-process scratch file named for `tag` (on tmpfs when there is one),
// removed at exit; the same path every call, so that messages compare.
inline const char *scratchPath(const char *tag)
{
    for (int i = 0; i < kMaxScratchFiles; ++i) {
        if (scratchTags[i] != nullptr && std::strcmp(scratchTags[i], tag) == 0) return scratchPaths[i];
        if (scratchTags[i] == nullptr) {
            const char *tmp = std::getenv("TMPDIR");
            const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : (tmp != nullptr ? tmp : "/tmp");
            std::snprintf(scratchPaths[i], sizeof(scratchPaths[i]), "%s/eigentrack-fuzz-%d-%s", dir,
                          static_cast<int>(getpid()), tag);
            if (i == 0) std::atexit(removeScratchFiles);
            scratchTags[i] = tag;
            return scratchPaths[i];
        }
    }
    std::abort();
}

// Writes the bytes to scratchPath(tag) and returns the path.
inline const char *writeScratch(const char *tag, const void *data, std::size_t size)
{
    const char *path = scratchPath(tag);
    const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    FUZZ_CHECK(fd >= 0, "cannot create %s", path);
    const auto *bytes = static_cast<const std::uint8_t *>(data);
    for (std::size_t done = 0; done < size;) {
        const ssize_t n = ::write(fd, bytes + done, size - done);
        FUZZ_CHECK(n > 0, "cannot write %s", path);
        done += static_cast<std::size_t>(n);
    }
    ::close(fd);
    return path;
}

// Reads a whole file into buffer (at most capacity bytes); returns its size.
inline std::size_t readWhole(const char *path, char *buffer, std::size_t capacity)
{
    std::FILE *file = std::fopen(path, "rb");
    FUZZ_CHECK(file != nullptr, "cannot open %s", path);
    const std::size_t n = std::fread(buffer, 1, capacity, file);
    std::fclose(file);
    return n;
}

}  // namespace eigentrack::fuzz
