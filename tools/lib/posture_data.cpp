#include "eigentrack/host/posture_data.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/host/plot.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {

namespace {

namespace fs = std::filesystem;

void check(const Status &status, const std::string &context)
{
    if (!status.isOk()) throw std::runtime_error(context.empty() ? status.message() : context + ": " + status.message());
}

std::string trim(const std::string &text)
{
    const auto begin = text.find_first_not_of(" \t\r\n");
    if (begin == std::string::npos) return "";
    return text.substr(begin, text.find_last_not_of(" \t\r\n") - begin + 1);
}

std::vector<std::string> splitNames(const std::string &list)
{
    std::vector<std::string> names;
    std::stringstream in(list);
    std::string name;
    while (std::getline(in, name, ',')) names.push_back(trim(name));
    return names;
}

std::string rateText(double rate)
{
    std::ostringstream out;
    out << rate;
    return out.str();
}

// --- training ---------------------------------------------------------------

struct TrainingLayout {
    ParameterLayout parameters;
    PostureLayout posture;
};

TrainingLayout trainingLayout(const Skeleton &skeleton, const TrainingOptions &options, const std::string &file)
{
    bool fixed[kMaxJoints];
    defaultFixedJoints(skeleton, fixed);
    if (!options.fixedJoints.empty()) check(markFixedJoints(skeleton, options.fixedJoints.c_str(), fixed), "--fixed");
    Expected<ParameterLayout> parameters = ParameterLayout::create(skeleton, fixed);
    check(parameters.status(), file);
    Expected<PostureLayout> posture = PostureLayout::create(skeleton, *parameters);
    check(posture.status(), file);
    return {*parameters, *posture};
}

std::vector<std::string> layoutNames(const Skeleton &skeleton, const PostureLayout &layout)
{
    std::vector<std::string> names;
    for (int i = 0; i < layout.jointCount(); ++i) names.push_back(skeleton.joint(layout.joint(i)).name);
    return names;
}

std::string joinNames(const std::vector<std::string> &names)
{
    std::string text;
    for (const auto &n : names) text += (text.empty() ? "" : ",") + n;
    return text;
}

// One clip at the training rate. `rate` is the rate every clip must have
// (0 before the first clip is read, when options.rate does not set it).
Motion loadClip(const std::string &file, const TrainingOptions &options, double &rate, const std::string &firstFile)
{
    Motion motion = loadMotion(file);
    if (motion.frames.empty()) throw std::runtime_error(file + ": has no frames");
    if (options.rate > 0.0) {
        if (std::fabs(motion.fps() - options.rate) > 1e-9 * options.rate) motion = resampleMotion(motion, options.rate);
        rate = options.rate;
    } else if (rate == 0.0) {
        rate = motion.fps();
    } else if (std::fabs(motion.fps() - rate) > 1e-6 * rate) {
        throw std::runtime_error(file + ": is at " + rateText(motion.fps()) + " frames/s but " + firstFile + " at " +
                                 rateText(rate) + " (give --rate to resample every clip to one rate)");
    }
    return motion;
}

void checkHierarchy(const Skeleton &first, const std::string &firstFile, const Skeleton &skeleton,
                    const std::string &file)
{
    const std::string differs = file + ": its hierarchy differs from that of " + firstFile + ": ";
    if (first.jointCount() != skeleton.jointCount())
        throw std::runtime_error(differs + std::to_string(skeleton.jointCount()) + " joints, not " +
                                 std::to_string(first.jointCount()));
    for (int j = 0; j < first.jointCount(); ++j) {
        const Joint &a = first.joint(j), &b = skeleton.joint(j);
        const std::string where = differs + "joint " + std::to_string(j) + " ";
        if (std::strcmp(a.name, b.name) != 0)
            throw std::runtime_error(where + "is '" + b.name + "', not '" + a.name + "'");
        if (a.parent != b.parent) throw std::runtime_error(where + "'" + a.name + "' has another parent");
        if (a.hasEndSite != b.hasEndSite)
            throw std::runtime_error(where + "'" + a.name + "' has an End Site in only one of them");
    }
}

// --- shard files ------------------------------------------------------------

constexpr char kShardMagic[8] = {'E', 'T', 'S', 'H', 'A', 'R', 'D', '\0'};
constexpr std::uint32_t kShardVersion = 1;
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr std::uint8_t kFlagEndSite = 1;
constexpr std::uint32_t kFlagMirrored = 1;

class ByteWriter {
public:
    void bytes(const void *data, std::size_t size)
    {
        const auto *p = static_cast<const std::uint8_t *>(data);
        out_.insert(out_.end(), p, p + size);
    }
    void u8(std::uint8_t v) { out_.push_back(v); }
    void u32(std::uint32_t v)
    {
        for (int i = 0; i < 4; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void u64(std::uint64_t v)
    {
        for (int i = 0; i < 8; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f64(double v)
    {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        u64(bits);
    }
    void text(const std::string &s)
    {
        u32(static_cast<std::uint32_t>(s.size()));
        bytes(s.data(), s.size());
    }
    std::vector<std::uint8_t> &data() { return out_; }

private:
    std::vector<std::uint8_t> out_;
};

class ByteReader {
public:
    ByteReader(const std::vector<std::uint8_t> &data, std::size_t end, std::string name)
        : data_(data), end_(end), name_(std::move(name))
    {
    }
    std::size_t offset() const { return at_; }
    [[noreturn]] void fail(const std::string &what, std::size_t at) const
    {
        throw std::runtime_error(name_ + ": byte " + std::to_string(at) + ": " + what);
    }
    void need(std::size_t size, const char *what)
    {
        if (end_ - at_ < size) fail(std::string("truncated in ") + what, at_);
    }
    std::uint8_t u8(const char *what)
    {
        need(1, what);
        return data_[at_++];
    }
    std::uint32_t u32(const char *what)
    {
        need(4, what);
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(data_[at_++]) << (8 * i);
        return v;
    }
    std::uint64_t u64(const char *what)
    {
        need(8, what);
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(data_[at_++]) << (8 * i);
        return v;
    }
    double f64(const char *what)
    {
        const std::size_t at = at_;
        const std::uint64_t bits = u64(what);
        double v;
        std::memcpy(&v, &bits, sizeof v);
        if (!std::isfinite(v)) fail(std::string("non-finite value in ") + what, at);
        return v;
    }
    std::string text(const char *what, std::size_t maxLength)
    {
        const std::size_t at = at_;
        const std::uint32_t length = u32(what);
        if (length > maxLength) fail(std::string(what) + " of " + std::to_string(length) + " bytes is too long", at);
        need(length, what);
        std::string s(reinterpret_cast<const char *>(data_.data() + at_), length);
        at_ += length;
        return s;
    }
    void bytes(void *out, std::size_t size, const char *what)
    {
        need(size, what);
        std::memcpy(out, data_.data() + at_, size);
        at_ += size;
    }

private:
    const std::vector<std::uint8_t> &data_;
    std::size_t end_;
    std::size_t at_ = 0;
    std::string name_;
};

void writeVector(ByteWriter &out, const PostureVector &v)
{
    for (int i = 0; i < v.size(); ++i) out.f64(v[i]);
}

void writeMatrix(ByteWriter &out, const PostureMatrix &a)
{
    for (int c = 0; c < a.cols(); ++c)
        for (int r = 0; r < a.rows(); ++r) out.f64(a(r, c));
}

void readVector(ByteReader &in, int size, const char *what, PostureVector &v)
{
    v.resize(size);
    for (int i = 0; i < size; ++i) v[i] = in.f64(what);
}

void readMatrix(ByteReader &in, int size, const char *what, PostureMatrix &a)
{
    a.resize(size, size);
    for (int c = 0; c < size; ++c)
        for (int r = 0; r < size; ++r) a(r, c) = in.f64(what);
}

void writeStatistics(ByteWriter &out, const PostureStatistics &statistics)
{
    const MomentAccumulator &frames = statistics.frames();
    out.f64(frames.weight());
    writeVector(out, frames.mean());
    writeMatrix(out, frames.scatter());
    const PairAccumulator &pairs = statistics.pairs();
    out.f64(pairs.weight());
    writeVector(out, pairs.meanNow());
    writeVector(out, pairs.meanBefore());
    writeMatrix(out, pairs.scatterNow());
    writeMatrix(out, pairs.scatterCross());
    writeMatrix(out, pairs.scatterBefore());
}

void readStatistics(ByteReader &in, int m, PostureStatistics &statistics)
{
    // Large: keep them off the stack.
    auto mean = std::make_unique<PostureVector[]>(2);
    auto scatter = std::make_unique<PostureMatrix[]>(3);
    std::size_t at = in.offset();
    const double frameWeight = in.f64("frame statistics");
    readVector(in, m, "frame statistics", mean[0]);
    readMatrix(in, m, "frame statistics", scatter[0]);
    Status status = statistics.frames().assign(frameWeight, mean[0], scatter[0]);
    if (!status) in.fail(std::string("frame statistics: ") + status.message(), at);
    at = in.offset();
    const double pairWeight = in.f64("pair statistics");
    readVector(in, m, "pair statistics", mean[0]);
    readVector(in, m, "pair statistics", mean[1]);
    readMatrix(in, m, "pair statistics", scatter[0]);
    readMatrix(in, m, "pair statistics", scatter[1]);
    readMatrix(in, m, "pair statistics", scatter[2]);
    status = statistics.pairs().assign(pairWeight, mean[0], mean[1], scatter[0], scatter[1], scatter[2]);
    if (!status) in.fail(std::string("pair statistics: ") + status.message(), at);
}

bool sameReferences(const std::vector<Eigen::Quaterniond> &a, const std::vector<Eigen::Quaterniond> &b)
{
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].coeffs() != b[i].coeffs()) return false;
    return true;
}

// --- completion -------------------------------------------------------------

int parseFrameIndex(const std::string &text, const std::string &spec)
{
    char *end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value < 0 || value > 1000000000)
        throw std::runtime_error("--hide expects J1,J2@A-B (joints, then frames A..B from 0), got '" + spec + "'");
    return static_cast<int>(value);
}

}  // namespace

std::vector<std::string> readSplitList(const std::string &listPath, const std::string &dataDir)
{
    std::ifstream in(listPath);
    if (!in) throw std::runtime_error("cannot read split list " + listPath);
    std::vector<std::string> files;
    std::set<std::string> seen;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::string name = trim(line.substr(0, line.find('#')));
        if (name.empty()) continue;
        const fs::path path = fs::path(name).is_absolute() ? fs::path(name) : fs::path(dataDir) / name;
        const std::string where = listPath + ":" + std::to_string(number) + ": ";
        if (!fs::is_regular_file(path)) throw std::runtime_error(where + path.string() + " does not exist");
        if (!seen.insert(name).second) throw std::runtime_error(where + name + " is listed twice");
        files.push_back(path.string());
    }
    if (files.empty()) throw std::runtime_error(listPath + ": lists no files");
    return files;
}

