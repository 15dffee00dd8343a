# 32-bit ARM Linux boards with hardware floating point (Raspberry Pi 2,
# and Pi 3/4 running a 32-bit OS) with Debian's cross compiler: `apt-get
# install g++-arm-linux-gnueabihf qemu-user` (tools/scripts/setup-cross.sh),
# then `cmake --preset armhf`.
#
# Tuning: -mcpu=cortex-a7 -mfpu=neon-vfpv4 -mfloat-abi=hard. The Cortex-A7
# (Pi 2) is the oldest ARMv7-A core of the class; its NEON with VFPv4 (fused
# multiply-add) is also what the A53 and A72 offer in 32-bit mode, so one
# binary runs on all of them and Eigen gets NEON (Debian's own armhf baseline,
# VFPv3-D16 without NEON, would leave Eigen scalar). The hard-float ABI is
# Debian's armhf ABI and the only one its libraries use.
set(CMAKE_SYSTEM_PROCESSOR arm)
set(EIGENTRACK_CROSS_TRIPLET arm-linux-gnueabihf)
set(EIGENTRACK_CROSS_QEMU qemu-arm)
if(NOT DEFINED EIGENTRACK_CROSS_TUNING)
  set(EIGENTRACK_CROSS_TUNING "-mcpu=cortex-a7 -mfpu=neon-vfpv4 -mfloat-abi=hard")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
