# 64-bit ARM Linux boards (Raspberry Pi 3/4/5, Rock, Odroid, Jetson ...)
# with Debian's cross compiler: `apt-get install g++-aarch64-linux-gnu
# qemu-user` (tools/scripts/setup-cross.sh), then `cmake --preset aarch64`.
#
# Tuning: -mcpu=cortex-a72 (Raspberry Pi 4, the reference board). It
# schedules for the A72 and uses only ARMv8.0-A + CRC instructions, so the
# same binary runs on the A53 (Pi 3, Pi Zero 2) and the A76 (Pi 5); for a
# Pi 5 only, -mcpu=cortex-a76 gains a few per cent. Override with
# -DEIGENTRACK_CROSS_TUNING="-mcpu=...".
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(EIGENTRACK_CROSS_TRIPLET aarch64-linux-gnu)
set(EIGENTRACK_CROSS_QEMU qemu-aarch64)
if(NOT DEFINED EIGENTRACK_CROSS_TUNING)
  set(EIGENTRACK_CROSS_TUNING "-mcpu=cortex-a72")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
