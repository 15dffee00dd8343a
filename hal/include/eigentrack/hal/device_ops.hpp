#pragma once
// The system calls a V4L2 source makes, as a table of functions, so that
// tests can put a fake device behind them (EAGAIN, EIO, ENODEV mid-stream,
// a buffer flagged as corrupt, a gap in the sequence numbers) that the
// kernel's drivers do not produce on demand. Each function behaves like the
// libc call of the same name: -1 (MAP_FAILED for mmap) and errno on failure.

#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace eigentrack::hal {

struct DeviceOps {
    int (*open)(void *context, const char *path, int flags);
    int (*close)(void *context, int fd);
    int (*ioctl)(void *context, int fd, unsigned long request, void *arg);
    int (*poll)(void *context, struct pollfd *fds, nfds_t count, int timeoutMs);
    void *(*mmap)(void *context, std::size_t length, int prot, int flags, int fd, off_t offset);
    int (*munmap)(void *context, void *address, std::size_t length);
    void *context;
};

// The real system calls.
const DeviceOps &systemDeviceOps();

}  // namespace eigentrack::hal
