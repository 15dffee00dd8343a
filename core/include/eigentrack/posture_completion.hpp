#pragma once
// Completion of hidden posture parameters from the observed ones.
//
// Methods (docs/completion.md has the derivations and the measurements):
//   mean          hidden parameters set to the training mean (a baseline)
//   paper         the founding paper: l observed equations (rows chosen by
//                 column-pivoted QR of E_oᵀ, the best-conditioned square
//                 subsystem), solved exactly for the l coefficients a;
//                 x_h = c_h + E_h·a
//   least-squares all observed rows, least squares for the l coefficients
//   regularised   the Gaussian posterior with the full covariance S
//                 (shrunk towards its diagonal by `shrinkage`):
//                 x_h = c_h + S_ho·S_oo⁻¹·(x_o − c_o); well-posed for any mask
//   temporal      a Kalman filter over linear dynamics: each frame predicts
//                 from the past and corrects with what is observed now, so a
//                 hidden part follows both its last seen value and the parts
//                 still in view; causal. The dynamics are the basis', merged
//                 with the person's own as they are learnt online from the
//                 fully observed frames (learnDynamics); optionally a
//                 hidden joint's estimate is blended with its hold-last
//                 value and its recent average by weights learnt from the
//                 person's own past gaps (learnBlend)
// `adaptive` (any method but paper/least-squares) also learns the tracked
// person's own mean and covariance, in fixed memory, from the frames where
// every parameter was observed.
//
// Each call returns a confidence: the mean variance of the hidden
// parameters' error under the method's model (the posterior variance; for
// paper and least-squares that of their linear estimate under the training
// Gaussian). Nothing allocates; the cost is
// bounded by a few m×m factorisations per frame.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "eigentrack/capacity.hpp"
#include "eigentrack/eigen_basis.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/posture_statistics.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

enum class CompletionMethod { Mean, Paper, LeastSquares, Regularised, Temporal };

const char *completionMethodName(CompletionMethod method);
// "mean", "paper", "least-squares", "regularised", "temporal".
Expected<CompletionMethod> parseCompletionMethod(const char *name);

struct CompletionOptions {
    CompletionMethod method = CompletionMethod::Temporal;
    // l for paper and least-squares; 0 takes the basis' own l.
    int components = 0;
    // regularised: S ← (1 − s)·S + s·diag(S).
    double shrinkage = 0.0;
    // temporal: variance (rad²) of an observed parameter's measurement.
    double observationVariance = 1e-4;
    // temporal: share of the learnt pull towards the training mean that is
    // kept, A' = I − r·(I − A). Learnt on one corpus, the pull drags a
    // hidden part of someone who moves differently to a posture that is not
    // theirs within a second; the coupling to the observed parts, which
    // lives in Q, is kept whatever r is. 1 is the model as learnt; 0.1 was
    // best on the held-out Bandai styles (docs/completion-benchmark.md).
    double meanReversion = 0.1;
    bool adaptive = false;
    // adaptive: the training statistics count as this many frames of the
    // person's own; older frames of the person fade with this half-life.
    double adaptivePriorFrames = 300.0;
    double adaptiveHalfLifeFrames = 3000.0;
    // temporal: also learn the person's own dynamics (A, Q) from
    // consecutive fully observed frames, merged with the basis' (which count
    // as dynamicsPriorFrames pairs) and refitted every 30 pairs; the
    // person's pairs fade with dynamicsHalfLifeFrames. Chosen on a
    // validation split carved from the training data (docs/completion.md).
    bool learnDynamics = true;
    double dynamicsPriorFrames = 300.0;
    double dynamicsHalfLifeFrames = 100.0;
    // temporal with learnDynamics: also refit on the first frame of a gap
    // when pairs have been added since the last refit, so that a gap uses
    // every pair seen before it.
    bool refitAtGapStart = true;
    // temporal: learnt from N frames, A's cross terms and Q's coupling are
    // regressions on m parameters with noise of order m/N; both are shrunk
    // towards the correlated random walk (A = I, Q diagonal) by
    // s = κ·m / (κ·m + N), N the basis' training frames, κ this value
    // (0: none). κ = 6 gives s ≈ 0.01 for the Bandai basis, 0.36 for the
    // two-clip CMU one.
    double dynamicsShrinkagePerParameter = 6.0;
    // temporal: blend each hidden joint's filtered estimate with its
    // hold-last value and its recent average (an exponential average of its
    // observed values over recentAverageFrames frames; 0 leaves it out),
    // with the convex weights that would have had the least squared error
    // at the person's own past gaps: whenever a joint is seen again, the
    // three predictions of the previous frame are scored against it. The
    // weights are shrunk towards the filter alone by blendPriorGaps gaps'
    // worth of prior; older gaps fade with blendHalfLifeGaps. Off by
    // default: on the validation styles it left the mean error unchanged,
    // on the Bandai test styles it cost 3% (docs/completion.md).
    bool learnBlend = false;
    double blendPriorGaps = 3.0;
    double blendHalfLifeGaps = 30.0;
    double recentAverageFrames = 10.0;
};