std::vector<std::string> expandBvhInputs(const std::vector<std::string> &inputs)
{
    std::vector<std::string> files;
    std::set<std::string> seen;
    for (const std::string &input : inputs) {
        const std::vector<std::string> found = listBvhFiles(input);
        if (found.empty()) throw std::runtime_error(input + ": holds no .bvh files");
        for (const std::string &file : found) {
            if (!seen.insert(fs::weakly_canonical(file).string()).second)
                throw std::runtime_error(file + ": is given twice");
            files.push_back(file);
        }
    }
    return files;
}

std::unique_ptr<PostureShard> accumulatePostureData(const std::vector<std::string> &files,
                                                    const TrainingOptions &options)
{
    if (files.empty()) throw std::runtime_error("no BVH files to train on");
    auto shard = std::make_unique<PostureShard>();
    const std::string &firstFile = files.front();
    double rate = 0.0;
    TrainingProgress progress;
    progress.fileCount = static_cast<int>(files.size());

    // The layout comes from the first clip; every other must match its hierarchy.
    Motion first = loadClip(firstFile, options, rate, firstFile);
    shard->skeleton = first.skeleton;
    TrainingLayout layout = trainingLayout(first.skeleton, options, firstFile);
    shard->jointNames = layoutNames(first.skeleton, layout.posture);
    const int jointCount = layout.posture.jointCount();

    auto forEachClip = [&](int pass, const std::function<void(const Motion &, const MirrorSymmetry *)> &use) {
        progress.pass = pass;
        progress.filesDone = 0;
        progress.frames = 0;
        for (std::size_t f = 0; f < files.size(); ++f) {
            Motion clip = f == 0 && pass == 1 ? std::move(first) : loadClip(files[f], options, rate, firstFile);
            checkHierarchy(shard->skeleton, firstFile, clip.skeleton, files[f]);
            MirrorSymmetry symmetry;
            if (options.mirror) {
                try {
                    symmetry = findMirrorSymmetry(clip.skeleton, options.mirrorTolerance);
                } catch (const std::runtime_error &e) {
                    throw std::runtime_error(files[f] + ": --mirror: " + e.what());
                }
            }
            use(clip, options.mirror ? &symmetry : nullptr);
            ++progress.filesDone;
            progress.frames += clip.frameCount();
            if (options.progress) options.progress(progress);
        }
    };

    if (!options.references.empty()) {
        if (options.referenceJoints != shard->jointNames)
            throw std::runtime_error("the references name the posture joints " + joinNames(options.referenceJoints) +
                                     " but " + firstFile + " has " + joinNames(shard->jointNames) +
                                     " (train both with the same --fixed joints)");
        for (int i = 0; i < jointCount; ++i) layout.posture.setReference(i, options.references[static_cast<std::size_t>(i)]);
    } else {
        std::vector<RotationMean> means(static_cast<std::size_t>(jointCount));
        Pose pose, image;
        forEachClip(1, [&](const Motion &clip, const MirrorSymmetry *symmetry) {
            for (const auto &frame : clip.frames) {
                poseFromChannels(clip.skeleton, frame.data(), pose);
                for (int i = 0; i < jointCount; ++i) means[static_cast<std::size_t>(i)].add(pose.rotation[layout.posture.joint(i)]);
                if (!symmetry) continue;
                mirrorPose(*symmetry, clip.skeleton, pose, image);
                for (int i = 0; i < jointCount; ++i) means[static_cast<std::size_t>(i)].add(image.rotation[layout.posture.joint(i)]);
            }
        });
        for (int i = 0; i < jointCount; ++i) layout.posture.setReference(i, means[static_cast<std::size_t>(i)].mean());
    }
    for (int i = 0; i < jointCount; ++i) shard->references.push_back(layout.posture.reference(i));

    shard->statistics.reset(layout.posture.size(), rate);
    Pose pose, image;
    PostureVector x;
    forEachClip(2, [&](const Motion &clip, const MirrorSymmetry *symmetry) {
        for (const auto &frame : clip.frames) {
            poseFromChannels(clip.skeleton, frame.data(), pose);
            layout.posture.postureFromPose(pose, x);
            shard->statistics.addFrame(x);
        }
        shard->statistics.endClip();
        shard->frames += static_cast<std::uint64_t>(clip.frameCount());
        if (!symmetry) return;
        for (const auto &frame : clip.frames) {
            poseFromChannels(clip.skeleton, frame.data(), pose);
            mirrorPose(*symmetry, clip.skeleton, pose, image);
            layout.posture.postureFromPose(image, x);
            shard->statistics.addFrame(x);
        }
        shard->statistics.endClip();
        shard->frames += static_cast<std::uint64_t>(clip.frameCount());
    });
    shard->files = static_cast<std::uint32_t>(files.size());
    shard->mirrored = options.mirror;
    shard->inputs = files;
    return shard;
}

