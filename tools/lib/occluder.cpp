#include "eigentrack/host/occluder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Geometry>

#include "eigentrack/host/body_parts.hpp"
#include "eigentrack/json.hpp"
#include "eigentrack/kinematics.hpp"
#include "eigentrack/pose.hpp"

namespace eigentrack::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check(const Status &status)
{
    if (!status.isOk()) throw std::runtime_error(status.message());
}

double parseNumber(const std::string &text, const std::string &whole, const char *what)
{
    char *end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value))
        throw std::runtime_error("occluder '" + whole + "': " + what + " '" + text + "' is not a number");
    return value;
}

Eigen::Vector3d horizontalUnit(const Eigen::Vector3d &v)
{
    const Eigen::Vector3d h(v.x(), 0, v.z());
    if (h.norm() < 1e-9) throw std::runtime_error("occluder preset: the camera looks straight up or down");
    return h.normalized();
}

void checkPreset(const OccluderPreset &preset, const std::string &where)
{
    (void)bodyMaskByName(preset.part);  // throws listing the known names
    if (!(preset.endSeconds > preset.beginSeconds) || preset.beginSeconds < 0)
        throw std::runtime_error(where + ": the window must be BEGIN-END seconds with 0 <= BEGIN < END");
    if (!(preset.periodMm > 0) || preset.transitSeconds < 0 || preset.gapMm < 0 || preset.marginMm < 0 ||
        !(preset.thicknessMm > 0))
        throw std::runtime_error(where + ": period_mm and thickness_mm must be positive, transit_s, gap_mm and "
                                         "margin_mm not negative");
}

}  // namespace

Eigen::Vector3d Occluder::centreAt(double seconds) const
{
    if (path.empty()) return Eigen::Vector3d::Zero();
    if (seconds <= path.front().seconds) return path.front().centre;
    for (std::size_t i = 1; i < path.size(); ++i)
        if (seconds < path[i].seconds) {
            const OccluderKey &a = path[i - 1], &b = path[i];
            const double s = (seconds - a.seconds) / (b.seconds - a.seconds);
            return a.centre + s * (b.centre - a.centre);
        }
    return path.back().centre;
}

PlacedOccluder placeOccluder(const Occluder &occluder, double seconds)
{
    PlacedOccluder placed;
    placed.R = Eigen::AngleAxisd(occluder.yawRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    placed.centre = occluder.centreAt(seconds);
    placed.halfSize = occluder.halfSize;
    return placed;
}

bool intersectRayBox(const Eigen::Vector3d &origin, const Eigen::Vector3d &direction, const PlacedOccluder &box,
                     double tMin, double &t, Eigen::Vector3d *normal, Eigen::Vector3d *local)
{
    const Eigen::Vector3d o = box.R.transpose() * (origin - box.centre);
    const Eigen::Vector3d d = box.R.transpose() * direction;
    double enter = -std::numeric_limits<double>::infinity(), leave = std::numeric_limits<double>::infinity();
    int enterAxis = -1;
    double enterSign = 0;
    for (int k = 0; k < 3; ++k) {
        const double h = box.halfSize[k];
        if (std::abs(d[k]) < 1e-15) {
            if (o[k] < -h || o[k] > h) return false;
            continue;
        }
        double t0 = (-h - o[k]) / d[k], t1 = (h - o[k]) / d[k];
        // Entering through the face the ray meets first: −h when moving up the axis.
        double sign = -1;
        if (t0 > t1) std::swap(t0, t1), sign = 1;
        if (t0 > enter) enter = t0, enterAxis = k, enterSign = sign;
        leave = std::min(leave, t1);
    }
    if (enter > leave || leave <= tMin) return false;
    if (enter <= tMin) return false;  // the origin is inside: the camera sees no face of it
    t = enter;
    if (normal) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[enterAxis] = enterSign;
        *normal = box.R * n;
    }
    if (local) *local = o + t * d;
    return true;
}

OccluderTexture parseOccluderTexture(const std::string &name)
{
    if (name == "stripes") return OccluderTexture::Stripes;
    if (name == "checks") return OccluderTexture::Checks;
    if (name == "noise") return OccluderTexture::Noise;
    throw std::runtime_error("occluder texture must be stripes, checks or noise, not '" + name + "'");
}

const char *occluderTextureName(OccluderTexture texture)
{
    switch (texture) {
    case OccluderTexture::Checks: return "checks";
    case OccluderTexture::Noise: return "noise";
    case OccluderTexture::Stripes: break;
    }
    return "stripes";
}

