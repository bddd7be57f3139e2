#include "g2p/core/clock.h"
#include "g2p/policy/gesture2path_policy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "g2p/core/error.h"
#include "g2p/core/log.h"
#include "g2p/model/predictor.h"

namespace g2p::policy {
namespace {

namespace fs = std::filesystem;

// the softmax of the logits z into p, shifted by the largest logit (no overflow)
void Softmax(const std::vector<float>& z, std::vector<double>* p) {
  const double top = double(*std::max_element(z.begin(), z.end()));
  double sum = 0;
  for (size_t j = 0; j < z.size(); ++j) sum += (*p)[j] = std::exp(double(z[j]) - top);
  for (double& x : *p) x /= sum;
}

class ModelPredictor : public DeltaPredictor {
 public:
  ModelPredictor(const std::string& path, int threads)
      : predictor_(path, model::PredictorOptions{.threads = threads}) {}
  data::WindowShape shape() const override { return predictor_.shape(); }
  void Predict(const uint8_t* const* rgb, const int8_t* const* grids, std::array<float, 2> tau,
               float* deltas, const float* const* inputs) override {
    predictor_.Predict(rgb, grids, tau, deltas, inputs);
  }
  int answer_classes() const override { return predictor_.answer_classes(); }
  void PredictAnswers(const uint8_t* const* rgb, const int8_t* const* grids,
                      std::array<float, 2> tau, float* answers, float* logits,
                      const float* const* inputs) override {
    predictor_.PredictAnswers(rgb, grids, tau, answers, logits, inputs);
  }

 private:
  model::Predictor predictor_;
};

class Ensemble : public DeltaPredictor {
 public:
  explicit Ensemble(std::vector<std::unique_ptr<DeltaPredictor>> members)
      : members_(std::move(members)) {
    Require(!members_.empty(), "an ensemble needs at least one network");
    for (const auto& m : members_) Require(m != nullptr, "an ensemble member is null");
    shape_ = members_[0]->shape();
    classes_ = members_[0]->answer_classes();
    for (size_t i = 1; i < members_.size(); ++i) {
      Require(members_[i]->shape() == shape_,
              "ensemble member {} reads or predicts another shape than member 0", i);
      Require(members_[i]->answer_classes() == classes_,
              "ensemble member {} has {} answer classes, member 0 {}", i,
              members_[i]->answer_classes(), classes_);
    }
    const size_t n = size_t(shape_.l) * 2;
    one_.resize(std::max<size_t>(n, size_t(classes_) * n));
    logits_.resize(size_t(classes_));
    probs_.resize(size_t(classes_));
    mean_.resize(size_t(classes_));
  }
  data::WindowShape shape() const override { return shape_; }
  int answer_classes() const override { return classes_; }
  void Predict(const uint8_t* const* rgb, const int8_t* const* grids, std::array<float, 2> tau,
               float* deltas, const float* const* inputs) override {
    const size_t n = size_t(shape_.l) * 2;
    std::fill_n(deltas, n, 0.f);
    for (auto& m : members_) {
      m->Predict(rgb, grids, tau, one_.data(), inputs);
      for (size_t j = 0; j < n; ++j) deltas[j] += one_[j] / float(members_.size());
    }
  }
  void PredictAnswers(const uint8_t* const* rgb, const int8_t* const* grids,
                      std::array<float, 2> tau, float* answers, float* logits,
                      const float* const* inputs) override {
    const size_t n = size_t(classes_) * size_t(shape_.l) * 2, c = size_t(classes_);
    std::fill_n(answers, n, 0.f);
    std::fill(mean_.begin(), mean_.end(), 0.0);
    for (auto& m : members_) {
      m->PredictAnswers(rgb, grids, tau, one_.data(), logits_.data(), inputs);
      for (size_t j = 0; j < n; ++j) answers[j] += one_[j] / float(members_.size());
      Softmax(logits_, &probs_);
      for (size_t j = 0; j < c; ++j) mean_[j] += probs_[j] / double(members_.size());
    }
    for (size_t j = 0; j < c; ++j) logits[j] = float(std::log(mean_[j]));
  }