void mergePostureShards(PostureShard &into, const PostureShard &other, const std::string &otherName)
{
    checkHierarchy(into.skeleton, "the first shard", other.skeleton, otherName);
    if (other.jointNames != into.jointNames)
        throw std::runtime_error(otherName + ": its posture joints " + joinNames(other.jointNames) +
                                 " differ from the first shard's " + joinNames(into.jointNames));
    if (!sameReferences(other.references, into.references))
        throw std::runtime_error(otherName + ": was taken relative to other reference rotations than the first "
                                 "shard (train every shard with the same --references)");
    if (other.statistics.frameRate() != into.statistics.frameRate())
        throw std::runtime_error(otherName + ": is at " + rateText(other.statistics.frameRate()) +
                                 " frames/s, the first shard at " + rateText(into.statistics.frameRate()));
    if (other.mirrored != into.mirrored)
        throw std::runtime_error(otherName + ": mixes mirrored and unmirrored shards");
    check(into.statistics.merge(other.statistics), otherName);
    into.frames += other.frames;
    into.files += other.files;
    into.inputs.insert(into.inputs.end(), other.inputs.begin(), other.inputs.end());
}

void writePostureShard(const std::string &path, const PostureShard &shard)
{
    ByteWriter out;
    out.bytes(kShardMagic, sizeof kShardMagic);
    out.u32(kShardVersion);
    out.u32(kByteOrderMark);
    const Skeleton &skeleton = shard.skeleton;
    out.u32(static_cast<std::uint32_t>(skeleton.jointCount()));
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        const std::size_t length = std::strlen(joint.name);
        out.u8(static_cast<std::uint8_t>(length));
        out.bytes(joint.name, length);
        out.i32(joint.parent);
        out.u8(joint.hasEndSite ? kFlagEndSite : 0);
        int rotations = 0;
        for (int c = 0; c < joint.channelCount; ++c) rotations += isRotation(joint.channels[c]);
        out.u8(static_cast<std::uint8_t>(rotations));
    }
    out.u32(static_cast<std::uint32_t>(shard.jointNames.size()));
    for (const std::string &name : shard.jointNames) out.u32(static_cast<std::uint32_t>(skeleton.find(name.c_str())));
    for (const Eigen::Quaterniond &q : shard.references) {
        out.f64(q.w());
        out.f64(q.x());
        out.f64(q.y());
        out.f64(q.z());
    }
    out.f64(shard.statistics.frameRate());
    out.u64(shard.frames);
    out.u32(shard.files);
    out.u32(shard.mirrored ? kFlagMirrored : 0);
    writeStatistics(out, shard.statistics);
    out.u32(static_cast<std::uint32_t>(shard.inputs.size()));
    for (const std::string &input : shard.inputs) out.text(input);
    out.u32(crc32Update(0, out.data().data(), out.data().size()));

    std::ofstream file(path, std::ios::binary);
    if (!file) throw std::runtime_error("cannot write " + path);
    file.write(reinterpret_cast<const char *>(out.data().data()), static_cast<std::streamsize>(out.data().size()));
    file.close();
    if (!file) throw std::runtime_error("cannot write " + path);
}

