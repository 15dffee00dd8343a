#include "eigentrack/host/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "eigentrack/capsule_geometry.hpp"

namespace eigentrack::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint32_t mixBits(std::uint32_t h)
{
    // A 32-bit finaliser (lowbias32): every input bit flips each output bit
    // with probability close to one half.
    h ^= h >> 16;
    h *= 0x7feb352dU;
    h ^= h >> 15;
    h *= 0x846ca68bU;
    h ^= h >> 16;
    return h;
}

std::uint32_t hashLattice(int x, int y, int z, std::uint32_t seed)
{
    std::uint32_t h = seed * 0x9E3779B9U;
    h = mixBits(h ^ static_cast<std::uint32_t>(x) * 0x8DA6B343U);
    h = mixBits(h ^ static_cast<std::uint32_t>(y) * 0xD8163841U);
    h = mixBits(h ^ static_cast<std::uint32_t>(z) * 0xCB1AB31FU);
    return h;
}

double latticeValue(int x, int y, int z, std::uint32_t seed)
{
    return (hashLattice(x, y, z, seed) >> 8) * (2.0 / 16777215.0) - 1.0;
}

double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Value noise in [-1, 1]: random values on the integer lattice, blended with
// a C2 quintic so that the texture has no creases (and no spurious gradients).
double valueNoise(const Eigen::Vector3d &p, std::uint32_t seed)
{
    const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
    const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
    const double tx = fade(p.x() - fx), ty = fade(p.y() - fy), tz = fade(p.z() - fz);
    double plane[2];
    for (int k = 0; k < 2; ++k) {
        double v00 = latticeValue(x, y, z + k, seed), v10 = latticeValue(x + 1, y, z + k, seed);
        double v01 = latticeValue(x, y + 1, z + k, seed), v11 = latticeValue(x + 1, y + 1, z + k, seed);
        double a = v00 + tx * (v10 - v00), b = v01 + tx * (v11 - v01);
        plane[k] = a + ty * (b - a);
    }
    return plane[0] + tz * (plane[1] - plane[0]);
}

double valueNoise2(double u, double v, std::uint32_t seed)
{
    const double fu = std::floor(u), fv = std::floor(v);
    const int x = static_cast<int>(fu), y = static_cast<int>(fv);
    const double tu = fade(u - fu), tv = fade(v - fv);
    const double v00 = latticeValue(x, y, 0, seed), v10 = latticeValue(x + 1, y, 0, seed);
    const double v01 = latticeValue(x, y + 1, 0, seed), v11 = latticeValue(x + 1, y + 1, 0, seed);
    const double a = v00 + tu * (v10 - v00), b = v01 + tu * (v11 - v01);
    return a + tv * (b - a);
}

// Two octaves, scaled so that the result has a standard deviation of about
// one half and stays in [-1, 1].
double texturePattern(const Eigen::Vector3d &p, std::uint32_t seed)
{
    // The finer octave's lattice is turned (about (1, 1, 1), by 40°) so that
    // the two lattices do not line up into a visible grid.
    static const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix();
    double n = valueNoise(p, seed) + 0.5 * valueNoise(2.0 * (turn * p) + Eigen::Vector3d(17.3, 5.1, 9.7), seed + 1);
    return std::clamp(1.3 * n, -1.0, 1.0);
}

double fraction(double x) { return x - std::floor(x); }

struct Shading {
    double ambient, diffuse, specular, exponent;
};

Shading shadingFor(Lighting lighting)
{
    switch (lighting) {
    case Lighting::Orientation: return {0.12, 0.88, 60.0, 12.0};
    case Lighting::Moving: return {0.25, 0.75, 0.0, 1.0};
    case Lighting::Fixed: break;
    }
    return {0.4, 0.6, 0.0, 1.0};
}

