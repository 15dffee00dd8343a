#include "eigentrack/posture_statistics.hpp"

namespace eigentrack {

namespace {

bool finite(const PostureMatrix &m) { return m.allFinite(); }

}  // namespace

void MomentAccumulator::reset(int dimension)
{
    weight_ = 0.0;
    mean_.setZero(dimension);
    scatter_.setZero(dimension, dimension);
}

void MomentAccumulator::add(const PostureVector &x, double weight)
{
    if (weight <= 0.0) return;
    // West's weighted form of Welford's update: stable for long streams.
    weight_ += weight;
    const double share = weight / weight_;
    const PostureVector before = x - mean_;
    mean_ += share * before;
    scatter_.noalias() += (weight * (1.0 - share)) * before * before.transpose();
}

Status MomentAccumulator::merge(const MomentAccumulator &other)
{
    if (other.dimension() != dimension())
        return Status::error(EINVAL, "cannot merge statistics of %d values into statistics of %d", other.dimension(),
                             dimension());
    if (other.weight_ <= 0.0) return Status::ok();
    const double total = weight_ + other.weight_;
    const PostureVector delta = other.mean_ - mean_;
    scatter_ += other.scatter_;
    scatter_.noalias() += (weight_ * other.weight_ / total) * delta * delta.transpose();
    mean_ += (other.weight_ / total) * delta;
    weight_ = total;
    return Status::ok();
}

void MomentAccumulator::decay(double factor)
{
    weight_ *= factor;
    scatter_ *= factor;
}

void MomentAccumulator::covariance(PostureMatrix &out) const
{
    if (weight_ <= 0.0) {
        out.setZero(dimension(), dimension());
        return;
    }
    out = scatter_ / weight_;
}

Status MomentAccumulator::assign(double weight, const PostureVector &mean, const PostureMatrix &scatter)
{
    if (mean.size() != scatter.rows() || scatter.rows() != scatter.cols())
        return Status::error(EINVAL, "statistics of %d values with a %dx%d scatter", static_cast<int>(mean.size()),
                             static_cast<int>(scatter.rows()), static_cast<int>(scatter.cols()));
    if (!(weight >= 0.0) || !mean.allFinite() || !finite(scatter))
        return Status::error(EINVAL, "statistics hold a negative weight or non-finite values");
    weight_ = weight;
    mean_ = mean;
    scatter_ = scatter;
    return Status::ok();
}

void PairAccumulator::reset(int dimension)
{
    weight_ = 0.0;
    meanNow_.setZero(dimension);
    meanBefore_.setZero(dimension);
    scatterNow_.setZero(dimension, dimension);
    scatterCross_.setZero(dimension, dimension);
    scatterBefore_.setZero(dimension, dimension);
}

void PairAccumulator::add(const PostureVector &now, const PostureVector &before)
{
    weight_ += 1.0;
    const double share = 1.0 / weight_;
    const PostureVector dNow = now - meanNow_;
    const PostureVector dBefore = before - meanBefore_;
    meanNow_ += share * dNow;
    meanBefore_ += share * dBefore;
    const double scale = 1.0 - share;
    scatterNow_.noalias() += scale * dNow * dNow.transpose();
    scatterCross_.noalias() += scale * dNow * dBefore.transpose();
    scatterBefore_.noalias() += scale * dBefore * dBefore.transpose();
}

Status PairAccumulator::merge(const PairAccumulator &other)
{
    if (other.dimension() != dimension())
        return Status::error(EINVAL, "cannot merge pair statistics of %d values into %d", other.dimension(),
                             dimension());
    if (other.weight_ <= 0.0) return Status::ok();
    const double total = weight_ + other.weight_;
    const double product = weight_ * other.weight_ / total;
    const PostureVector dNow = other.meanNow_ - meanNow_;
    const PostureVector dBefore = other.meanBefore_ - meanBefore_;
    scatterNow_ += other.scatterNow_;
    scatterCross_ += other.scatterCross_;
    scatterBefore_ += other.scatterBefore_;
    scatterNow_.noalias() += product * dNow * dNow.transpose();
    scatterCross_.noalias() += product * dNow * dBefore.transpose();
    scatterBefore_.noalias() += product * dBefore * dBefore.transpose();
    meanNow_ += (other.weight_ / total) * dNow;
    meanBefore_ += (other.weight_ / total) * dBefore;
    weight_ = total;
    return Status::ok();
}

void PairAccumulator::decay(double factor)
{
    weight_ *= factor;
    scatterNow_ *= factor;
    scatterCross_ *= factor;
    scatterBefore_ *= factor;
}

Status PairAccumulator::assign(double weight, const PostureVector &meanNow, const PostureVector &meanBefore,
                               const PostureMatrix &scatterNow, const PostureMatrix &scatterCross,
                               const PostureMatrix &scatterBefore)
{
    const Eigen::Index m = meanNow.size();
    for (const PostureMatrix *s : {&scatterNow, &scatterCross, &scatterBefore})
        if (s->rows() != m || s->cols() != m)
            return Status::error(EINVAL, "pair statistics of %d values with a %dx%d block", static_cast<int>(m),
                                 static_cast<int>(s->rows()), static_cast<int>(s->cols()));
    if (meanBefore.size() != m) return Status::error(EINVAL, "pair statistics with means of different sizes");
    if (!(weight >= 0.0) || !meanNow.allFinite() || !meanBefore.allFinite() || !finite(scatterNow) ||
        !finite(scatterCross) || !finite(scatterBefore))
        return Status::error(EINVAL, "pair statistics hold a negative weight or non-finite values");
    weight_ = weight;
    meanNow_ = meanNow;
    meanBefore_ = meanBefore;
    scatterNow_ = scatterNow;
    scatterCross_ = scatterCross;
    scatterBefore_ = scatterBefore;
    return Status::ok();
}

void PostureStatistics::reset(int postureSize, double frameRate)
{
    frameRate_ = frameRate;
    frames_.reset(postureSize);
    pairs_.reset(postureSize);
    havePrevious_ = false;
}

void PostureStatistics::addFrame(const PostureVector &x)
{
    frames_.add(x);
    if (havePrevious_) pairs_.add(x, previous_);
    previous_ = x;
    havePrevious_ = true;
}

Status PostureStatistics::merge(const PostureStatistics &other)
{
    if (other.frameRate_ != frameRate_)
        return Status::error(EINVAL, "cannot merge statistics at %g frames/s into statistics at %g frames/s",
                             other.frameRate_, frameRate_);
    ET_TRY(frames_.merge(other.frames_));
    return pairs_.merge(other.pairs_);
}

}  // namespace eigentrack