std::unique_ptr<PostureShard> readPostureShard(const std::string &path)
{
    std::ifstream file(path, std::ios::binary);
    if (!file) throw std::runtime_error("cannot read " + path);
    const std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (data.size() < sizeof kShardMagic + 4)
        throw std::runtime_error(path + ": " + std::to_string(data.size()) + " bytes is too short for a shard file");
    if (std::memcmp(data.data(), kShardMagic, sizeof kShardMagic) != 0)
        throw std::runtime_error(path + ": byte 0: not an eigentrack shard file (no ETSHARD magic)");
    const std::size_t body = data.size() - 4;
    std::uint32_t stored = 0;
    for (int i = 0; i < 4; ++i) stored |= static_cast<std::uint32_t>(data[body + static_cast<std::size_t>(i)]) << (8 * i);
    if (stored != crc32Update(0, data.data(), body))
        throw std::runtime_error(path + ": byte " + std::to_string(body) +
                                 ": CRC32 mismatch (the file is damaged or truncated)");

    ByteReader in(data, body, path);
    char magic[sizeof kShardMagic];
    in.bytes(magic, sizeof magic, "magic");
    std::size_t at = in.offset();
    const std::uint32_t version = in.u32("version");
    if (version != kShardVersion)
        in.fail("shard format version " + std::to_string(version) + ", this build reads version " +
                    std::to_string(kShardVersion),
                at);
    at = in.offset();
    if (in.u32("byte-order mark") != kByteOrderMark) in.fail("wrong byte-order mark", at);

    auto shard = std::make_unique<PostureShard>();
    at = in.offset();
    const std::uint32_t jointCount = in.u32("joint count");
    if (jointCount == 0 || jointCount > static_cast<std::uint32_t>(kMaxJoints))
        in.fail(std::to_string(jointCount) + " joints (1..kMaxJoints = " + std::to_string(kMaxJoints) + ")", at);
    for (std::uint32_t j = 0; j < jointCount; ++j) {
        Joint joint;
        at = in.offset();
        const std::uint8_t length = in.u8("joint name");
        if (length == 0 || length >= kMaxJointNameLength) in.fail("joint name of " + std::to_string(length) + " bytes", at);
        in.bytes(joint.name, length, "joint name");
        at = in.offset();
        const std::int32_t parent = static_cast<std::int32_t>(in.u32("joint parent"));
        if (j == 0 ? parent != -1 : (parent < 0 || parent >= static_cast<std::int32_t>(j)))
            in.fail("joint '" + std::string(joint.name) + "' has parent " + std::to_string(parent), at);
        joint.parent = parent;
        joint.hasEndSite = (in.u8("joint flags") & kFlagEndSite) != 0;
        at = in.offset();
        const std::uint8_t rotations = in.u8("rotation channel count");
        if (rotations > 3) in.fail(std::to_string(rotations) + " rotation channels", at);
        const Channel kRotations[3] = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
        joint.channelCount = rotations;
        for (int c = 0; c < rotations; ++c) joint.channels[c] = kRotations[c];
        check(shard->skeleton.addJoint(joint), path);
    }
    at = in.offset();
    const std::uint32_t postureJoints = in.u32("posture joint count");
    if (postureJoints == 0 || postureJoints > static_cast<std::uint32_t>(kMaxPostureJoints))
        in.fail(std::to_string(postureJoints) + " posture joints (1..kMaxPostureJoints = " +
                    std::to_string(kMaxPostureJoints) + ")",
                at);
    for (std::uint32_t i = 0; i < postureJoints; ++i) {
        at = in.offset();
        const std::uint32_t joint = in.u32("posture joint");
        if (joint >= jointCount || shard->skeleton.joint(static_cast<int>(joint)).channelCount != 3)
            in.fail("posture joint index " + std::to_string(joint) + " is no joint with three rotations", at);
        shard->jointNames.push_back(shard->skeleton.joint(static_cast<int>(joint)).name);
    }
    for (std::uint32_t i = 0; i < postureJoints; ++i) {
        at = in.offset();
        const double w = in.f64("reference"), x = in.f64("reference"), y = in.f64("reference"), z = in.f64("reference");
        const Eigen::Quaterniond q(w, x, y, z);
        if (std::fabs(q.norm() - 1.0) > 1e-9) in.fail("reference rotation is not a unit quaternion", at);
        shard->references.push_back(q);
    }
    at = in.offset();
    const double rate = in.f64("frame rate");
    if (!(rate > 0.0)) in.fail("frame rate " + rateText(rate), at);
    shard->frames = in.u64("frame count");
    shard->files = in.u32("file count");
    shard->mirrored = (in.u32("flags") & kFlagMirrored) != 0;
    const int m = 3 * static_cast<int>(postureJoints);
    shard->statistics.reset(m, rate);
    readStatistics(in, m, shard->statistics);
    const std::uint32_t inputs = in.u32("input count");
    for (std::uint32_t i = 0; i < inputs; ++i) shard->inputs.push_back(in.text("input name", 4096));
    if (in.offset() != body) in.fail(std::to_string(body - in.offset()) + " unexpected bytes before the CRC32", in.offset());
    return shard;
}