Eigen::Vector3d horizontal(const Eigen::Vector3d &v)
{
    Eigen::Vector3d h(v.x(), 0, v.z());
    return h.norm() > 1e-9 ? h.normalized() : Eigen::Vector3d(0, 0, 1);
}

}  // namespace

struct Renderer::PlacedCapsule {
    CapsuleGeometry world{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0};
    RigidTransform frame;  // the joint's frame
    int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // screen bounding box, inclusive
};

Renderer::Renderer(const Skeleton &skeleton, const BodyShape &shape, const Camera &camera,
                   const RenderOptions &options, const std::vector<Occluder> &occluders)
    : skeleton_(skeleton), shape_(shape), camera_(camera), options_(options), occluders_(occluders)
{
    if (!(options_.framesPerSecond > 0)) options_.framesPerSecond = 30;
    unitsPerMm_ = 1.0 / (shape.mmPerUnit > 0 ? shape.mmPerUnit : 10.0);
    cameraCentre_ = camera.centre();
    options_.samplesPerAxis = std::clamp(options_.samplesPerAxis, 1, 8);
    albedo_.resize(shape.count);
    textureOffset_.resize(shape.count);
    for (int i = 0; i < shape.count; ++i) {
        // Golden-ratio steps keep consecutive capsules (neighbouring limbs) apart in albedo.
        albedo_[i] = 85.0 + 80.0 * fraction(0.5 + 0.6180339887 * (i + 1) + 0.37 * options.textureSeed);
        for (int k = 0; k < 3; ++k)
            textureOffset_[i][k] = (hashLattice(i, k, 0, options.textureSeed + 7) >> 8) * (1000.0 / 16777216.0);
    }
    renderBackground();
}

double Renderer::backgroundShade(const Eigen::Vector3d &d, const Eigen::Vector3d &wallNormal) const
{
    const Eigen::Vector3d c = cameraCentre_;
    const double wallDistance = options_.wallDistanceMm * unitsPerMm_;
    double sWall = std::numeric_limits<double>::infinity(), sFloor = sWall;
    if (d.dot(wallNormal) > 1e-9) sWall = wallDistance / d.dot(wallNormal);
    if (options_.floor && d.y() < -1e-9 && c.y() > options_.floorHeight) sFloor = (options_.floorHeight - c.y()) / d.y();
    if (!std::isfinite(sWall) && !std::isfinite(sFloor)) return options_.backgroundBrightness;

    double u, v, factor;
    const double mmPerUnit = 1.0 / unitsPerMm_;
    if (sFloor < sWall) {
        const Eigen::Vector3d p = c + sFloor * d;
        u = p.x() * mmPerUnit;
        v = p.z() * mmPerUnit;
        factor = 0.8;
    } else {
        const Eigen::Vector3d p = c + sWall * d;
        const Eigen::Vector3d across = Eigen::Vector3d::UnitY().cross(wallNormal);
        u = (p - c).dot(across) * mmPerUnit;
        v = p.y() * mmPerUnit;
        factor = 1.0;
    }
    const std::uint32_t seed = options_.textureSeed + 1000;
    // The finer octave is turned by 30° (cos, sin = 0.866, 0.5) so that the
    // lattices of the two do not line up into a visible grid.
    const double uTurned = 0.866 * u - 0.5 * v, vTurned = 0.5 * u + 0.866 * v;
    double pattern = 0;
    switch (options_.background) {
    case BackgroundTexture::Noise:
        pattern = std::clamp(1.3 * (valueNoise2(u / 200.0, v / 200.0, seed) +
                                    0.5 * valueNoise2(uTurned / 80.0 + 31.7, vTurned / 80.0 + 3.3, seed + 1)),
                             -1.0, 1.0);
        break;
    case BackgroundTexture::Tiles:
        pattern = 0.8 * std::tanh(4 * std::sin(kPi * u / 500.0)) * std::tanh(4 * std::sin(kPi * v / 500.0)) +
                  0.2 * valueNoise2(uTurned / 60.0, vTurned / 60.0, seed);
        break;
    case BackgroundTexture::Flat: break;
    }
    return factor * (options_.backgroundBrightness + options_.backgroundContrast * pattern);
}