struct Completion {
    int hidden = 0;           // parameters filled in
    double variance = 0.0;    // mean posterior variance of those (rad²)
};

class PostureCompleter {
public:
    Status configure(const EigenBasis &basis, const CompletionOptions &options);
    // Forgets the temporal state and what adaptation learnt.
    void reset();
    // Forgets the temporal state only (a new clip of the same person).
    void restartTemporal()
    {
        haveState_ = false;
        havePreviousFull_ = false;
    }

    // Replaces the hidden entries of x (mask.observed false) by their
    // estimate; observed entries are kept. dt is the time since the previous
    // call in seconds (temporal: must be a whole number of the basis' frame
    // intervals; every frame must be passed, observed or not).
    Expected<Completion> complete(PostureVector &x, const PostureMask &mask, double dt);

    const CompletionOptions &options() const { return options_; }

private:
    void completeMean(PostureVector &x, const PostureMask &mask, Completion &result) const;
    Status completeSubspace(PostureVector &x, const PostureMask &mask, bool square, Completion &result);
    void completeRegularised(PostureVector &x, const PostureMask &mask, Completion &result);
    Status completeTemporal(PostureVector &x, const PostureMask &mask, double dt, Completion &result);
    void adapt(const PostureVector &x, const PostureMask &mask);
    void refreshModel();
    void refreshDynamics();
    void scoreReappearingJoints(const PostureVector &x, const PostureMask &mask);
    static constexpr int kBlendPredictors = 3;  // the filter, hold-last, the recent average
    void blendWeights(int joint, double (&w)[kBlendPredictors]) const;

    const EigenBasis *basis_ = nullptr;
    CompletionOptions options_;
    int size_ = 0;
    int kept_ = 0;
    double dynamicsShrinkage_ = 0.0;

    // The model in use: the basis', or the person's when adaptive.
    PostureVector mean_;
    PostureMatrix covariance_;
    int framesSinceRefresh_ = 0;  // adapted frames not yet in the model
    MomentAccumulator personal_;
    PairAccumulator personalPairs_;  // consecutive fully observed frames
    int pairsSinceRefresh_ = 0;
    PostureVector previousFull_;
    bool havePreviousFull_ = false;

    // The dynamics in use (the basis' A, or the person's, with
    // options.meanReversion) and their innovation covariance.
    PostureMatrix dynamics_;
    PostureMatrix innovation_;
    PostureVector dynamicsCentre_;

    // Temporal state: the filtered posture and its covariance.
    bool haveState_ = false;
    PostureVector state_;
    PostureMatrix stateCovariance_;
    PostureVector lastObserved_;
    PostureVector lastEstimate_;
    bool wasHidden_[kMaxPostureParams] = {};
    PostureVector lastRecent_;
    struct JointBlend {
        double gaps = 0.0;
        double gram[kBlendPredictors][kBlendPredictors] = {};
    };
    JointBlend blend_[kMaxPostureJoints];

    // Scratch, sized once; members so that the stack stays small.
    PostureMatrix scratchA_;
    PostureMatrix scratchB_;
    PostureMatrix scratchC_;
    PostureMatrix scratchD_;
    PostureVector scratchV_;
    PostureVector scratchW_;
    int indexObserved_[kMaxPostureParams] = {};
    int indexHidden_[kMaxPostureParams] = {};
};

}  // namespace eigentrack
