#include "facecap/sim/performance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {

namespace {

constexpr double kDeg = std::numbers::pi / 180;
// A blink: the lids close in 50 ms and reopen in 120 ms (closed to open within 100-150 ms).
constexpr double kBlinkCloseS = 0.05;
constexpr double kBlinkOpenS = 0.12;
// A fast turn: one period of a 1.5 Hz yaw swing of 30 deg: peak rate 30 * 2 pi * 1.5 = 283 deg/s.
constexpr double kFastTurnHz = 1.5;
constexpr double kFastTurnDeg = 30;

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// 0 -> 1 over the first quarter, 1 in the middle half, 1 -> 0 over the last quarter.
double Envelope(double t, double start, double end) {
  const double ramp = 0.25 * (end - start);
  return SmoothStep((t - start) / ramp) * SmoothStep((end - t) / ramp);
}

}  // namespace

void PerformanceOptions::Check() const {
  if (!(fps > 0 && fps <= 1000)) throw BadInput("--fps", "must be in (0, 1000]");
  if (frames < 1 || frames > 1000000) throw BadInput("--frames", "must be at least 1");
  if (neutral_frames < 10) throw BadInput("neutral_frames", "must be at least 10");
}

Performance::Performance(const Performer& performer, const PerformanceOptions& options)
    : options_(options), contraction_names_(performer.contraction_names()) {
  options_.Check();
  mouth_open_ = performer.ContractionIndex("mouth_open");
  eyelid_left_ = performer.ContractionIndex("eyelid_left");
  eyelid_right_ = performer.ContractionIndex("eyelid_right");
  const double frame_s = 1.0 / options_.fps;
  const double neutral_s = std::min(options_.neutral_frames, options_.frames) * frame_s;
  motion_start_s_ = neutral_s;
  const double duration = duration_s();
  events_.push_back({0, "neutral",
                     "neutral face and still head for " +
                         std::to_string(std::min(options_.neutral_frames, options_.frames)) +
                         " frames"});
  if (duration <= neutral_s) return;

  // The rest of the take: four expressions, then talking, each a fifth of the time.
  const std::vector<std::string> order = {"happiness", "surprise", "anger", "sadness"};
  const double part = (duration - neutral_s) / 5;
  for (size_t i = 0; i < order.size(); ++i) {
    expressions_.emplace_back(order[i], performer.Expression(order[i]));
    segments_.push_back({order[i], neutral_s + i * part, neutral_s + (i + 1) * part});
    events_.push_back({static_cast<int>(std::ceil(segments_.back().start_s * options_.fps)),
                       "expression", order[i]});
  }
  talk_start_s_ = neutral_s + 4 * part;
  talk_end_s_ = duration;
  if (mouth_open_ >= 0) {
    events_.push_back({static_cast<int>(std::ceil(talk_start_s_ * options_.fps)), "talking",
                       "mouth opening and closing at about 4 Hz"});
  }
  // Blinks every 1.7 s from 0.3 s after the neutral start, closed to open in kBlinkOpenS.
  if (eyelid_left_ >= 0 && eyelid_right_ >= 0) {
    for (double t = neutral_s + 0.3; t + kBlinkCloseS + kBlinkOpenS < duration; t += 1.7) {
      blink_starts_s_.push_back(t);
      events_.push_back({static_cast<int>(std::ceil(t * options_.fps)), "blink",
                         "closing 50 ms, closed to open 120 ms"});
    }
  }
  if (options_.stress) {
    for (double t = neutral_s + 1.2; t + 1 / kFastTurnHz < duration; t += 3.5) {
      fast_turn_starts_s_.push_back(t);
    }
    for (double t : fast_turn_starts_s_) {
      // The peak rate of the swing is reached at its start, middle and end.
      const double peak = AngularSpeedDegPerS(t + 0.5 / kFastTurnHz);
      char detail[96];
      std::snprintf(detail, sizeof(detail), "yaw swing of %.0f deg, peak %.0f deg/s over %d frames",
                    kFastTurnDeg, peak, static_cast<int>(std::lround(options_.fps / kFastTurnHz)));
      events_.push_back({static_cast<int>(std::ceil(t * options_.fps)), "fast_turn", detail});
    }
  }
  std::stable_sort(events_.begin(), events_.end(),
                   [](const auto& a, const auto& b) { return a.frame < b.frame; });
}

