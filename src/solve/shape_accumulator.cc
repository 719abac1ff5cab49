#include "solve/shape_accumulator.h"

#include <cmath>

#include "core/error.h"

namespace bodies {

double ShapeQuadratic::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& s) const {
  BODIES_CHECK(s.size() == r.size(), "shape size differs from the quadratic's");
  return s.dot(A * s) - 2 * s.dot(r) + c;
}

bool ShapeQuadratic::AllFinite() const {
  return A.allFinite() && r.allFinite() && std::isfinite(c);
}

void ShapeAccumulatorOptions::Check() const {
  if (!(temporal_decay > 0 && temporal_decay <= 1)) {
    ThrowInputError("ShapeAccumulatorOptions", "temporal_decay must be in (0, 1]");
  }
}

ShapeAccumulator::ShapeAccumulator(int num_shapes, const ShapeAccumulatorOptions& options)
    : options_(options) {
  options_.Check();
  BODIES_CHECK(num_shapes >= 0, "negative number of blendshapes");
  quadratic_.A.resize(num_shapes, num_shapes);
  quadratic_.r.resize(num_shapes);
  jty_buffer_.resize(num_shapes);
  Reset();
}

void ShapeAccumulator::Reset() {
  quadratic_.A.setZero();
  quadratic_.r.setZero();
  quadratic_.c = 0;
  temporal_weight_ = 0;
  num_frames_ = 0;
}

bool ShapeAccumulator::AddFrame(const Eigen::Ref<const Eigen::MatrixXd>& jtj,
                                const Eigen::Ref<const Eigen::VectorXd>& jty, double yty) {
  const int s = num_shapes();
  BODIES_CHECK(jtj.rows() == s && jtj.cols() == s && jty.size() == s,
               "frame constraints sized differently from the accumulator");
  if (!jtj.allFinite() || !jty.allFinite() || !std::isfinite(yty)) return false;

  // Eq. 12, then Eq. 13-14 (and the same recursion for the constant term c).
  const double previous_weight = temporal_weight_;
  temporal_weight_ = options_.temporal_decay * previous_weight + 1;
  const double keep = options_.temporal_decay * previous_weight / temporal_weight_;
  const double add = 1 / temporal_weight_;
  quadratic_.A = keep * quadratic_.A + add * jtj;
  quadratic_.r = keep * quadratic_.r + add * jty;
  quadratic_.c = keep * quadratic_.c + add * yty;
  ++num_frames_;
  return true;
}

bool ShapeAccumulator::AddLinearization(
    const NormalEquations& frame, const Eigen::Ref<const Eigen::VectorXd>& shape_at_linearization) {
  const auto& s0 = shape_at_linearization;
  BODIES_CHECK(frame.size() == num_shapes() && s0.size() == num_shapes(),
               "linearization sized differently from the accumulator");
  jty_buffer_.noalias() = frame.JtJ * s0;
  const double yty = s0.dot(jty_buffer_) - 2 * s0.dot(frame.Jtr) + frame.cost;
  jty_buffer_ -= frame.Jtr;
  return AddFrame(frame.JtJ, jty_buffer_, yty);
}

}  // namespace bodies
