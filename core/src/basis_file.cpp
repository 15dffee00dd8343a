#include "eigentrack/basis_file.hpp"

#include <cctype>
#include <cinttypes>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>

namespace eigentrack {

namespace {

constexpr char kMagic[8] = {'E', 'T', 'B', 'A', 'S', 'I', 'S', '\0'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;

std::uint32_t crcTableEntry(std::uint32_t n)
{
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    return c;
}

struct CrcTable {
    std::uint32_t entry[256];
    CrcTable()
    {
        for (std::uint32_t n = 0; n < 256; ++n) entry[n] = crcTableEntry(n);
    }
};

// Bytes from a file descriptor (through a fixed buffer: stdio would
// allocate one) or from memory, with the running checksum and the offset
// every error names.
class ByteSource {
public:
    ByteSource(int fd, const char *name) : fd_(fd), name_(name) {}
    ByteSource(const std::uint8_t *data, std::size_t size, const char *name) : data_(data), size_(size), name_(name) {}

    Status read(void *out, std::size_t n, const char *what)
    {
        if (fd_ >= 0) {
            auto *dst = static_cast<std::uint8_t *>(out);
            for (std::size_t done = 0; done < n;) {
                if (bufferPos_ == bufferLength_ && !refill()) return truncated(what);
                const std::size_t take = std::min(n - done, bufferLength_ - bufferPos_);
                std::memcpy(dst + done, buffer_ + bufferPos_, take);
                bufferPos_ += take;
                done += take;
            }
        } else {
            if (size_ - offset_ < n) return truncated(what);
            std::memcpy(out, data_ + offset_, n);
        }
        crc_ = crc32Update(crc_, out, n);
        offset_ += n;
        return Status::ok();
    }
    Status u8(std::uint8_t &v, const char *what) { return read(&v, 1, what); }
    Status u32(std::uint32_t &v, const char *what)
    {
        std::uint8_t b[4] = {};
        ET_TRY(read(b, 4, what));
        v = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
        return Status::ok();
    }
    Status u64(std::uint64_t &v, const char *what)
    {
        std::uint32_t lo = 0, hi = 0;
        ET_TRY(u32(lo, what));
        ET_TRY(u32(hi, what));
        v = lo | (static_cast<std::uint64_t>(hi) << 32);
        return Status::ok();
    }
    Status scalar(BasisScalar type, double &v, const char *what)
    {
        const std::size_t at = offset_;
        if (type == BasisScalar::Float32) {
            std::uint32_t bits = 0;
            ET_TRY(u32(bits, what));
            float f;
            std::memcpy(&f, &bits, sizeof f);
            v = f;
        } else {
            std::uint64_t bits = 0;
            ET_TRY(u64(bits, what));
            std::memcpy(&v, &bits, sizeof v);
        }
        if (!std::isfinite(v)) return error(at, "%s is not a finite number", what);
        return Status::ok();
    }
    bool atEnd()
    {
        if (fd_ >= 0) return bufferPos_ == bufferLength_ && !refill();
        return offset_ == size_;
    }

    std::uint32_t crc() const { return crc_; }
    std::size_t offset() const { return offset_; }

    Status error(std::size_t at, const char *format, ...) __attribute__((format(printf, 3, 4)))
    {
        va_list args;
        va_start(args, format);
        Status status = errorv(EINVAL, at, format, args);
        va_end(args);
        return status;
    }
    // A count beyond a compile-time capacity, which the message names.
    Status beyondCapacity(std::size_t at, const char *format, ...) __attribute__((format(printf, 3, 4)))
    {
        va_list args;
        va_start(args, format);
        Status status = errorv(ERANGE, at, format, args);
        va_end(args);
        return status;
    }

    bool readFailed() const { return readErrno_ != 0; }
    int readErrno() const { return readErrno_; }

private:
    Status errorv(int code, std::size_t at, const char *format, va_list args)
    {
        char detail[kMaxStatusMessage];
        std::vsnprintf(detail, sizeof detail, format, args);
        return Status::error(code, "%s: byte %zu: %s", name_, at, detail);
    }
    bool refill()
    {
        for (;;) {
            const ssize_t got = ::read(fd_, buffer_, sizeof buffer_);
            if (got < 0 && errno == EINTR) continue;
            if (got < 0) readErrno_ = errno;
            bufferPos_ = 0;
            bufferLength_ = got > 0 ? static_cast<std::size_t>(got) : 0;
            return got > 0;
        }
    }
    Status truncated(const char *what)
    {
        if (readErrno_)
            return Status::error(readErrno_, "%s: byte %zu: read failed inside %s: %s", name_, offset_, what,
                                 std::strerror(readErrno_));
        return Status::error(EINVAL, "%s: byte %zu: file ends inside %s", name_, offset_, what);
    }

    int fd_ = -1;
    std::uint8_t buffer_[4096];
    std::size_t bufferPos_ = 0;
    std::size_t bufferLength_ = 0;
    int readErrno_ = 0;
    const std::uint8_t *data_ = nullptr;
    std::size_t size_ = 0;
    std::size_t offset_ = 0;
    const char *name_;
    std::uint32_t crc_ = 0;
};

class ByteSink {
public:
    explicit ByteSink(std::FILE *file) : file_(file) {}
    void write(const void *data, std::size_t n)
    {
        if (ok_ && std::fwrite(data, 1, n, file_) != n) ok_ = false;
        crc_ = crc32Update(crc_, data, n);
    }
    void u8(std::uint8_t v) { write(&v, 1); }
    void u32(std::uint32_t v)
    {
        const std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                                   static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
        write(b, 4);
    }
    void u64(std::uint64_t v)
    {
        u32(static_cast<std::uint32_t>(v));
        u32(static_cast<std::uint32_t>(v >> 32));
    }
    void scalar(BasisScalar type, double v)
    {
        if (type == BasisScalar::Float32) {
            const float f = static_cast<float>(v);
            std::uint32_t bits;
            std::memcpy(&bits, &f, sizeof bits);
            u32(bits);
        } else {
            std::uint64_t bits;
            std::memcpy(&bits, &v, sizeof bits);
            u64(bits);
        }
    }
    bool ok() const { return ok_; }
    std::uint32_t crc() const { return crc_; }

private:
    std::FILE *file_;
    std::uint32_t crc_ = 0;
    bool ok_ = true;
};

}  // namespace

std::uint32_t crc32Update(std::uint32_t crc, const void *data, std::size_t size)
{
    static const CrcTable table;
    const auto *p = static_cast<const std::uint8_t *>(data);
    crc = ~crc;
    for (std::size_t i = 0; i < size; ++i) crc = table.entry[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

// Fills an EigenBasis field by field; every count is checked against its
// capacity before anything is read into it.
class BasisFileReader {
public:
    // A rejected file leaves `out` empty, never half filled.
    static Status read(ByteSource &in, const char *name, EigenBasis &out)
    {
        Status status = readFields(in, name, out);
        if (!status) out.clear();
        return status;
    }

private:
    static Status readFields(ByteSource &in, const char *name, EigenBasis &out)
    {
        out.clear();
        char magic[8];
        ET_TRY(in.read(magic, sizeof magic, "the magic"));
        if (std::memcmp(magic, kMagic, sizeof magic) != 0)
            return in.error(0, "not an eigentrack basis file (magic is not \"ETBASIS\")");
        std::uint32_t version = 0, bom = 0, scalarType = 0, m = 0, l = 0, joints = 0, signature = 0;
        ET_TRY(in.u32(version, "the version"));
        if (version != kBasisFileVersion)
            return in.error(8, "format version %" PRIu32 " (this build reads version %" PRIu32 ")", version,
                            kBasisFileVersion);
        ET_TRY(in.u32(bom, "the byte-order mark"));
        if (bom != kByteOrderMark) return in.error(12, "byte-order mark 0x%08" PRIx32 " (expected 0x01020304)", bom);
        ET_TRY(in.u32(scalarType, "the scalar type"));
        if (scalarType != 4 && scalarType != 8)
            return in.error(16, "scalar type %" PRIu32 " (4 = float32 or 8 = float64)", scalarType);
        const auto scalar = static_cast<BasisScalar>(scalarType);
        ET_TRY(in.u32(m, "m"));
        if (m > static_cast<std::uint32_t>(kMaxPostureParams))
            return in.beyondCapacity(20, "m = %" PRIu32 " (a multiple of 3, at most kMaxPostureParams = %d)", m,
                                     kMaxPostureParams);
        if (m == 0 || m % 3 != 0)
            return in.error(20, "m = %" PRIu32 " (a multiple of 3, at most kMaxPostureParams = %d)", m,
                            kMaxPostureParams);
        ET_TRY(in.u32(l, "l"));
        if (l == 0 || l > m) return in.error(24, "l = %" PRIu32 " is not in 1..m = %" PRIu32, l, m);
        ET_TRY(in.u32(joints, "the joint count"));
        if (joints * 3 != m) return in.error(28, "%" PRIu32 " joints for m = %" PRIu32, joints, m);
        ET_TRY(in.u32(signature, "the skeleton signature"));

        out.size_ = static_cast<int>(m);
        out.kept_ = static_cast<int>(l);
        for (std::uint32_t i = 0; i < joints; ++i) {
            const std::size_t at = in.offset();
            std::uint8_t length = 0, dof = 0;
            ET_TRY(in.u8(length, "a joint name"));
            if (length >= kMaxJointNameLength)
                return in.beyondCapacity(at, "joint %" PRIu32 ": name of %u bytes (at most kMaxJointNameLength - 1 = %d)",
                                         i, length, kMaxJointNameLength - 1);
            if (length == 0) return in.error(at, "joint %" PRIu32 ": empty name", i);
            ET_TRY(in.read(out.jointNames_[i], length, "a joint name"));
            for (int k = 0; k < length; ++k) {
                const unsigned char c = static_cast<unsigned char>(out.jointNames_[i][k]);
                if (c < 0x21 || c > 0x7E) return in.error(at + 1 + k, "joint %" PRIu32 ": name byte 0x%02x", i, c);
            }
            out.jointNames_[i][length] = '\0';
            const std::size_t dofAt = in.offset();
            ET_TRY(in.u8(dof, "a joint's degrees of freedom"));
            if (dof != 3) return in.error(dofAt, "joint '%s' has %u degrees of freedom (3)", out.jointNames_[i], dof);
        }
        if (out.signature() != signature)
            return in.error(32, "skeleton signature 0x%08" PRIx32 " does not match the joint names (0x%08" PRIx32 ")",
                            signature, out.signature());

        ET_TRY(in.scalar(scalar, out.contributionRatio_, "the contribution ratio"));
        ET_TRY(in.scalar(scalar, out.frameRate_, "the frame rate"));
        for (std::uint32_t i = 0; i < joints; ++i) {
            double q[4];
            for (double &c : q) ET_TRY(in.scalar(scalar, c, "a reference rotation"));
            out.references_[i] = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
        }
        out.mean_.resize(m);
        out.eigenvalues_.resize(m);
        out.eigenvectors_.resize(m, m);
        out.dynamics_.resize(m, m);
        out.innovation_.resize(m, m);
        for (std::uint32_t i = 0; i < m; ++i) ET_TRY(in.scalar(scalar, out.mean_[i], "the mean"));
        for (std::uint32_t i = 0; i < m; ++i) ET_TRY(in.scalar(scalar, out.eigenvalues_[i], "the eigenvalues"));
        ET_TRY(matrix(in, scalar, out.eigenvectors_, "the eigenvectors"));
        ET_TRY(matrix(in, scalar, out.dynamics_, "the dynamics"));
        ET_TRY(matrix(in, scalar, out.innovation_, "the innovation covariance"));
        ET_TRY(in.u64(out.provenance_.frames, "the training frame count"));
        ET_TRY(in.u32(out.provenance_.files, "the training file count"));
        std::uint32_t textLength = 0;
        const std::size_t textAt = in.offset();
        ET_TRY(in.u32(textLength, "the provenance length"));
        if (textLength >= static_cast<std::uint32_t>(kMaxBasisProvenance))
            return in.beyondCapacity(textAt, "provenance of %" PRIu32 " bytes (at most kMaxBasisProvenance - 1 = %d)",
                                     textLength, kMaxBasisProvenance - 1);
        ET_TRY(in.read(out.provenance_.text, textLength, "the provenance"));
        out.provenance_.text[textLength] = '\0';

        const std::uint32_t computed = in.crc();
        const std::size_t crcAt = in.offset();
        std::uint32_t stored = 0;
        ET_TRY(in.u32(stored, "the checksum"));
        if (stored != computed)
            return in.error(crcAt, "checksum 0x%08" PRIx32 " does not match the content (0x%08" PRIx32 ")", stored,
                            computed);
        if (!in.atEnd()) return in.error(in.offset(), "data after the checksum");
        return out.validate(name);
    }

    static Status matrix(ByteSource &in, BasisScalar scalar, PostureMatrix &out, const char *what)
    {
        for (Eigen::Index c = 0; c < out.cols(); ++c)
            for (Eigen::Index r = 0; r < out.rows(); ++r) ET_TRY(in.scalar(scalar, out(r, c), what));
        return Status::ok();
    }
};

Status readBasisFile(const char *path, EigenBasis &out)
{
    const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::error(errno, "%s: cannot open: %s", path, std::strerror(errno));
    ByteSource in(fd, path);
    Status status = BasisFileReader::read(in, path, out);
    ::close(fd);
    return status;
}

Status parseBasis(const std::uint8_t *data, std::size_t size, const char *name, EigenBasis &out)
{
    ByteSource in(data, size, name);
    return BasisFileReader::read(in, name, out);
}

Status writeBasisFile(const EigenBasis &basis, const char *path, BasisScalar scalar)
{
    std::FILE *file = std::fopen(path, "wb");
    if (!file) return Status::error(errno, "%s: cannot create: %s", path, std::strerror(errno));
    ByteSink out(file);
    const int m = basis.size();
    out.write(kMagic, sizeof kMagic);
    out.u32(kBasisFileVersion);
    out.u32(kByteOrderMark);
    out.u32(static_cast<std::uint32_t>(scalar));
    out.u32(static_cast<std::uint32_t>(m));
    out.u32(static_cast<std::uint32_t>(basis.kept()));
    out.u32(static_cast<std::uint32_t>(basis.jointCount()));
    out.u32(basis.signature());
    for (int i = 0; i < basis.jointCount(); ++i) {
        const std::size_t length = std::strlen(basis.jointName(i));
        out.u8(static_cast<std::uint8_t>(length));
        out.write(basis.jointName(i), length);
        out.u8(3);
    }
    out.scalar(scalar, basis.contributionRatioTarget());
    out.scalar(scalar, basis.frameRate());
    for (int i = 0; i < basis.jointCount(); ++i) {
        const Eigen::Quaterniond &q = basis.reference(i);
        out.scalar(scalar, q.w());
        out.scalar(scalar, q.x());
        out.scalar(scalar, q.y());
        out.scalar(scalar, q.z());
    }
    for (int i = 0; i < m; ++i) out.scalar(scalar, basis.mean()[i]);
    for (int i = 0; i < m; ++i) out.scalar(scalar, basis.eigenvalues()[i]);
    for (const PostureMatrix *matrix : {&basis.eigenvectors(), &basis.dynamics(), &basis.innovation()})
        for (int c = 0; c < m; ++c)
            for (int r = 0; r < m; ++r) out.scalar(scalar, (*matrix)(r, c));
    out.u64(basis.provenance().frames);
    out.u32(basis.provenance().files);
    const std::size_t textLength = std::strlen(basis.provenance().text);
    out.u32(static_cast<std::uint32_t>(textLength));
    out.write(basis.provenance().text, textLength);
    out.u32(out.crc());
    const bool written = out.ok();
    if (std::fclose(file) != 0 || !written) return Status::error(EIO, "%s: write failed", path);
    return Status::ok();
}

namespace {

// Four values to a line; every value but the first follows a comma.
const char *separatorBefore(int i) { return i == 0 ? "\n    " : i % 4 ? ", " : ",\n    "; }

void writeArray(std::FILE *f, const char *symbol, const char *name, const double *values, int count)
{
    std::fprintf(f, "inline constexpr double %s_%s[%d] = {", symbol, name, count);
    for (int i = 0; i < count; ++i) std::fprintf(f, "%s%.17g", separatorBefore(i), values[i]);
    std::fprintf(f, "\n};\n\n");
}

void writeMatrix(std::FILE *f, const char *symbol, const char *name, const PostureMatrix &matrix)
{
    const int m = static_cast<int>(matrix.rows());
    std::fprintf(f, "inline constexpr double %s_%s[%d] = {", symbol, name, m * m);
    for (int c = 0; c < m; ++c)
        for (int r = 0; r < m; ++r) std::fprintf(f, "%s%.17g", separatorBefore(c * m + r), matrix(r, c));
    std::fprintf(f, "\n};\n\n");
}

void writeEscaped(std::FILE *f, const char *text)
{
    std::fputc('"', f);
    for (const char *p = text; *p; ++p) {
        const unsigned char c = static_cast<unsigned char>(*p);
        if (c == '"' || c == '\\') std::fprintf(f, "\\%c", c);
        else if (c == '\n') std::fputs("\\n", f);
        else if (c < 0x20 || c > 0x7E) std::fprintf(f, "\\%03o", c);
        else std::fputc(c, f);
    }
    std::fputc('"', f);
}

}  // namespace

Status writeBasisHeader(const EigenBasis &basis, const char *path, const char *symbol)
{
    for (const char *p = symbol; *p; ++p)
        if (!(std::isalnum(static_cast<unsigned char>(*p)) || *p == '_') || (p == symbol && std::isdigit(*p)))
            return Status::error(EINVAL, "'%s' is not a C++ identifier", symbol);
    std::FILE *f = std::fopen(path, "w");
    if (!f) return Status::error(errno, "%s: cannot create: %s", path, std::strerror(errno));
    const int m = basis.size();
    const int joints = basis.jointCount();
    std::fprintf(f, "#pragma once\n// Generated by `eigentrack train --header`: a posture eigenbasis compiled in.\n"
                    "// Load with eigentrack::EigenBasis::fromTables(%s).\n// Provenance: ", symbol);
    for (const char *p = basis.provenance().text; *p; ++p) {
        std::fputc(*p, f);
        if (*p == '\n' && p[1]) std::fputs("// ", f);
    }
    std::fprintf(f, "\n\n#include \"eigentrack/eigen_basis.hpp\"\n\n");
    std::fprintf(f, "inline constexpr const char *%s_jointNames[%d] = {", symbol, joints);
    for (int i = 0; i < joints; ++i) {
        std::fputs(separatorBefore(i), f);
        writeEscaped(f, basis.jointName(i));
    }
    std::fprintf(f, "\n};\n\n");
    double references[4 * kMaxPostureJoints] = {};
    for (int i = 0; i < joints; ++i) {
        const Eigen::Quaterniond &q = basis.reference(i);
        references[4 * i] = q.w();
        references[4 * i + 1] = q.x();
        references[4 * i + 2] = q.y();
        references[4 * i + 3] = q.z();
    }
    writeArray(f, symbol, "references", references, 4 * joints);
    writeArray(f, symbol, "mean", basis.mean().data(), m);
    writeArray(f, symbol, "eigenvalues", basis.eigenvalues().data(), m);
    writeMatrix(f, symbol, "eigenvectors", basis.eigenvectors());
    writeMatrix(f, symbol, "dynamics", basis.dynamics());
    writeMatrix(f, symbol, "innovation", basis.innovation());
    std::fprintf(f, "inline constexpr eigentrack::BasisTables %s = {\n", symbol);
    std::fprintf(f, "    %d, %d, %d, %s_jointNames, %s_references, %s_mean, %s_eigenvalues, %s_eigenvectors,\n", m,
                 basis.kept(), joints, symbol, symbol, symbol, symbol, symbol);
    std::fprintf(f, "    %.17g, %s_dynamics, %s_innovation, %.17g, %" PRIu64 "u, %" PRIu32 "u,\n    ", basis.frameRate(),
                 symbol, symbol, basis.contributionRatioTarget(), basis.provenance().frames, basis.provenance().files);
    writeEscaped(f, basis.provenance().text);
    std::fprintf(f, ",\n};\n");
    if (std::fclose(f) != 0) return Status::error(EIO, "%s: write failed", path);
    return Status::ok();
}

}  // namespace eigentrack