void readReferences(const std::string &path, std::vector<std::string> &joints,
                    std::vector<Eigen::Quaterniond> &references)
{
    char magic[sizeof kShardMagic] = {};
    {
        std::ifstream file(path, std::ios::binary);
        if (!file) throw std::runtime_error("cannot read " + path);
        file.read(magic, sizeof magic);
    }
    joints.clear();
    references.clear();
    if (std::memcmp(magic, kShardMagic, sizeof magic) == 0) {
        const std::unique_ptr<PostureShard> shard = readPostureShard(path);
        joints = shard->jointNames;
        references = shard->references;
        return;
    }
    auto basis = std::make_unique<EigenBasis>();
    check(readBasisFile(path.c_str(), *basis), "");
    for (int i = 0; i < basis->jointCount(); ++i) {
        joints.push_back(basis->jointName(i));
        references.push_back(basis->reference(i));
    }
}

void buildBasis(const PostureShard &shard, const BasisOptions &options, const std::string &provenanceText,
                EigenBasis &out)
{
    std::vector<const char *> names;
    for (const std::string &name : shard.jointNames) names.push_back(name.c_str());
    Expected<PostureLayout> layout =
        PostureLayout::fromNames(shard.skeleton, names.data(), static_cast<int>(names.size()));
    check(layout.status(), "");
    for (int i = 0; i < layout->jointCount(); ++i) layout->setReference(i, shard.references[static_cast<std::size_t>(i)]);
    BasisProvenance provenance;
    provenance.frames = shard.frames;
    provenance.files = shard.files;
    if (provenanceText.size() >= sizeof provenance.text)
        throw std::runtime_error("the provenance text has " + std::to_string(provenanceText.size()) +
                                 " bytes, more than kMaxBasisProvenance = " + std::to_string(kMaxBasisProvenance) +
                                 " - 1");
    std::memcpy(provenance.text, provenanceText.c_str(), provenanceText.size() + 1);
    check(EigenBasis::build(shard.statistics, shard.skeleton, *layout, options, provenance, out), "");
}

