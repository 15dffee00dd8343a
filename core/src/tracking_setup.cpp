#include "eigentrack/tracking_setup.hpp"

#include <cmath>
#include <cstring>

#include "eigentrack/basis_file.hpp"
#include "eigentrack/builtin_basis.hpp"

namespace eigentrack {

namespace {

struct Setting {
    const char *name;
    float TrackerConfig::*real;
    int TrackerConfig::*integer;
};

constexpr Setting kSettings[] = {
    {"temporal_weight", &TrackerConfig::temporalWeight, nullptr},
    {"temporal_trust_sigmas", &TrackerConfig::temporalTrustSigmas, nullptr},
    {"texture_weight", &TrackerConfig::textureWeight, nullptr},
    {"texture_refresh_rate", &TrackerConfig::textureRefreshRate, nullptr},
    {"silhouette_weight", &TrackerConfig::silhouetteWeight, nullptr},
    {"silhouette_equivalent_gradient", &TrackerConfig::silhouetteEquivalentGradient, nullptr},
    {"edge_search_px", &TrackerConfig::edgeSearchPx, nullptr},
    {"attraction_weight", &TrackerConfig::attractionWeight, nullptr},
    {"attraction_range_px", &TrackerConfig::attractionRangePx, nullptr},
    {"attraction_tip_weight", &TrackerConfig::attractionTipWeight, nullptr},
    {"floor_contact_weight", &TrackerConfig::floorContactWeight, nullptr},
    {"floor_contact_sigma", &TrackerConfig::floorContactSigma, nullptr},
    {"ground_depth_weight", &TrackerConfig::groundDepthWeight, nullptr},
    {"ground_depth_rate", &TrackerConfig::groundDepthRate, nullptr},
    {"ground_max_shift", &TrackerConfig::groundMaxShift, nullptr},
    {"ground_ask_low", &TrackerConfig::groundAskLow, nullptr},
    {"ground_ask_rate", &TrackerConfig::groundAskRate, nullptr},
    {"ground_search_fraction", &TrackerConfig::groundSearchFraction, nullptr},
    {"ground_contact_fraction", &TrackerConfig::groundContactFraction, nullptr},
    {"balance_weight", &TrackerConfig::balanceWeight, nullptr},
    {"balance_dead_zone", &TrackerConfig::balanceDeadZone, nullptr},
    {"balance_contact_fraction", &TrackerConfig::balanceContactFraction, nullptr},
    {"translation_damping", &TrackerConfig::translationDamping, nullptr},
    {"translation_jitter", &TrackerConfig::translationJitter, nullptr},
    {"velocity_damping", &TrackerConfig::velocityDamping, nullptr},
    {"motion_prior_weight", &TrackerConfig::motionPriorWeight, nullptr},
    {"root_rotation_prior_weight", &TrackerConfig::rootRotationPriorWeight, nullptr},
    {"joint_limit_weight", &TrackerConfig::jointLimitWeight, nullptr},
    {"robust_k", &TrackerConfig::robustK, nullptr},
    {"damping", &TrackerConfig::damping, nullptr},
    {"damping_floor", &TrackerConfig::dampingFloor, nullptr},
    {"steady_motion_release", &TrackerConfig::steadyMotionRelease, nullptr},
    {"steady_motion_rate", &TrackerConfig::steadyMotionRate, nullptr},
    {"depth_release", &TrackerConfig::depthRelease, nullptr},
    {"depth_ask_low", &TrackerConfig::depthAskLow, nullptr},
    {"depth_ask_rate", &TrackerConfig::depthAskRate, nullptr},
    {"max_rotation_step", &TrackerConfig::maxRotationStep, nullptr},
    {"min_radius_px", &TrackerConfig::minRadiusPx, nullptr},
    {"min_facing", &TrackerConfig::minFacing, nullptr},
    {"presmooth_sigma", &TrackerConfig::presmoothSigma, nullptr},
    {"band_pass", &TrackerConfig::bandPass, nullptr},
    {"exposure_deadband", &TrackerConfig::exposureDeadband, nullptr},
    {"foreground_low", &TrackerConfig::foregroundLow, nullptr},
    {"foreground_ramp", &TrackerConfig::foregroundRamp, nullptr},
    {"lost_overlap", &TrackerConfig::lostOverlap, nullptr},
    {"keyframe_overlap", &TrackerConfig::keyframeOverlap, nullptr},
    {"overlap_margin", &TrackerConfig::overlapMargin, nullptr},
    {"reacquire_overlap", &TrackerConfig::reacquireOverlap, nullptr},
    {"reacquire_gain", &TrackerConfig::reacquireGain, nullptr},
    {"consistent_sigmas", &TrackerConfig::consistentSigmas, nullptr},
    {"hide_above", &TrackerConfig::hideAbove, nullptr},
    {"show_below", &TrackerConfig::showBelow, nullptr},
    {"min_visible_share", &TrackerConfig::minVisibleShare, nullptr},
    {"contour_per_capsule", nullptr, &TrackerConfig::contourPerCapsule},
    {"min_features_per_capsule", nullptr, &TrackerConfig::minFeaturesPerCapsule},
    {"min_observed_points", nullptr, &TrackerConfig::minObservedPoints},
    {"hide_frames", nullptr, &TrackerConfig::hideFrames},
    {"show_frames", nullptr, &TrackerConfig::showFrames},
    {"occluder_memory_frames", nullptr, &TrackerConfig::occluderMemoryFrames},
    {"max_features", nullptr, &TrackerConfig::maxFeatures},
    {"levels", nullptr, &TrackerConfig::levels},
    {"reacquire_interval", nullptr, &TrackerConfig::reacquireInterval},
    {"reacquire_period", nullptr, &TrackerConfig::reacquirePeriod},
    {"ground_min_measurements", nullptr, &TrackerConfig::groundMinMeasurements},
};

constexpr int kSettingCount = sizeof kSettings / sizeof kSettings[0];

// The temporal completion's options by the keys of docs/completion.md
// (complete-bench --variant, track --completion-set); flags take 0 or 1.
struct CompletionSetting {
    const char *key;
    double CompletionOptions::*real;
    bool CompletionOptions::*flag;
};

constexpr CompletionSetting kCompletionSettings[] = {
    {"r", &CompletionOptions::meanReversion, nullptr},
    {"obs-var", &CompletionOptions::observationVariance, nullptr},
    {"adaptive", nullptr, &CompletionOptions::adaptive},
    {"learn-dynamics", nullptr, &CompletionOptions::learnDynamics},
    {"dynamics-prior", &CompletionOptions::dynamicsPriorFrames, nullptr},
    {"dynamics-half-life", &CompletionOptions::dynamicsHalfLifeFrames, nullptr},
    {"gap-refit", nullptr, &CompletionOptions::refitAtGapStart},
    {"kappa", &CompletionOptions::dynamicsShrinkagePerParameter, nullptr},
    {"blend", nullptr, &CompletionOptions::learnBlend},
    {"blend-prior", &CompletionOptions::blendPriorGaps, nullptr},
    {"blend-half-life", &CompletionOptions::blendHalfLifeGaps, nullptr},
    {"recent", &CompletionOptions::recentAverageFrames, nullptr},
    {"shrinkage", &CompletionOptions::shrinkage, nullptr},
};

}  // namespace

Status applyCompletionSetting(CompletionOptions &options, const char *key, double value)
{
    if (!std::isfinite(value)) return Status::error(EINVAL, "completion setting '%s': %g is not finite", key, value);
    for (const CompletionSetting &s : kCompletionSettings) {
        if (std::strcmp(s.key, key) != 0) continue;
        if (s.real) {
            options.*s.real = value;
        } else {
            if (value != 0 && value != 1)
                return Status::error(EINVAL, "completion setting '%s' is 0 or 1, not %g", key, value);
            options.*s.flag = value != 0;
        }
        return Status::ok();
    }
    return Status::error(EINVAL,
                         "unknown completion setting '%s' (r, obs-var, adaptive, learn-dynamics, dynamics-prior, "
                         "dynamics-half-life, gap-refit, kappa, blend, blend-prior, blend-half-life, recent, shrinkage)",
                         key);
}

Status applyTrackerSetting(TrackerConfig &config, const char *name, double value)
{
    if (!std::isfinite(value)) return Status::error(EINVAL, "tracker setting '%s': %g is not finite", name, value);
    if (!std::strncmp(name, "iterations", 10) && name[10] >= '0' && name[10] < '0' + kMaxPyramidLevels && !name[11]) {
        config.iterations[name[10] - '0'] = static_cast<int>(value);
        return Status::ok();
    }
    for (const Setting &s : kSettings) {
        if (std::strcmp(s.name, name) != 0) continue;
        if (s.real) config.*s.real = static_cast<float>(value);
        else config.*s.integer = static_cast<int>(value);
        return Status::ok();
    }
    return Status::error(EINVAL, "unknown tracker setting '%s'", name);
}

const char *const *trackerSettingNames()
{
    static const char *names[kSettingCount + kMaxPyramidLevels + 1] = {};
    static const char *const iterations[] = {"iterations0", "iterations1", "iterations2", "iterations3"};
    static_assert(sizeof iterations / sizeof iterations[0] >= kMaxPyramidLevels, "one name per pyramid level");
    if (!names[0]) {
        int n = 0;
        for (const Setting &s : kSettings) names[n++] = s.name;
        for (int k = 0; k < kMaxPyramidLevels; ++k) names[n++] = iterations[k];
    }
    return names;
}

Status chooseBasis(const char *path, const Skeleton &skeleton, EigenBasis &out, bool &usable, const char **note)
{
    usable = false;
    if (note) *note = nullptr;
    if (path && path[0] && std::strcmp(path, "builtin") != 0) {
        ET_TRY(readBasisFile(path, out));
        Expected<PostureLayout> layout = out.layoutFor(skeleton);
        if (!layout) return Status::error(EINVAL, "%s: %s", path, layout.status().message());
        usable = true;
        return Status::ok();
    }
    for (int i = 0; i < kBuiltinBases; ++i) {
        ET_TRY(EigenBasis::fromTables(builtinBasisTables(i), out));
        usable = out.layoutFor(skeleton).isOk();
        if (usable) return Status::ok();
    }
    if (note) *note = "no built-in basis (CMU 131, Bandai dataset 1) fits the skeleton";
    return Status::ok();
}

CompletionMethod defaultCompletionMethod(bool paperTracker, const EigenBasis *basis, double fps)
{
    if (paperTracker) return CompletionMethod::Paper;
    if (basis && fps > 0) {
        const double steps = basis->frameRate() / fps;
        if (std::fabs(steps - std::round(steps)) > 0.1 || std::round(steps) < 1) return CompletionMethod::Regularised;
    }
    return CompletionMethod::Temporal;
}

}  // namespace eigentrack