double Renderer::backgroundDistance(const Eigen::Vector3d &d, const Eigen::Vector3d &wallNormal) const
{
    const Eigen::Vector3d c = cameraCentre_;
    double s = std::numeric_limits<double>::infinity();
    if (d.dot(wallNormal) > 1e-9) s = options_.wallDistanceMm * unitsPerMm_ / d.dot(wallNormal);
    if (options_.floor && d.y() < -1e-9 && c.y() > options_.floorHeight)
        s = std::min(s, (options_.floorHeight - c.y()) / d.y());
    return s;
}

void Renderer::renderBackground()
{
    // Rendered once, with 2 × 2 samples per pixel: the background's
    // features are larger than the body's and the wall hides the floor's
    // horizon, so this is enough against aliasing.
    constexpr int n = 2;
    const int w = camera_.width, h = camera_.height;
    const Eigen::Vector3d wallNormal = horizontal(camera_.R.row(2).transpose());
    background_.assign(static_cast<std::size_t>(w) * h, 0.0f);
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
            double sum = 0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    sum += backgroundShade(camera_.rayDirection(u + (i + 0.5) / n - 0.5, v + (j + 0.5) / n - 0.5),
                                           wallNormal);
            background_[static_cast<std::size_t>(v) * w + u] = static_cast<float>(sum / (n * n));
        }
}

Eigen::Vector3d Renderer::lightDirection(int frameIndex) const
{
    const Eigen::Vector3d right = camera_.R.row(0).transpose();
    const Eigen::Vector3d down = camera_.R.row(1).transpose();
    const Eigen::Vector3d forward = camera_.R.row(2).transpose();
    switch (options_.lighting) {
    // From the camera's right, a little above and in front: surfaces
    // facing right are bright, those facing left get only the ambient.
    case Lighting::Orientation: return (1.0 * right - 0.5 * down - 0.7 * forward).normalized();
    case Lighting::Moving: {
        const Eigen::Vector3d towardCamera = horizontal(-forward);
        const Eigen::Vector3d side = Eigen::Vector3d::UnitY().cross(towardCamera);
        const double angle = 2 * kPi * frameIndex / std::max(1.0, options_.lightPeriodFrames);
        const double elevation = 40.0 * kPi / 180.0;
        return (std::cos(elevation) * (std::cos(angle) * towardCamera + std::sin(angle) * side) +
                std::sin(elevation) * Eigen::Vector3d::UnitY())
            .normalized();
    }
    case Lighting::Fixed: break;
    }
    return (-forward - 0.7 * down + 0.4 * right).normalized();
}

double Renderer::shadeBody(const PlacedCapsule &capsule, int capsuleIndex, const Eigen::Vector3d &direction,
                           double distance, const Eigen::Vector3d &normal, const Eigen::Vector3d &light) const
{
    const Eigen::Vector3d p = cameraCentre_ + distance * direction;

    // A solid texture in the joint's frame, in millimetres: it moves rigidly with the segment.
    const double featureMm = 60.0 * options_.textureScale;
    const Eigen::Vector3d local = capsule.frame.applyInverse(p) / (unitsPerMm_ * featureMm);
    const double reflectance =
        albedo_[capsuleIndex] + options_.textureContrast * texturePattern(local + textureOffset_[capsuleIndex],
                                                                           options_.textureSeed + 17 * capsuleIndex);
    const Shading s = shadingFor(options_.lighting);
    double shade = reflectance * (s.ambient + s.diffuse * std::max(0.0, normal.dot(light)));
    if (s.specular > 0) {
        const Eigen::Vector3d halfway = (light - direction).normalized();
        shade += s.specular * std::pow(std::max(0.0, normal.dot(halfway)), s.exponent);
    }
    return shade;
}

