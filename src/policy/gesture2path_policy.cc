#include "g2p/core/clock.h"
#include "g2p/policy/gesture2path_policy.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "g2p/core/error.h"
#include "g2p/model/predictor.h"

namespace g2p::policy {
namespace {

class ModelPredictor : public DeltaPredictor {
 public:
  ModelPredictor(const std::string& path, int threads)
      : predictor_(path, model::PredictorOptions{.threads = threads}) {}
  data::WindowShape shape() const override { return predictor_.shape(); }
  void Predict(const uint8_t* const* rgb, const int8_t* const* grids, std::array<float, 2> tau,
               float* deltas, const float* const* inputs) override {
    predictor_.Predict(rgb, grids, tau, deltas, inputs);
  }

 private:
  model::Predictor predictor_;
};

}  // namespace

std::unique_ptr<DeltaPredictor> LoadDeltaPredictor(const std::string& checkpoint_path, int threads) {
  return std::make_unique<ModelPredictor>(checkpoint_path, threads);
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
  rgb_ptrs_.resize(shape_.k);
  grid_ptrs_.resize(shape_.k);
  input_ptrs_.resize(shape_.k);
  deltas_.resize(size_t(shape_.l) * 2);
  record_.predicted_path_W.reserve(shape_.l);
}

void Gesture2PathPolicy::Reset(const Eigen::Vector2d& goal_W, uint64_t) {
  goal_W_ = goal_W;
  driver_.Reset();
  pushed_ = 0;
  steps_ = 0;
  has_target_ = false;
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
  net_->Predict(rgb_ptrs_.data(), grid_ptrs_.data(),
                {static_cast<float>(tau.x()), static_cast<float>(tau.y())}, deltas_.data(),
                shape_.input_dim() > 0 ? input_ptrs_.data() : nullptr);
  record_.net_ms = MsSince(t0);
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

Twist Gesture2PathPolicy::Act(const sim::Observation& obs) {
  const auto t0 = std::chrono::steady_clock::now();
  record_.t = obs.t;
  record_.predicted = false;
  record_.net_ms = 0.0;
  Push(obs);
  // planning loop: a new intermediate target every `period` steps
  if (steps_ % config_.period == 0) {
    has_target_ = PredictTarget(obs);
    if (has_target_) record_.reason.clear();
  }
  ++steps_;
  // control loop: the MPC towards p_t, the final goal near the end or when the net failed
  const bool near_goal = (goal_W_ - obs.pose.translation()).norm() < config_.handover_radius_m;
  record_.fallback = !has_target_;
  const Eigen::Vector2d target = (near_goal || !has_target_) ? goal_W_ : target_W_;
  const double cap = config_.speed_cap_factor > 0 && has_target_ && !near_goal
                        ? config_.speed_cap_factor * predicted_speed_
                        : std::numeric_limits<double>::infinity();
  const Twist cmd = driver_.Drive(obs, target, &record_, cap);
  record_.cycle_ms = MsSince(t0);
  return cmd;
}

}  // namespace g2p::policy
