#include "eigentrack/hal/device_ops.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace eigentrack::hal {

namespace {

int systemOpen(void *, const char *path, int flags) { return ::open(path, flags); }
int systemClose(void *, int fd) { return ::close(fd); }
int systemIoctl(void *, int fd, unsigned long request, void *arg) { return ::ioctl(fd, request, arg); }
int systemPoll(void *, struct pollfd *fds, nfds_t count, int timeoutMs) { return ::poll(fds, count, timeoutMs); }
void *systemMmap(void *, std::size_t length, int prot, int flags, int fd, off_t offset)
{
    return ::mmap(nullptr, length, prot, flags, fd, offset);
}
int systemMunmap(void *, void *address, std::size_t length) { return ::munmap(address, length); }

const DeviceOps kSystemOps = {systemOpen, systemClose, systemIoctl, systemPoll, systemMmap, systemMunmap, nullptr};

}  // namespace

const DeviceOps &systemDeviceOps()
{
    return kSystemOps;
}

}  // namespace eigentrack::hal
