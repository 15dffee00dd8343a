#include "eigentrack/host/motion.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "eigentrack/bvh.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {

double Motion::fps() const
{
    const double rate = 1.0 / frameTime;
    const double whole = std::round(rate);
    if (whole >= 1.0 && std::fabs(rate - whole) <= 1e-4 * rate) return whole;
    return rate;
}

Motion loadMotion(const std::string &path)
{
    auto reader = std::make_unique<BvhReader>();  // holds a kMaxLineLength buffer: keep it off the stack
    Status status = reader->open(path.c_str());
    if (!status) throw std::runtime_error(status.message());

    Motion motion;
    motion.skeleton = reader->skeleton();
    motion.frameTime = reader->frameTime();
    // "Frames:" is only a claim until the frames are there; do not let it size memory.
    motion.frames.reserve(static_cast<std::size_t>(std::min(reader->frameCount(), 1 << 16)));
    std::vector<double> frame(static_cast<std::size_t>(motion.skeleton.channelCount()));
    for (int f = 0; f < reader->frameCount(); ++f) {
        status = reader->readFrame(frame.data());
        if (!status) throw std::runtime_error(status.message());
        motion.frames.push_back(frame);
    }
    return motion;
}

void saveMotion(const std::string &path, const Motion &motion)
{
    const std::size_t channels = static_cast<std::size_t>(motion.skeleton.channelCount());
    for (std::size_t f = 0; f < motion.frames.size(); ++f)
        if (motion.frames[f].size() != channels)
            throw std::runtime_error(path + ": frame " + std::to_string(f) + " has " +
                                     std::to_string(motion.frames[f].size()) + " values, expected " +
                                     std::to_string(channels));
    BvhWriter writer;
    Status status = writer.open(path.c_str(), motion.skeleton, motion.frameTime);
    for (std::size_t f = 0; status && f < motion.frames.size(); ++f) status = writer.writeFrame(motion.frames[f].data());
    const Status closed = writer.close();
    if (!status) throw std::runtime_error(status.message());
    if (!closed) throw std::runtime_error(closed.message());
}

Motion resampleMotion(const Motion &motion, double fps)
{
    if (!(std::isfinite(fps) && fps > 0.0))
        throw std::invalid_argument("resampleMotion: the frame rate must be positive, got " + std::to_string(fps));
    const Skeleton &skeleton = motion.skeleton;
    Motion resampled;
    resampled.skeleton = skeleton;
    resampled.frameTime = 1.0 / fps;
    const int sourceCount = motion.frameCount();
    if (sourceCount == 0) return resampled;

    // Rates are compared as fps() gives them, so 120 → 30 steps exactly 4.
    const double step = motion.fps() / fps;
    const double tolerance = 1e-9;
    const int count = static_cast<int>(std::floor((sourceCount - 1) / step + tolerance)) + 1;

    // channelsFromPose cannot decompose a rotation about fewer than three
    // axes and takes such angles from its reference; interpolate those there.
    const int channelCount = skeleton.channelCount();
    std::vector<bool> interpolatedAngle(static_cast<std::size_t>(channelCount), false);
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        const Joint &joint = skeleton.joint(j);
        int rotations = 0;
        for (int c = 0; c < joint.channelCount; ++c) rotations += isRotation(joint.channels[c]);
        if (rotations == 3) continue;
        for (int c = 0; c < joint.channelCount; ++c)
            if (isRotation(joint.channels[c])) interpolatedAngle[static_cast<std::size_t>(joint.firstChannel + c)] = true;
    }

    auto before = std::make_unique<Pose>();
    auto after = std::make_unique<Pose>();
    auto between = std::make_unique<Pose>();
    std::vector<double> reference(static_cast<std::size_t>(channelCount));
    std::vector<double> frame(static_cast<std::size_t>(channelCount));
    resampled.frames.reserve(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
        const double position = k * step;
        int i = static_cast<int>(std::floor(position + tolerance));
        double w = std::max(0.0, position - i);
        if (i >= sourceCount - 1) {
            i = sourceCount - 1;
            w = 0.0;
        }
        if (w < tolerance) {  // on a source frame
            resampled.frames.push_back(motion.frames[static_cast<std::size_t>(i)]);
            continue;
        }
        const std::vector<double> &a = motion.frames[static_cast<std::size_t>(i)];
        const std::vector<double> &b = motion.frames[static_cast<std::size_t>(i + 1)];
        poseFromChannels(skeleton, a.data(), *before);
        poseFromChannels(skeleton, b.data(), *after);
        for (int j = 0; j < skeleton.jointCount(); ++j) {
            between->translation[j] = before->translation[j] + w * (after->translation[j] - before->translation[j]);
            between->rotation[j] = before->rotation[j].slerp(w, after->rotation[j]);
        }
        // The nearer source frame is the Euler reference: it keeps the
        // source's branch of equivalent angles, so nothing jumps by 360°.
        const std::vector<double> &nearer = w < 0.5 ? a : b;
        for (int c = 0; c < channelCount; ++c) {
            const std::size_t u = static_cast<std::size_t>(c);
            reference[u] = interpolatedAngle[u] ? a[u] + w * (b[u] - a[u]) : nearer[u];
        }
        channelsFromPose(skeleton, *between, reference.data(), frame.data());
        resampled.frames.push_back(frame);
    }
    return resampled;
}

std::vector<std::string> listBvhFiles(const std::string &fileOrFolder)
{
    namespace fs = std::filesystem;
    const fs::path root(fileOrFolder);
    if (!fs::exists(root)) throw std::runtime_error(fileOrFolder + ": no such file or folder");
    if (!fs::is_directory(root)) return {fileOrFolder};

    std::vector<std::string> files;
    for (const fs::directory_entry &entry : fs::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file()) continue;
        std::string extension = entry.path().extension().string();
        std::transform(extension.begin(), extension.end(), extension.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (extension == ".bvh") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace eigentrack::host
