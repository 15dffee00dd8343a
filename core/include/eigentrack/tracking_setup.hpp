#pragma once
// The choices `eigentrack track` and eigentrackd make the same way, in one
// place: tracker settings by name, which basis to use, which completion
// method suits the video, and the posture prior.

#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/gradient_tracker.hpp"
#include "eigentrack/posture_completion.hpp"

namespace eigentrack {

// Sets one numeric TrackerConfig field by its documented name
// (docs/tracker.md, "Settings"), e.g. "texture_weight" or "iterations0".
// Fails naming an unknown setting.
Status applyTrackerSetting(TrackerConfig &config, const char *name, double value);
// The names applyTrackerSetting accepts, nullptr-terminated.
const char *const *trackerSettingNames();

// Sets one CompletionOptions field by its key in docs/completion.md
// ("r", "obs-var", "learn-dynamics", …; flags take 0 or 1). Fails naming an
// unknown key or a flag given another value.
Status applyCompletionSetting(CompletionOptions &options, const char *key, double value);

// The basis to complete with: the file at `path`, or, when path is nullptr
// or "builtin", the first built-in basis that fits the skeleton. usable is
// false (and note says why) when none does; a file that does not fit is an
// error, since it was asked for.
Status chooseBasis(const char *path, const Skeleton &skeleton, EigenBasis &out, bool &usable, const char **note);

// temporal (paper with the paper's tracker), unless the basis' rate is not a
// whole multiple of the video's, which the temporal model needs: then the
// per-frame regularised method.
CompletionMethod defaultCompletionMethod(bool paperTracker, const EigenBasis *basis, double fps);

// Their posture prior (PostureTracker::configure), off for the paper's
// method: beyond 3·√m of the basis' mean, a pull ten times the image's
// information.
// A tracked posture that is right stays within about 2.5·√m even for a
// style the basis never saw; a lost one wanders to 5–20·√m. Measured in
// docs/tracker.md, "The posture prior as a default": walks and kicks lose
// a third to a half of their error, a punch gains a fifth.
inline constexpr double kDefaultPriorWeight = 10.0;
inline constexpr double kDefaultPriorRadius = 3.0;

// In the tracking loop the temporal completion keeps the basis' dynamics
// instead of learning the person's (CompletionOptions::learnDynamics, which
// `eigentrack complete` keeps on): the tracked frames carry the tracker's
// errors, and learnt from them the filter did worse than holding the last
// value (docs/occlusion-benchmark.md, "Measured with the posture prior").
inline constexpr bool kTrackingLearnsDynamics = false;

}  // namespace eigentrack
