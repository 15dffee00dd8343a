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
//   temporal      a Kalman filter over the basis' linear dynamics: each frame
//                 predicts from the past and corrects with what is observed
//                 now, so a hidden part follows both its last seen value and
//                 the parts still in view; causal
// `adaptive` (any method but paper/least-squares) also learns the tracked
// person's own mean and covariance, in fixed memory, from the frames where
// every parameter was observed.
//
// Each call returns a confidence: the mean posterior variance of the hidden
// parameters under the method's model. Nothing allocates; the cost is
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
    void restartTemporal() { haveState_ = false; }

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

    const EigenBasis *basis_ = nullptr;
    CompletionOptions options_;
    int size_ = 0;
    int kept_ = 0;

    // The model in use: the basis', or the person's when adaptive.
    PostureVector mean_;
    PostureMatrix covariance_;
    int framesSinceRefresh_ = 0;  // adapted frames not yet in the model
    MomentAccumulator personal_;

    // The dynamics in use (the basis' A with options.meanReversion).
    PostureMatrix dynamics_;

    // Temporal state: the filtered posture and its covariance.
    bool haveState_ = false;
    PostureVector state_;
    PostureMatrix stateCovariance_;

    // Scratch, sized once; members so that the stack stays small.
    PostureMatrix scratchA_;
    PostureMatrix scratchB_;
    PostureMatrix scratchC_;
    PostureVector scratchV_;
    PostureVector scratchW_;
    int indexObserved_[kMaxPostureParams] = {};
    int indexHidden_[kMaxPostureParams] = {};
};

}  // namespace eigentrack