OccluderPreset parseOccluderPreset(const std::string &text)
{
    OccluderPreset preset;
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos)
        throw std::runtime_error("occluder '" + text + "' must be PART:BEGIN-END[:TEXTURE], e.g. left-leg:2-4");
    preset.part = text.substr(0, colon);
    std::string rest = text.substr(colon + 1);
    const std::size_t second = rest.find(':');
    if (second != std::string::npos) {
        preset.texture = parseOccluderTexture(rest.substr(second + 1));
        rest = rest.substr(0, second);
    }
    // The first '-' after a digit separates the times (BEGIN is never negative).
    const std::size_t dash = rest.find('-', 1);
    if (dash == std::string::npos)
        throw std::runtime_error("occluder '" + text + "': the window must be BEGIN-END seconds, e.g. 2-4");
    preset.beginSeconds = parseNumber(rest.substr(0, dash), text, "BEGIN");
    preset.endSeconds = parseNumber(rest.substr(dash + 1), text, "END");
    checkPreset(preset, "occluder '" + text + "'");
    return preset;
}

Occluder presetOccluder(const OccluderPreset &preset, const BodyShape &shape, const Motion &motion, double fps,
                        const Camera &camera, double floorHeight)
{
    const Skeleton &skeleton = motion.skeleton;
    const std::vector<int> joints = bodyMaskJoints(skeleton, bodyMaskByName(preset.part));
    std::vector<int> capsules;
    for (int k = 0; k < shape.count; ++k)
        if (std::find(joints.begin(), joints.end(), shape.capsules[k].joint) != joints.end()) capsules.push_back(k);
    if (capsules.empty()) throw std::runtime_error("occluder " + preset.part + ": the shape has no capsule on it");

    const int first = std::max(0, static_cast<int>(std::ceil(preset.beginSeconds * fps - 1e-9)));
    const int last = std::min(motion.frameCount() - 1, static_cast<int>(std::floor(preset.endSeconds * fps + 1e-9)));
    if (first > last)
        throw std::runtime_error("occluder " + preset.part + ": the window " + std::to_string(preset.beginSeconds) +
                                 "-" + std::to_string(preset.endSeconds) + " s holds no rendered frame");

    // The panel's frame: across = the camera's horizontal right, up = world
    // Y, forward = the camera's horizontal view direction. Points are
    // carried along their camera rays onto the plane at horizontal distance
    // `plane` ahead of the camera, where the panel's back face will be.
    const Eigen::Vector3d centre = camera.centre();
    const Eigen::Vector3d forward = horizontalUnit(camera.R.row(2).transpose());
    const Eigen::Vector3d across = forward.cross(Eigen::Vector3d::UnitY()).normalized();
    const double unitsPerMm = 1.0 / shape.mmPerUnit;

    struct Sample {
        Eigen::Vector3d p;
        double radius;
    };
    std::vector<std::vector<Sample>> frames;
    double nearest = std::numeric_limits<double>::infinity();
    Pose pose = Pose::rest(skeleton);
    WorldPose world;
    constexpr int kAxisPoints = 5;
    for (int f = first; f <= last; ++f) {
        poseFromChannels(skeleton, motion.frames[f].data(), pose);
        forwardKinematics(skeleton, pose, world);
        std::vector<Sample> samples;
        for (int k : capsules) {
            const Capsule &c = shape.capsules[k];
            const Eigen::Vector3d a = world.joint[c.joint].apply(c.a), b = world.joint[c.joint].apply(c.b);
            for (int i = 0; i < kAxisPoints; ++i) {
                const Eigen::Vector3d p = a + (i / (kAxisPoints - 1.0)) * (b - a);
                samples.push_back({p, c.radius});
                nearest = std::min(nearest, (p - centre).dot(forward) - c.radius);
            }
        }
        frames.push_back(std::move(samples));
    }
    const double thickness = preset.thicknessMm * unitsPerMm;
    const double plane = nearest - preset.gapMm * unitsPerMm;
    if (!(plane > thickness + 100 * unitsPerMm))
        throw std::runtime_error("occluder " + preset.part + ": the part comes too near the camera for a panel "
                                 "in front of it (choose a larger --distance-m)");

    // The part's extent on the plane per frame: a sample's ray scaled onto
    // the plane, widened by its radius scaled the same way (plus the slack
    // of a sphere seen off-axis, bounded by its distance ratio).
    const int n = last - first + 1;
    std::vector<double> lo(n), hi(n), times(n);
    double bottom = std::numeric_limits<double>::infinity(), top = -bottom, lowest = bottom;
    for (int i = 0; i < n; ++i) {
        lo[i] = std::numeric_limits<double>::infinity();
        hi[i] = -lo[i];
        times[i] = (first + i) / fps;
        for (const Sample &s : frames[i]) {
            const Eigen::Vector3d rel = s.p - centre;
            const double depth = rel.dot(forward);
            const double scale = plane / depth;
            const double slant = (rel.norm() / depth);
            const double r = s.radius * scale * slant;
            const double x = scale * rel.dot(across), y = centre.y() + scale * rel.y();
            lo[i] = std::min(lo[i], x - r), hi[i] = std::max(hi[i], x + r);
            bottom = std::min(bottom, y - r), top = std::max(top, y + r);
            lowest = std::min(lowest, s.p.y() - s.radius);
        }
    }
    // Linear motion across: least squares to the centre of the part's extent.
    double meanT = 0, meanX = 0;
    for (int i = 0; i < n; ++i) meanT += times[i] / n, meanX += 0.5 * (lo[i] + hi[i]) / n;
    double stt = 0, stx = 0;
    for (int i = 0; i < n; ++i) {
        stt += (times[i] - meanT) * (times[i] - meanT);
        stx += (times[i] - meanT) * (0.5 * (lo[i] + hi[i]) - meanX);
    }
    const double slope = stt > 0 ? stx / stt : 0.0;
    auto line = [&](double t) { return meanX + slope * (t - meanT); };
    double halfWidth = 0;
    for (int i = 0; i < n; ++i)
        halfWidth = std::max({halfWidth, hi[i] - line(times[i]), line(times[i]) - lo[i]});
    const double margin = preset.marginMm * unitsPerMm;
    halfWidth += margin;
    top += margin;
    bottom = lowest - floorHeight < 300 * unitsPerMm ? floorHeight : bottom - margin;

    Occluder occluder;
    occluder.name = preset.part;
    occluder.texture = preset.texture;
    occluder.periodMm = preset.periodMm;
    occluder.brightness = preset.brightness;
    occluder.contrast = preset.contrast;
    occluder.yawRad = std::atan2(forward.x(), forward.z());
    occluder.halfSize = Eigen::Vector3d(halfWidth, 0.5 * (top - bottom), 0.5 * thickness);
    // Centre on the plane, in front of it by half the thickness.
    const Eigen::Vector3d base = centre + (plane - 0.5 * thickness) * forward;
    const double height = 0.5 * (top + bottom);
    auto at = [&](double x) {
        Eigen::Vector3d c = base + x * across;
        c.y() = height;
        return c;
    };
    const double begin = first / fps, end = last / fps;
    // Outside the image: the plane's visible half-width, from the wider side
    // of the principal point, plus the panel's own half-width.
    const double visible = plane * std::max(camera.cx + 0.5, camera.width - 0.5 - camera.cx) / camera.fx;
    const double outside = visible + halfWidth + margin;
    const double side = preset.fromRight ? 1.0 : -1.0;
    if (preset.transitSeconds > 0) occluder.path.push_back({begin - preset.transitSeconds, at(side * outside)});
    occluder.path.push_back({begin, at(line(begin))});
    occluder.path.push_back({end, at(line(end))});
    if (preset.transitSeconds > 0) occluder.path.push_back({end + preset.transitSeconds, at(-side * outside)});
    return occluder;
}

