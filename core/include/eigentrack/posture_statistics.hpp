#pragma once
// Streaming, mergeable first and second moments of posture data.
//
// Training reads a corpus once, in any number of shards, and merges them
// (Chan, Golub & LeVeque's pairwise update, exact up to rounding); the
// adaptive completion keeps the same statistics of the tracked person in
// fixed memory. Two accumulators are kept: single frames x_t for the mean
// and covariance, and consecutive pairs (x_t, x_{t-1}) for the linear
// dynamics the temporal completion uses.

#include <Eigen/Core>

#include "eigentrack/capacity.hpp"
#include "eigentrack/posture.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

// Mean and scatter Σ w·(x − μ)(x − μ)ᵀ of posture vectors.
class MomentAccumulator {
public:
    void reset(int dimension);
    int dimension() const { return static_cast<int>(mean_.size()); }
    double weight() const { return weight_; }

    // Adds a sample with the given weight (1 for ordinary samples).
    void add(const PostureVector &x, double weight = 1.0);
    // Fails when the dimensions differ.
    Status merge(const MomentAccumulator &other);
    // Multiplies the weight of everything seen so far by `factor` (0..1], so
    // that recent samples count more (exponential forgetting).
    void decay(double factor);

    const PostureVector &mean() const { return mean_; }
    const PostureMatrix &scatter() const { return scatter_; }
    // Scatter / weight (the maximum-likelihood covariance) into out.
    void covariance(PostureMatrix &out) const;

    // Sets the state directly (file round trip of a training shard).
    Status assign(double weight, const PostureVector &mean, const PostureMatrix &scatter);

private:
    double weight_ = 0.0;
    PostureVector mean_;
    PostureMatrix scatter_;
};

// Joint moments of consecutive pairs: means of x_t ("now") and x_{t-1}
// ("before") and the three blocks of their scatter.
class PairAccumulator {
public:
    void reset(int dimension);
    int dimension() const { return static_cast<int>(meanNow_.size()); }
    double weight() const { return weight_; }

    void add(const PostureVector &now, const PostureVector &before);
    Status merge(const PairAccumulator &other);
    // As MomentAccumulator::decay.
    void decay(double factor);

    const PostureVector &meanNow() const { return meanNow_; }
    const PostureVector &meanBefore() const { return meanBefore_; }
    const PostureMatrix &scatterNow() const { return scatterNow_; }        // Σ (x_t − μ_t)(x_t − μ_t)ᵀ
    const PostureMatrix &scatterCross() const { return scatterCross_; }    // Σ (x_t − μ_t)(x_{t−1} − μ_{t−1})ᵀ
    const PostureMatrix &scatterBefore() const { return scatterBefore_; }  // Σ (x_{t−1} − μ_{t−1})(…)ᵀ

    Status assign(double weight, const PostureVector &meanNow, const PostureVector &meanBefore,
                  const PostureMatrix &scatterNow, const PostureMatrix &scatterCross,
                  const PostureMatrix &scatterBefore);

private:
    double weight_ = 0.0;
    PostureVector meanNow_;
    PostureVector meanBefore_;
    PostureMatrix scatterNow_;
    PostureMatrix scatterCross_;
    PostureMatrix scatterBefore_;
};

// The training statistics of one posture layout: frames and frame pairs.
class PostureStatistics {
public:
    void reset(int postureSize, double frameRate);
    int postureSize() const { return frames_.dimension(); }
    double frameRate() const { return frameRate_; }

    // Feeds the frames of one clip in order; call endClip() between clips so
    // that no pair spans two clips.
    void addFrame(const PostureVector &x);
    void endClip() { havePrevious_ = false; }
    Status merge(const PostureStatistics &other);

    const MomentAccumulator &frames() const { return frames_; }
    const PairAccumulator &pairs() const { return pairs_; }
    MomentAccumulator &frames() { return frames_; }
    PairAccumulator &pairs() { return pairs_; }

private:
    double frameRate_ = 0.0;
    MomentAccumulator frames_;
    PairAccumulator pairs_;
    PostureVector previous_;
    bool havePrevious_ = false;
};

}  // namespace eigentrack