std::vector<std::string> motionlessJoints(const PostureShard &shard)
{
    std::vector<std::string> names;
    auto covariance = std::make_unique<PostureMatrix>();
    shard.statistics.frames().covariance(*covariance);
    for (std::size_t i = 0; i < shard.jointNames.size(); ++i) {
        const int p = 3 * static_cast<int>(i);
        if ((*covariance)(p, p) + (*covariance)(p + 1, p + 1) + (*covariance)(p + 2, p + 2) < 1e-14)
            names.push_back(shard.jointNames[i]);
    }
    return names;
}

void writeSpectrumTable(std::ostream &out, const EigenBasis &basis, int rows)
{
    const int m = basis.size();
    const int shown = rows > 0 && rows < m ? rows : m;
    const double total = basis.eigenvalues().sum();
    char line[128];
    out << "    k     eigenvalue    share  cumulative\n";
    for (int k = 0; k < shown; ++k) {
        const double value = basis.eigenvalues()[k];
        std::snprintf(line, sizeof line, "%5d  %13.6g  %6.2f%%    %7.3f%%%s\n", k + 1, value,
                      total > 0 ? 100.0 * value / total : 0.0, 100.0 * basis.contribution(k + 1),
                      k + 1 == basis.kept() ? "  <- l" : "");
        out << line;
    }
    if (shown < m) out << "  ... " << (m - shown) << " more (inspect --all lists them)\n";
}