OccluderSpec loadOccluderSpec(const std::string &path)
{
    auto document = std::make_unique<JsonDocument>();
    check(document->loadFile(path.c_str()));
    const JsonValue root = document->root();
    JsonValue list;
    check(root.require("occluders", list));
    if (!list.isArray()) check(list.fail(EINVAL, "must be an array"));
    OccluderSpec spec;
    char text[64];
    for (int i = 0; i < list.size(); ++i) {
        const JsonValue item = list[i];
        if (!item.isObject()) check(item.fail(EINVAL, "must be an object"));
        OccluderTexture texture = OccluderTexture::Stripes;
        if (item.member("texture").exists()) {
            check(item.member("texture").getString(text, sizeof text));
            try {
                texture = parseOccluderTexture(text);
            } catch (const std::exception &e) {
                check(item.member("texture").fail(EINVAL, "must be stripes, checks or noise"));
            }
        }
        double periodMm = 120, brightness = 128, contrast = 100;
        if (item.member("period_mm").exists()) check(item.member("period_mm").getNumber(periodMm, 1e-3, 1e9));
        if (item.member("brightness").exists()) check(item.member("brightness").getNumber(brightness, 0, 255));
        if (item.member("contrast").exists()) check(item.member("contrast").getNumber(contrast, 0, 255));

        if (item.member("preset").exists()) {
            OccluderPreset preset;
            check(item.member("preset").getString(text, sizeof text));
            preset.part = text;
            try {
                (void)bodyMaskByName(preset.part);
            } catch (const std::exception &e) {
                check(item.member("preset").fail(EINVAL, "%s", e.what()));
            }
            JsonValue value;
            check(item.require("begin", value));
            check(value.getNumber(preset.beginSeconds, 0, 1e9));
            check(item.require("end", value));
            check(value.getNumber(preset.endSeconds, 0, 1e9));
            if (!(preset.endSeconds > preset.beginSeconds)) check(value.fail(EINVAL, "must be after 'begin'"));
            preset.texture = texture;
            preset.periodMm = periodMm;
            preset.brightness = brightness;
            preset.contrast = contrast;
            if (item.member("enter").exists()) {
                const JsonValue enter = item.member("enter");
                if (enter.equals("left")) preset.fromRight = false;
                else if (enter.equals("right")) preset.fromRight = true;
                else check(enter.fail(EINVAL, "must be \"left\" or \"right\""));
            }
            if (item.member("transit_s").exists()) check(item.member("transit_s").getNumber(preset.transitSeconds, 0, 1e9));
            if (item.member("gap_mm").exists()) check(item.member("gap_mm").getNumber(preset.gapMm, 0, 1e9));
            if (item.member("margin_mm").exists()) check(item.member("margin_mm").getNumber(preset.marginMm, 0, 1e9));
            if (item.member("thickness_mm").exists())
                check(item.member("thickness_mm").getNumber(preset.thicknessMm, 1e-3, 1e9));
            spec.presets.push_back(preset);
            continue;
        }

        Occluder occluder;
        occluder.texture = texture;
        occluder.periodMm = periodMm;
        occluder.brightness = brightness;
        occluder.contrast = contrast;
        occluder.name = "occluder " + std::to_string(i);
        if (item.member("name").exists()) {
            check(item.member("name").getString(text, sizeof text));
            occluder.name = text;
        }
        JsonValue value;
        double size[3];
        check(item.require("size", value));
        check(value.getNumbers(size, 3));
        for (int k = 0; k < 3; ++k) {
            if (!(size[k] > 0)) check(value[k].fail(EINVAL, "must be positive"));
            occluder.halfSize[k] = 0.5 * size[k];
        }
        double yawDeg = 0;
        if (item.member("yaw_deg").exists()) check(item.member("yaw_deg").getNumber(yawDeg, -360, 360));
        occluder.yawRad = yawDeg * kPi / 180.0;
        JsonValue keys;
        check(item.require("path", keys));
        if (!keys.isArray() || keys.size() < 1) check(keys.fail(EINVAL, "must be an array of at least one key"));
        for (int k = 0; k < keys.size(); ++k) {
            const JsonValue key = keys[k];
            OccluderKey point;
            check(key.require("t", value));
            check(value.getNumber(point.seconds, -1e9, 1e9));
            if (k > 0 && !(point.seconds > occluder.path.back().seconds))
                check(value.fail(EINVAL, "must be later than the key before"));
            check(key.require("centre", value));
            double c[3];
            check(value.getNumbers(c, 3));
            point.centre = Eigen::Vector3d(c[0], c[1], c[2]);
            occluder.path.push_back(point);
        }
        spec.boxes.push_back(occluder);
    }
    return spec;
}