Eigen::VectorXd Performance::ContractionsAt(double t) const {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(static_cast<int>(contraction_names_.size()));
  for (size_t i = 0; i < segments_.size(); ++i) {
    const double weight = Envelope(t, segments_[i].start_s, segments_[i].end_s);
    if (weight > 0) c += weight * expressions_[i].second;
  }
  if (mouth_open_ >= 0 && t > talk_start_s_ && t < talk_end_s_) {
    // Syllables: the jaw opens and closes at about 4 Hz, with a slower variation in how far.
    const double syllable = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * 4.1 * (t - talk_start_s_));
    const double loudness =
        0.35 + 0.25 * std::sin(2 * std::numbers::pi * 0.7 * (t - talk_start_s_));
    // The stress preset talks with a wide-open mouth, so that the teeth show.
    const double scale = options_.stress ? 1.6 : 1.0;
    c[mouth_open_] += scale * Envelope(t, talk_start_s_, talk_end_s_ + 0.5) * syllable * loudness;
  }
  if (eyelid_left_ >= 0) {
    for (double start : blink_starts_s_) {
      double closure = 0;
      if (t >= start && t < start + kBlinkCloseS) {
        closure = SmoothStep((t - start) / kBlinkCloseS);
      } else if (t >= start + kBlinkCloseS && t < start + kBlinkCloseS + kBlinkOpenS) {
        closure = 1 - SmoothStep((t - start - kBlinkCloseS) / kBlinkOpenS);
      }
      c[eyelid_left_] = std::max(c[eyelid_left_], closure);
      c[eyelid_right_] = std::max(c[eyelid_right_], closure);
    }
    c[eyelid_left_] = std::min(c[eyelid_left_], 1.0);
    c[eyelid_right_] = std::min(c[eyelid_right_], 1.0);
  }
  return c;
}

void Performance::HeadMotion(double t, Eigen::Vector3d* angles,
                             Eigen::Vector3d* translation) const {
  const double s = t - motion_start_s_;
  // The head starts still and eases into motion over half a second.
  const double ease = SmoothStep(s / 0.5);
  const double w = 2 * std::numbers::pi;
  *angles =
      ease * Eigen::Vector3d(35 * kDeg * std::sin(w * s / 4.0),
                             20 * kDeg * std::sin(w * s / 3.1 + 0.7) * std::sin(w * s / 9.0 + 1.2),
                             15 * kDeg * std::sin(w * s / 5.3 + 1.3));
  // Vertical travel is kept to +-30 mm so that the face stays in the raised camera's view.
  *translation =
      ease * Eigen::Vector3d(60 * std::sin(w * s / 6.1), 30 * std::sin(w * s / 4.7 + 0.4),
                             60 * std::sin(w * s / 7.3 + 1.0));
  if (s < 0) {
    angles->setZero();
    translation->setZero();
  }
  for (double start : fast_turn_starts_s_) {
    const double u = t - start;
    if (u >= 0 && u < 1 / kFastTurnHz) {
      angles->x() += kFastTurnDeg * kDeg * std::sin(w * kFastTurnHz * u);
    }
  }
}

Rigid3 Performance::RigFromFaceAt(double t) const {
  Eigen::Vector3d angles, translation;
  HeadMotion(t, &angles, &translation);
  // Straight head: face axes (left, up, out) along rig (+x, -y, -z).
  const Eigen::Matrix3d rig_from_straight_face = Eigen::Vector3d(1, -1, -1).asDiagonal();
  // Yaw about the face's up axis, pitch about its left axis, roll about its out axis.
  const Eigen::Matrix3d head_turn = (Eigen::AngleAxisd(angles.x(), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(angles.y(), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(angles.z(), Eigen::Vector3d::UnitZ()))
                                        .toRotationMatrix();
  Rigid3 rig_from_face;
  rig_from_face.rotation = rig_from_straight_face * head_turn;
  rig_from_face.translation = options_.target_in_rig + translation;
  return rig_from_face;
}

double Performance::AngularSpeedDegPerS(double t) const {
  const double h = 1e-4;
  const Rigid3 before = RigFromFaceAt(t - h), after = RigFromFaceAt(t + h);
  const Eigen::AngleAxisd delta(after.rotation * before.rotation.transpose());
  return delta.angle() / (2 * h) / kDeg;
}

}  // namespace facecap