void plotSpectrum(const std::string &pngPath, const EigenBasis &basis, const std::string &title)
{
    PlotSeries share{"share of the variance (%)", {}, {}, false};
    PlotSeries cumulative{"cumulative contribution ratio (%)", {}, {}, true};
    const double total = basis.eigenvalues().sum();
    for (int k = 0; k < basis.size(); ++k) {
        share.x.push_back(k + 1);
        share.y.push_back(total > 0 ? 100.0 * basis.eigenvalues()[k] / total : 0.0);
        cumulative.x.push_back(k + 1);
        cumulative.y.push_back(100.0 * basis.contribution(k + 1));
    }
    plotLines(pngPath, title, "component", "share of the variance (%)", {share, cumulative});
}

HiddenSpan parseHiddenSpan(const std::string &spec)
{
    const auto at = spec.rfind('@');
    if (at == std::string::npos || at == 0)
        throw std::runtime_error("--hide expects J1,J2@A-B (joints, then frames A..B from 0), got '" + spec + "'");
    HiddenSpan span;
    span.joints = spec.substr(0, at);
    for (const std::string &name : splitNames(span.joints))
        if (name.empty()) throw std::runtime_error("--hide '" + spec + "' has an empty joint name");
    const std::string range = spec.substr(at + 1);
    const auto dash = range.find('-');
    if (dash == std::string::npos) {
        span.first = span.last = parseFrameIndex(range, spec);
    } else {
        span.first = parseFrameIndex(range.substr(0, dash), spec);
        span.last = parseFrameIndex(range.substr(dash + 1), spec);
    }
    if (span.last < span.first) throw std::runtime_error("--hide '" + spec + "': the range ends before it starts");
    return span;
}