void saveOccluders(const std::string &path, const std::vector<Occluder> &occluders)
{
    std::vector<char> buffer(kMaxJsonBytes);
    JsonWriter writer(buffer.data(), buffer.size(), 2);
    writer.beginObject();
    writer.key("occluders");
    writer.beginArray();
    for (const Occluder &o : occluders) {
        writer.beginObject();
        writer.key("name");
        writer.string(o.name.c_str());
        writer.key("size");
        const double size[3] = {2 * o.halfSize.x(), 2 * o.halfSize.y(), 2 * o.halfSize.z()};
        writer.numbers(size, 3);
        writer.key("yaw_deg");
        writer.number(o.yawRad * 180.0 / kPi);
        writer.key("texture");
        writer.string(occluderTextureName(o.texture));
        writer.key("period_mm");
        writer.number(o.periodMm);
        writer.key("brightness");
        writer.number(o.brightness);
        writer.key("contrast");
        writer.number(o.contrast);
        writer.key("path");
        writer.beginArray();
        for (const OccluderKey &k : o.path) {
            writer.beginObject(true);
            writer.key("t");
            writer.number(k.seconds);
            writer.key("centre");
            writer.numbers(k.centre.data(), 3);
            writer.endObject();
        }
        writer.endArray();
        writer.endObject();
    }
    writer.endArray();
    writer.endObject();
    check(writer.saveAs(path.c_str()));
}

}  // namespace eigentrack::host
