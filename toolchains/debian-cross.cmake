# Shared part of the Debian cross toolchain files: the caller sets
# EIGENTRACK_CROSS_TRIPLET (aarch64-linux-gnu, arm-linux-gnueabihf),
# EIGENTRACK_CROSS_QEMU (qemu-aarch64, qemu-arm), CMAKE_SYSTEM_PROCESSOR and
# the tuning flags, then includes this file.
#
# Debian's cross compilers (g++-<triplet>) keep the target's libc and
# libstdc++ under /usr/<triplet>; multiarch packages (`apt-get install
# libfoo-dev:arm64`) put the target's libraries in /usr/lib/<triplet> and
# share /usr/include with the host. Both are searched for target libraries;
# programs (cmake, qemu) always come from the host.

set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${EIGENTRACK_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${EIGENTRACK_CROSS_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${EIGENTRACK_CROSS_TRIPLET})

# "/" is the multiarch root: with CMAKE_LIBRARY_ARCHITECTURE set, libraries
# are looked up in /usr/lib/<triplet>, never in the host's /usr/lib/x86_64-*.
set(CMAKE_FIND_ROOT_PATH /usr/${EIGENTRACK_CROSS_TRIPLET} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and architecture-independent: use the host's copy,
# which the root path above would otherwise hide from find_package.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen's CMake package (header-only, from the host)")

# pkg-config sees the target's .pc files only (for example libcamera from
# `libcamera-dev:arm64`), never the host's, whose libraries would not link.
# This is what Debian's <triplet>-pkg-config wrapper does.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${EIGENTRACK_CROSS_TRIPLET}/pkgconfig:/usr/${EIGENTRACK_CROSS_TRIPLET}/lib/pkgconfig:/usr/share/pkgconfig")
unset(ENV{PKG_CONFIG_PATH})

# ctest, gtest_discover_tests and add_test run target programs through
# qemu-user (binfmt_misc need not be set up); -L makes qemu load the
# target's dynamic loader and libraries from the cross root.
set(CMAKE_CROSSCOMPILING_EMULATOR ${EIGENTRACK_CROSS_QEMU};-L;/usr/${EIGENTRACK_CROSS_TRIPLET})

set(CMAKE_C_FLAGS_INIT "${EIGENTRACK_CROSS_TUNING}")
set(CMAKE_CXX_FLAGS_INIT "${EIGENTRACK_CROSS_TUNING}")