 private:
  std::vector<std::unique_ptr<DeltaPredictor>> members_;
  data::WindowShape shape_;
  int classes_ = 0;
  std::vector<float> one_, logits_;  // one member's outputs
  std::vector<double> probs_, mean_;  // its probabilities, and the members' mean
};

}  // namespace

std::unique_ptr<DeltaPredictor> MakeEnsemble(std::vector<std::unique_ptr<DeltaPredictor>> members) {
  return std::make_unique<Ensemble>(std::move(members));
}

void DeltaPredictor::PredictAnswers(const uint8_t* const*, const int8_t* const*,
                                    std::array<float, 2>, float*, float*, const float* const*) {
  Fail("this network has no answer heads (train.net.answer_heads)");
}

void SensorSafetyConfig::Validate() const {
  auto finite_pos = [](double x) { return std::isfinite(x) && x > 0; };
  Require(finite_pos(max_frame_age_s), "safety.max_frame_age_s must be finite and > 0, got {}",
          max_frame_age_s);
  Require(std::isfinite(black_level) && black_level >= 0 && black_level <= 255,
          "safety.black_level must be in [0, 255], got {}", black_level);
  Require(std::isfinite(moving_mps) && moving_mps >= 0, "safety.moving_mps must be >= 0, got {}",
          moving_mps);
  Require(std::isfinite(frozen_min_std) && frozen_min_std >= 0,
          "safety.frozen_min_std must be finite and >= 0, got {}", frozen_min_std);
  Require(max_bad_frames >= 0, "safety.max_bad_frames must be >= 0, got {}", max_bad_frames);
  Require(std::isfinite(min_lidar_valid) && min_lidar_valid >= 0 && min_lidar_valid <= 1,
          "safety.min_lidar_valid must be in [0, 1], got {}", min_lidar_valid);
  Require(std::isfinite(slow_mps) && slow_mps >= 0, "safety.slow_mps must be finite and >= 0, got {}",
          slow_mps);
}

void FaultInjectionConfig::Validate() const {
  Require(std::isfinite(late_probability) && late_probability >= 0 && late_probability <= 1,
          "inject.late_probability must be in [0, 1], got {}", late_probability);
  Require(std::isfinite(late_ms) && late_ms >= 0, "inject.late_ms must be finite and >= 0, got {}",
          late_ms);
}

std::unique_ptr<DeltaPredictor> LoadDeltaPredictor(const std::string& checkpoint_path, int threads) {
  auto first = std::make_unique<ModelPredictor>(checkpoint_path, threads);
  const fs::path path(checkpoint_path);
  std::vector<std::unique_ptr<DeltaPredictor>> members;
  for (int i = 1;; ++i) {
    const fs::path member = path.parent_path() / fmt::format("member_{}", i) / path.filename();
    if (!fs::exists(member)) break;
    members.push_back(std::make_unique<ModelPredictor>(member.string(), threads));
  }
  if (members.empty()) return first;
  members.insert(members.begin(), std::move(first));
  log::info("{}: an ensemble of {} networks (with member_1 .. member_{} beside it)",
            checkpoint_path, members.size(), members.size() - 1);
  return MakeEnsemble(std::move(members));
}

Gesture2PathPolicy::Gesture2PathPolicy(std::unique_ptr<DeltaPredictor> net,
                                       const Gesture2PathConfig& config,
                                       const mpc::MpcConfig& mpc_config, std::string name,
                                       const RobotDescription& robot)
    : net_(std::move(net)), config_(config), name_(std::move(name)), driver_(mpc_config, robot) {
  Require(net_ != nullptr, "Gesture2PathPolicy needs a network");
  config_.Validate();
  shape_ = net_->shape();
  if (config_.period == 0) config_.period = shape_.k;
  // the history ring and the network's inputs, allocated once
  rgb_ring_.assign(shape_.k, std::vector<uint8_t>(size_t(shape_.image_size) * shape_.image_size * 3));
  grid_ring_.assign(shape_.k, std::vector<int8_t>(size_t(shape_.grid_size) * shape_.grid_size));
  input_ring_.assign(shape_.k, std::vector<float>(size_t(shape_.input_dim())));
  frame_fault_.assign(shape_.k, nullptr);
  rgb_ptrs_.resize(shape_.k);
  grid_ptrs_.resize(shape_.k);
  input_ptrs_.resize(shape_.k);
  deltas_.resize(size_t(shape_.l) * 2);
  answers_ = net_->answer_classes();
  answer_deltas_.resize(size_t(answers_) * deltas_.size());
  logits_.resize(size_t(answers_));
  record_.answer_probs.resize(size_t(answers_));
  record_.predicted_path_W.reserve(shape_.l);
  // the plain crossing before a latch needs answer heads and a latch that can latch
  plain_until_latched_ =
      config_.plain_until_latched && answers_ > 0 && config_.latch_probability <= 1;
}

void Gesture2PathPolicy::Reset(const Eigen::Vector2d& goal_W, uint64_t seed) {
  goal_W_ = goal_W;
  inject_rng_ = Rng::Stream(seed, "policy.g2p.inject");
  std::fill(frame_fault_.begin(), frame_fault_.end(), nullptr);
  driver_.Reset();
  pushed_ = 0;
  steps_ = 0;
  has_target_ = false;
  failing_ = false;
  target_t_ = -1;
  answer_ = 0;
  record_.answer = answers_ > 0 ? 0 : -1;
  sure_ = {};
  steady_ = {};
  record_.predicted_path_W.clear();
  record_.reason.clear();
}

void Gesture2PathPolicy::Push(const sim::Observation& obs) {
  Require(obs.image_size == shape_.image_size && obs.rgb.size() == rgb_ring_[0].size(),
          "Gesture2Path: the camera gives {}x{} images, the network expects {}x{} "
          "(set sim.camera resolution to match the checkpoint)",
          obs.image_size, obs.image_size, shape_.image_size, shape_.image_size);
  Require(obs.occupancy.width() == shape_.grid_size && obs.occupancy.height() == shape_.grid_size,
          "Gesture2Path: the occupancy grid is {}x{}, the network expects {}x{}",
          obs.occupancy.width(), obs.occupancy.height(), shape_.grid_size, shape_.grid_size);
  const int slot = static_cast<int>(pushed_ % shape_.k);
  frame_fault_[slot] = CheckFrame(obs, slot);
  if (frame_fault_[slot] && pushed_ > 0)  // a bad frame: the one before it stands in
    rgb_ring_[slot] = rgb_ring_[size_t((slot + shape_.k - 1) % shape_.k)];
  else
    std::copy(obs.rgb.begin(), obs.rgb.end(), rgb_ring_[slot].begin());
  const auto cells = obs.occupancy.data();
  std::copy(cells.begin(), cells.end(), grid_ring_[slot].begin());
  // the input channels the network reads, in its order
  float* in = input_ring_[slot].data();
  for (const std::string& name : shape_.inputs) {
    const Channel* c = FindChannel(obs.channels, name);
    Require(c != nullptr,
            "Gesture2Path: the network reads the observation channel '{}', which the world does "
            "not give (enable it in sim.sensors)", name);
    Require(in + c->values.size() <= input_ring_[slot].data() + input_ring_[slot].size(),
            "Gesture2Path: channel '{}' has {} values, more than the network's inputs hold", name,
            c->values.size());
    in = std::copy(c->values.begin(), c->values.end(), in);
  }
  Require(in == input_ring_[slot].data() + input_ring_[slot].size(),
          "Gesture2Path: the channels [{}] give fewer values than the network's {} inputs",
          fmt::join(shape_.inputs, ", "), shape_.input_dim());
  ++pushed_;
}

const char* Gesture2PathPolicy::CheckFrame(const sim::Observation& obs, int slot) const {
  const SensorSafetyConfig& s = config_.safety;
  if (!s.enabled || obs.rgb.empty()) return nullptr;
  if (obs.t - obs.frame_t > s.max_frame_age_s) return "camera: frames dropped";
  uint64_t sum = 0, sum_sq = 0;
  for (uint8_t b : obs.rgb) sum += b, sum_sq += uint64_t(b) * b;
  const double n = double(obs.rgb.size()), mean = double(sum) / n;
  if (mean < s.black_level) return "camera: black frames";
  const double std = std::sqrt(std::max(0.0, double(sum_sq) / n - mean * mean));
  const auto& previous = rgb_ring_[size_t((slot + shape_.k - 1) % shape_.k)];
  if (pushed_ > 0 && std::abs(obs.velocity.v) > s.moving_mps && std >= s.frozen_min_std &&
      std::equal(obs.rgb.begin(), obs.rgb.end(), previous.begin()))
    return "camera: frozen frames";
  return nullptr;
}

std::pair<int, const char*> Gesture2PathPolicy::CameraFault() const {
  const int64_t n = std::min<int64_t>(pushed_, shape_.k);
  int bad = 0;
  const char* newest = nullptr;
  for (int64_t i = 0; i < n; ++i) {
    const char* why = frame_fault_[size_t((pushed_ - 1 - i) % shape_.k)];
    if (why && !newest) newest = why;
    bad += why != nullptr;
  }
  return {bad, newest};
}

bool Gesture2PathPolicy::PredictTarget(const sim::Observation& obs) {
  // the k newest frames, oldest first; before k frames exist, the first one repeats
  const int k = shape_.k;
  for (int i = 0; i < k; ++i) {
    const int64_t index = std::max<int64_t>(0, pushed_ - k + i);
    const int slot = static_cast<int>(index % k);
    rgb_ptrs_[i] = rgb_ring_[slot].data();
    grid_ptrs_[i] = grid_ring_[slot].data();
    input_ptrs_[i] = input_ring_[slot].data();
  }
  const Eigen::Vector2d tau = obs.pose.InverseTransformPoint(goal_W_);
  const auto t0 = std::chrono::steady_clock::now();
  const std::array<float, 2> tau_f = {static_cast<float>(tau.x()), static_cast<float>(tau.y())};
  if (answers_ > 0)
    PredictAnswer(tau_f);
  else
    net_->Predict(rgb_ptrs_.data(), grid_ptrs_.data(), tau_f, deltas_.data(),
                  shape_.input_dim() > 0 ? input_ptrs_.data() : nullptr);
  record_.net_ms = MsSince(t0);
  if (config_.inject.late_probability > 0 &&
      inject_rng_.Uniform01() < config_.inject.late_probability)
    record_.net_ms += config_.inject.late_ms;  // an injected fault: this answer comes late
  record_.predicted = true;
  // p_t = p_n + R_n sum(delta); the path through the partial sums is kept for pictures
  Eigen::Vector2d sum_R = Eigen::Vector2d::Zero();
  double length = 0;
  bool finite = true;
  record_.predicted_path_W.clear();
  for (int i = 0; i < shape_.l; ++i) {
    const float dx = deltas_[2 * i], dy = deltas_[2 * i + 1];
    finite = finite && std::isfinite(dx) && std::isfinite(dy);
    sum_R += Eigen::Vector2d(dx, dy);
    length += std::hypot(double(dx), double(dy));
    record_.predicted_path_W.push_back(obs.pose * sum_R);
  }
  if (!finite) {
    record_.reason = "non-finite prediction";
    record_.predicted_path_W.clear();
    return false;
  }
  if (record_.net_ms > config_.max_net_ms) {
    record_.reason = "late prediction";
    return false;
  }
  const Eigen::Vector2d last(deltas_[2 * (shape_.l - 1)], deltas_[2 * (shape_.l - 1) + 1]);
  target_W_ = obs.pose * (sum_R + config_.lead_steps * last);
  // one delta per step of the 10 Hz loop, the MPC's step
  predicted_speed_ = length / (shape_.l * driver_.controller().robot().dt);
  return true;
}

void Gesture2PathPolicy::PredictAnswer(std::array<float, 2> tau) {
  net_->PredictAnswers(rgb_ptrs_.data(), grid_ptrs_.data(), tau, answer_deltas_.data(),
                       logits_.data(), shape_.input_dim() > 0 ? input_ptrs_.data() : nullptr);
  // the gesture head's most likely class and its probability (softmax of the logits)
  int best = 0;
  for (int c = 1; c < answers_; ++c)
    if (logits_[size_t(c)] > logits_[size_t(best)]) best = c;
  Softmax(logits_, &record_.answer_probs);
  const double p = record_.answer_probs[size_t(best)];
  int drive = best;  // without a latch the named class drives
  if (config_.latch_probability <= 1) {
    // the latch: one class other than none, sure in latch_predictions predictions in a row
    // and the sustained latch: the same class the most likely at sustained_probability
    const bool other = best != 0 && std::isfinite(p);
    sure_.Update(best, other && p >= config_.latch_probability);
    steady_.Update(best, other && p >= config_.sustained_probability);
    // a first answer after latch_predictions (or sustained_predictions of steady evidence),
    // another in place of it after relatch_predictions (0: never); a streak's run is > 0 only
    // for a class other than none
    const int needed = answer_ == 0 ? config_.latch_predictions : config_.relatch_predictions;
    if (needed > 0 && best != answer_ && sure_.run >= needed) answer_ = best;
    if (answer_ == 0 && config_.sustained_predictions > 0 &&
        steady_.run >= config_.sustained_predictions)
      answer_ = best;
    drive = answer_;
  }
  const size_t n = deltas_.size();
  std::copy_n(answer_deltas_.begin() + long(size_t(drive) * n), n, deltas_.begin());
  record_.answer = drive;
}

Twist Gesture2PathPolicy::Act(const sim::Observation& obs) {
  const auto t0 = std::chrono::steady_clock::now();
  record_.t = obs.t;
  record_.predicted = false;
  record_.net_ms = 0.0;
  Push(obs);
  // bad frames among those the network reads: too many, and no prediction is made or used
  const auto [bad_frames, camera_fault] = CameraFault();
  const bool lidar_degraded =
      config_.safety.enabled && obs.lidar_valid < config_.safety.min_lidar_valid;
  if (bad_frames > config_.safety.max_bad_frames) {
    failing_ = true;
  } else if (steps_ % config_.period == 0) {
    // planning loop: a new intermediate target every `period` steps
    if (PredictTarget(obs)) {
      has_target_ = true;
      failing_ = false;
      target_t_ = obs.t;
      record_.reason.clear();
    } else {
      failing_ = true;
    }
  }
  // after a failure the last good target is held while it is recent, then the goal takes over
  if (failing_) has_target_ = target_t_ >= 0 && obs.t - target_t_ <= config_.hold_target_s;
  ++steps_;
  if (camera_fault)
    record_.reason = camera_fault;
  else if (lidar_degraded)
    record_.reason = "lidar: degraded scan";
  // control loop: the MPC towards p_t, the final goal near the end or when the net failed
  const bool near_goal = (goal_W_ - obs.pose.translation()).norm() < config_.handover_radius_m;
  record_.fallback = !has_target_;
  // plain_until_latched: no answer yet, and the plain crossing drives (none's deltas set the cap)
  const bool plain = plain_until_latched_ && answer_ == 0;
  const Eigen::Vector2d target = (near_goal || !has_target_ || plain) ? goal_W_ : target_W_;
  double cap = config_.speed_cap_factor > 0 && has_target_ && !near_goal
                   ? config_.speed_cap_factor * predicted_speed_
                   : std::numeric_limits<double>::infinity();
  if (camera_fault || lidar_degraded) cap = std::min(cap, config_.safety.slow_mps);
  const Twist cmd = driver_.Drive(obs, target, &record_, cap);
  record_.cycle_ms = MsSince(t0);
  return cmd;
}

}  // namespace g2p::policy