double Renderer::shadeOccluder(const Occluder &occluder, const Eigen::Vector3d &local,
                               const Eigen::Vector3d &localNormal, const Eigen::Vector3d &normal,
                               const Eigen::Vector3d &light) const
{
    // Face coordinates in millimetres: the first runs horizontally on the
    // upright faces, so stripes stand vertical and cross the image as the
    // occluder moves sideways.
    const Eigen::Vector3d mm = local / unitsPerMm_;
    const Eigen::Vector3d n = localNormal.cwiseAbs();
    double a, b;
    if (n.z() >= n.x() && n.z() >= n.y()) a = mm.x(), b = mm.y();
    else if (n.x() >= n.y()) a = mm.z(), b = mm.y();
    else a = mm.x(), b = mm.z();
    const double w = 2 * kPi / occluder.periodMm;
    double pattern = 0;
    switch (occluder.texture) {
    case OccluderTexture::Stripes: pattern = std::tanh(3 * std::sin(w * a)); break;
    case OccluderTexture::Checks: pattern = std::tanh(3 * std::sin(w * a)) * std::tanh(3 * std::sin(w * b)); break;
    case OccluderTexture::Noise: {
        const double f = 2.0 / occluder.periodMm;
        const std::uint32_t seed = options_.textureSeed + 5000 + static_cast<std::uint32_t>(&occluder - occluders_.data());
        pattern = std::clamp(1.6 * (valueNoise2(a * f, b * f, seed) + 0.5 * valueNoise2(2 * a * f + 7.1, 2 * b * f + 3.7, seed + 1)),
                             -1.0, 1.0);
        break;
    }
    }
    const Shading s = shadingFor(options_.lighting);
    return (occluder.brightness + occluder.contrast * pattern) * (s.ambient + s.diffuse * std::max(0.0, normal.dot(light)));
}

