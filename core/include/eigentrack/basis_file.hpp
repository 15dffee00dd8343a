#pragma once
// The .etb basis file: a versioned, checksummed binary form of EigenBasis.
// Layout (docs/basis-file.md), all integers little-endian:
//   "ETBASIS\0"  magic (8 bytes)
//   u32 version (1), u32 byte-order mark 0x01020304, u32 scalar type
//   (4 = float32, 8 = float64), u32 m, u32 l, u32 joint count (m / 3),
//   u32 skeleton signature (CRC32 of the joint names)
//   joint table: per joint u8 name length, name bytes, u8 degrees of freedom (3)
//   scalars: contribution-ratio target, frame rate, then per joint the
//   reference quaternion (w x y z), mean (m), eigenvalues (m), eigenvectors
//   (m × m column-major), dynamics A (m × m), innovation Q (m × m)
//   u64 training frames, u32 training files, u32 provenance length, text
//   u32 CRC32 (IEEE) of every byte before it
// The reader checks each field where it is read and the checksum before the
// basis is used; it reads through a fixed buffer and never allocates.

#include <cstddef>
#include <cstdint>

#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

inline constexpr std::uint32_t kBasisFileVersion = 1;

enum class BasisScalar : std::uint32_t { Float32 = 4, Float64 = 8 };

Status readBasisFile(const char *path, EigenBasis &out);
// The same from memory; `name` is used in error messages.
Status parseBasis(const std::uint8_t *data, std::size_t size, const char *name, EigenBasis &out);
Status writeBasisFile(const EigenBasis &basis, const char *path, BasisScalar scalar = BasisScalar::Float64);

// Writes a C++ header that defines the basis as constexpr arrays and a
// `inline constexpr eigentrack::BasisTables <symbol>` for EigenBasis::fromTables.
Status writeBasisHeader(const EigenBasis &basis, const char *path, const char *symbol);

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32): crc32Update(0, ...) starts.
std::uint32_t crc32Update(std::uint32_t crc, const void *data, std::size_t size);

}  // namespace eigentrack