Motion completeMotion(const Motion &motion, const std::string &name, const EigenBasis &basis,
                      const std::vector<HiddenSpan> &spans, const CompletionOptions &options,
                      MotionCompletionSummary *summary)
{
    const Skeleton &skeleton = motion.skeleton;
    Expected<PostureLayout> layout = basis.layoutFor(skeleton);
    check(layout.status(), name);
    const int m = layout->size();

    // Which skeleton joints each span hides; the names are checked by the core's hideJoints.
    std::vector<std::vector<int>> spanJoints;
    for (const HiddenSpan &span : spans) {
        if (span.last >= motion.frameCount())
            throw std::runtime_error(name + ": --hide " + span.joints + "@" + std::to_string(span.first) + "-" +
                                     std::to_string(span.last) + " reaches past the last frame (" +
                                     std::to_string(motion.frameCount() - 1) + ")");
        PostureMask probe = PostureMask::all(m);
        check(layout->hideJoints(skeleton, span.joints.c_str(), probe), name + ": --hide " + span.joints);
        std::vector<int> joints;
        for (const std::string &joint : splitNames(span.joints)) joints.push_back(skeleton.find(joint.c_str()));
        spanJoints.push_back(joints);
    }

    const double dt = 1.0 / motion.fps();
    if (options.method == CompletionMethod::Temporal) {
        const double steps = basis.frameRate() * dt;
        if (std::fabs(steps - std::round(steps)) > 1e-6 || std::round(steps) < 1.0)
            throw std::runtime_error(name + ": is at " + rateText(motion.fps()) + " frames/s, but the basis' dynamics are at " +
                                     rateText(basis.frameRate()) + " frames/s (give --rate " +
                                     rateText(basis.frameRate()) + ", or a per-frame method)");
    }

    auto completer = std::make_unique<PostureCompleter>();
    check(completer->configure(basis, options), name);

    Motion out = motion;
    Pose pose;
    PostureVector x;
    std::vector<double> estimated(static_cast<std::size_t>(skeleton.channelCount()));
    std::vector<char> hidden(static_cast<std::size_t>(skeleton.jointCount()));
    MotionCompletionSummary result;
    double varianceSum = 0.0;
    const double garbage = std::numeric_limits<double>::quiet_NaN();
    for (int f = 0; f < motion.frameCount(); ++f) {
        PostureMask mask = PostureMask::all(m);
        std::fill(hidden.begin(), hidden.end(), 0);
        bool any = false;
        for (std::size_t s = 0; s < spans.size(); ++s) {
            if (f < spans[s].first || f > spans[s].last) continue;
            check(layout->hideJoints(skeleton, spans[s].joints.c_str(), mask), name);
            for (int j : spanJoints[s]) hidden[static_cast<std::size_t>(j)] = 1;
            any = true;
        }
        poseFromChannels(skeleton, motion.frames[static_cast<std::size_t>(f)].data(), pose);
        // What the input says about hidden joints is thrown away before anything reads it.
        for (int j = 0; j < skeleton.jointCount(); ++j)
            if (hidden[static_cast<std::size_t>(j)]) {
                pose.rotation[j] = Eigen::Quaterniond::Identity();
                pose.translation[j] = skeleton.joint(j).offset;
            }
        layout->postureFromPose(pose, x);
        for (int i = 0; i < m; ++i)
            if (!mask.observed[i]) x[i] = garbage;

        Expected<Completion> completion = completer->complete(x, mask, dt);
        check(completion.status(), name + ": frame " + std::to_string(f));
        if (!any) continue;
        if (!x.allFinite())
            throw std::runtime_error(name + ": frame " + std::to_string(f) + ": the completion left a hidden value unset");
        ++result.completedFrames;
        result.completedParameters += completion->hidden;
        varianceSum += completion->variance;

        layout->applyPosture(x, pose);
        channelsFromPose(skeleton, pose, f > 0 ? out.frames[static_cast<std::size_t>(f - 1)].data() : nullptr,
                         estimated.data());
        std::vector<double> &frame = out.frames[static_cast<std::size_t>(f)];
        for (int j = 0; j < skeleton.jointCount(); ++j) {
            if (!hidden[static_cast<std::size_t>(j)]) continue;
            const Joint &joint = skeleton.joint(j);
            for (int c = 0; c < joint.channelCount; ++c)
                frame[static_cast<std::size_t>(joint.firstChannel + c)] =
                    estimated[static_cast<std::size_t>(joint.firstChannel + c)];
        }
    }
    if (result.completedFrames > 0) result.meanVariance = varianceSum / result.completedFrames;
    if (summary) *summary = result;
    return out;
}

}  // namespace eigentrack::host