void Renderer::render(const Pose &pose, int frameIndex, std::vector<std::uint8_t> &luma,
                      std::vector<std::int16_t> *segmentId, std::vector<float> *depth,
                      std::vector<CapsuleCoverage> *coverage) const
{
    const int w = camera_.width, h = camera_.height;
    WorldPose world;
    forwardKinematics(skeleton_, pose, world);

    // Place the capsules and bound each one's image: the capsule is the
    // convex hull of its end spheres, so the box around the spheres' boxes holds it.
    std::vector<PlacedCapsule> placed(shape_.count);
    int U0 = w, U1 = -1, V0 = h, V1 = -1;
    for (int k = 0; k < shape_.count; ++k) {
        const Capsule &capsule = shape_.capsules[k];
        PlacedCapsule &p = placed[k];
        if (capsule.joint < 0 || capsule.joint >= skeleton_.jointCount() || !(capsule.radius > 0)) continue;
        p.frame = world.joint[capsule.joint];
        p.world = {p.frame.apply(capsule.a), p.frame.apply(capsule.b), capsule.radius};
        double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
        double hi[2] = {-lo[0], -lo[1]};
        bool straddles = false;
        for (const Eigen::Vector3d *end : {&p.world.a, &p.world.b}) {
            const Eigen::Vector3d c = camera_.toCamera(*end);
            const double r = p.world.radius;
            if (c.z() - r <= 1e-6 * std::max(1.0, std::abs(c.z()))) {
                straddles = true;
                break;
            }
            for (int axis = 0; axis < 2; ++axis) {
                const double low = c[axis] - r, high = c[axis] + r;
                lo[axis] = std::min(lo[axis], low / (low >= 0 ? c.z() + r : c.z() - r));
                hi[axis] = std::max(hi[axis], high / (high >= 0 ? c.z() - r : c.z() + r));
            }
        }
        if (straddles) {
            p.u0 = 0, p.u1 = w - 1, p.v0 = 0, p.v1 = h - 1;
        } else {
            // One pixel of slack covers the sample offsets within a pixel.
            const double um = camera_.fx * lo[0] + camera_.cx - 1, uM = camera_.fx * hi[0] + camera_.cx + 1;
            const double vm = camera_.fy * lo[1] + camera_.cy - 1, vM = camera_.fy * hi[1] + camera_.cy + 1;
            if (uM < 0 || vM < 0 || um > w - 1 || vm > h - 1) continue;
            p.u0 = std::max(0, static_cast<int>(std::floor(um)));
            p.u1 = std::min(w - 1, static_cast<int>(std::ceil(uM)));
            p.v0 = std::max(0, static_cast<int>(std::floor(vm)));
            p.v1 = std::min(h - 1, static_cast<int>(std::ceil(vM)));
        }
        U0 = std::min(U0, p.u0), U1 = std::max(U1, p.u1);
        V0 = std::min(V0, p.v0), V1 = std::max(V1, p.v1);
    }

    if (coverage) {
        coverage->assign(shape_.count, CapsuleCoverage());
        constexpr int kAxisPoints = 17;
        for (int k = 0; k < shape_.count; ++k) {
            if (placed[k].world.radius <= 0) continue;
            int inside = 0;
            for (int i = 0; i < kAxisPoints; ++i) {
                const double s = i / (kAxisPoints - 1.0);
                const Eigen::Vector3d p = placed[k].world.a + s * (placed[k].world.b - placed[k].world.a);
                Eigen::Vector2d uv;
                if (camera_.project(camera_.toCamera(p), uv) && camera_.isInside(uv)) ++inside;
            }
            (*coverage)[k].inFrame = static_cast<double>(inside) / kAxisPoints;
        }
    }

    // The occluders where they are now, bounded on the screen by their corners.
    struct PlacedBox {
        PlacedOccluder box;
        int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
    };
    const double seconds = frameIndex / options_.framesPerSecond;
    std::vector<PlacedBox> boxes(occluders_.size());
    for (std::size_t k = 0; k < occluders_.size(); ++k) {
        PlacedBox &b = boxes[k];
        b.box = placeOccluder(occluders_[k], seconds);
        double um = std::numeric_limits<double>::infinity(), uM = -um, vm = um, vM = -um;
        bool straddles = false;
        for (int corner = 0; corner < 8; ++corner) {
            const Eigen::Vector3d signs(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
            const Eigen::Vector3d c = camera_.toCamera(b.box.centre + b.box.R * signs.cwiseProduct(b.box.halfSize));
            Eigen::Vector2d uv;
            if (!camera_.project(c, uv) || c.z() < 1e-6) {
                straddles = true;
                break;
            }
            um = std::min(um, uv.x()), uM = std::max(uM, uv.x()), vm = std::min(vm, uv.y()), vM = std::max(vM, uv.y());
        }
        if (straddles) {
            b.u0 = 0, b.u1 = w - 1, b.v0 = 0, b.v1 = h - 1;
        } else {
            if (uM + 1 < 0 || vM + 1 < 0 || um - 1 > w - 1 || vm - 1 > h - 1) continue;
            b.u0 = std::max(0, static_cast<int>(std::floor(um - 1)));
            b.u1 = std::min(w - 1, static_cast<int>(std::ceil(uM + 1)));
            b.v0 = std::max(0, static_cast<int>(std::floor(vm - 1)));
            b.v1 = std::min(h - 1, static_cast<int>(std::ceil(vM + 1)));
        }
        U0 = std::min(U0, b.u0), U1 = std::max(U1, b.u1);
        V0 = std::min(V0, b.v0), V1 = std::max(V1, b.v1);
    }

    std::vector<float> image = background_;
    const std::size_t pixels = static_cast<std::size_t>(w) * h;
    if (segmentId) segmentId->assign(pixels, -1);
    if (depth) depth->assign(pixels, std::numeric_limits<float>::infinity());

    const Eigen::Vector3d light = lightDirection(frameIndex);
    const Eigen::Vector3d forward = camera_.R.row(2).transpose();
    const Eigen::Vector3d wallNormal = horizontal(forward);
    const int n = options_.samplesPerAxis;
    int candidates[kMaxCapsules];
    int hits[kMaxCapsules];
    double nearest[kMaxCapsules];
    std::vector<int> boxCandidates(boxes.size());
    for (int v = V0; v <= V1; ++v)
        for (int u = U0; u <= U1; ++u) {
            int candidateCount = 0, boxCount = 0;
            for (int k = 0; k < shape_.count; ++k) {
                const PlacedCapsule &p = placed[k];
                if (u >= p.u0 && u <= p.u1 && v >= p.v0 && v <= p.v1) candidates[candidateCount++] = k;
            }
            for (std::size_t k = 0; k < boxes.size(); ++k)
                if (u >= boxes[k].u0 && u <= boxes[k].u1 && v >= boxes[k].v0 && v <= boxes[k].v1)
                    boxCandidates[boxCount++] = static_cast<int>(k);
            if (candidateCount == 0 && boxCount == 0) continue;
            const std::size_t index = static_cast<std::size_t>(v) * w + u;
            std::fill(hits, hits + candidateCount, 0);
            std::fill(nearest, nearest + candidateCount, std::numeric_limits<double>::infinity());
            double sum = 0;
            int backgroundSamples = 0, occluderSamples = 0;
            double occluderNearest = std::numeric_limits<double>::infinity();
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const Eigen::Vector3d d = camera_.rayDirection(u + (i + 0.5) / n - 0.5, v + (j + 0.5) / n - 0.5);
                    // The nearest occluder, unless the wall or the floor is nearer still.
                    double boxBest = std::numeric_limits<double>::infinity();
                    int boxHit = -1;
                    Eigen::Vector3d boxNormal, boxLocal, normal, local;
                    for (int c = 0; c < boxCount; ++c) {
                        double s;
                        if (intersectRayBox(cameraCentre_, d, boxes[boxCandidates[c]].box, 0.0, s, &normal, &local) &&
                            s < boxBest)
                            boxBest = s, boxHit = boxCandidates[c], boxNormal = normal, boxLocal = local;
                    }
                    if (boxHit >= 0 && backgroundDistance(d, wallNormal) < boxBest) {
                        boxHit = -1;
                        boxBest = std::numeric_limits<double>::infinity();
                    }
                    double best = std::numeric_limits<double>::infinity();
                    int bestCandidate = -1;
                    Eigen::Vector3d bestNormal;
                    for (int c = 0; c < candidateCount; ++c) {
                        double s;
                        if (!intersectRayCapsule(cameraCentre_, d, placed[candidates[c]].world, 0.0, s, &normal))
                            continue;
                        if (coverage) {
                            ++(*coverage)[candidates[c]].samples;
                            if (boxBest < s) ++(*coverage)[candidates[c]].occludedSamples;
                        }
                        if (s < best) best = s, bestCandidate = c, bestNormal = normal;
                    }
                    if (boxHit >= 0 && boxBest < best) {
                        const Occluder &occluder = occluders_[boxHit];
                        const Eigen::Matrix3d &R = boxes[boxHit].box.R;
                        sum += shadeOccluder(occluder, boxLocal, R.transpose() * boxNormal, boxNormal, light);
                        ++occluderSamples;
                        occluderNearest = std::min(occluderNearest, boxBest * d.dot(forward));
                        continue;
                    }
                    if (bestCandidate < 0) {
                        sum += image[index];
                        ++backgroundSamples;
                        continue;
                    }
                    const int k = candidates[bestCandidate];
                    sum += shadeBody(placed[k], k, d, best, bestNormal, light);
                    ++hits[bestCandidate];
                    if (coverage) ++(*coverage)[k].visibleSamples;
                    nearest[bestCandidate] = std::min(nearest[bestCandidate], best * d.dot(forward));
                }
            if (backgroundSamples == n * n) continue;
            image[index] = static_cast<float>(sum / (n * n));
            int label = -1, labelSamples = backgroundSamples;
            double labelDepth = std::numeric_limits<double>::infinity();
            for (int c = 0; c < candidateCount; ++c)
                if (hits[c] > labelSamples || (hits[c] == labelSamples && hits[c] > 0 && nearest[c] < labelDepth)) {
                    label = candidates[c];
                    labelSamples = hits[c];
                    labelDepth = nearest[c];
                }
            if (occluderSamples > labelSamples || (occluderSamples == labelSamples && occluderSamples > 0 &&
                                                   occluderNearest < labelDepth)) {
                label = kOccluderPixel;
                labelDepth = occluderNearest;
            }
            if (segmentId) (*segmentId)[index] = static_cast<std::int16_t>(label);
            if (depth && label != -1) (*depth)[index] = static_cast<float>(labelDepth);
        }
    finish(image, frameIndex, luma);
}

void Renderer::finish(std::vector<float> &image, int frameIndex, std::vector<std::uint8_t> &luma) const
{
    const int w = camera_.width, h = camera_.height;
    if (options_.contrast != 1.0)
        for (float &g : image) g = static_cast<float>(128.0 + options_.contrast * (g - 128.0));
    if (options_.exposureDrift != 0.0) {
        const double gain =
            1.0 + options_.exposureDrift * std::sin(2.0 * M_PI * frameIndex / options_.exposurePeriodFrames);
        for (float &g : image) g = static_cast<float>(gain * g);
    }

    if (options_.blurSigma > 0) {
        const int radius = static_cast<int>(std::ceil(3 * options_.blurSigma));
        std::vector<double> kernel(2 * radius + 1);
        double total = 0;
        for (int i = -radius; i <= radius; ++i)
            total += kernel[i + radius] = std::exp(-0.5 * i * i / (options_.blurSigma * options_.blurSigma));
        for (double &k : kernel) k /= total;
        std::vector<float> tmp(image.size());
        // Separable, with the border pixels repeated outwards.
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u) {
                double s = 0;
                for (int i = -radius; i <= radius; ++i)
                    s += kernel[i + radius] * image[static_cast<std::size_t>(v) * w + std::clamp(u + i, 0, w - 1)];
                tmp[static_cast<std::size_t>(v) * w + u] = static_cast<float>(s);
            }
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u) {
                double s = 0;
                for (int i = -radius; i <= radius; ++i)
                    s += kernel[i + radius] * tmp[static_cast<std::size_t>(std::clamp(v + i, 0, h - 1)) * w + u];
                image[static_cast<std::size_t>(v) * w + u] = static_cast<float>(s);
            }
    }

    luma.resize(image.size());
    // The generator and the Box–Muller transform are fully specified, so a
    // seed gives the same noise with every standard library.
    std::mt19937 generator(mixBits(options_.seed * 0x9E3779B9U ^ mixBits(static_cast<std::uint32_t>(frameIndex))));
    auto uniform = [&] { return (generator() + 0.5) * (1.0 / 4294967296.0); };
    for (std::size_t i = 0; i < image.size(); i += 2) {
        double n0 = 0, n1 = 0;
        if (options_.noiseSigma > 0) {
            const double radius = std::sqrt(-2.0 * std::log(uniform())), angle = 2 * kPi * uniform();
            n0 = options_.noiseSigma * radius * std::cos(angle);
            n1 = options_.noiseSigma * radius * std::sin(angle);
        }
        luma[i] = static_cast<std::uint8_t>(std::clamp(std::lround(image[i] + n0), 0L, 255L));
        if (i + 1 < image.size())
            luma[i + 1] = static_cast<std::uint8_t>(std::clamp(std::lround(image[i + 1] + n1), 0L, 255L));
    }
}

}  // namespace eigentrack::host
