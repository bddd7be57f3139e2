#include "g2p/model/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <unistd.h>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/log.h"
#include "g2p/core/progress.h"
#include "g2p/core/rng.h"
#include "g2p/model/augment.h"
#include "g2p/model/net.h"
#include "data_parallel.h"

namespace g2p::model {

namespace {

constexpr const char* kMetricsHeader = "epoch,train_l2,val_l2,lr,seconds,val_l2_gesture";

std::atomic<bool> g_sigint{false};

extern "C" void OnSigint(int) {
  g_sigint.store(true);
  // a second Ctrl-C kills the process the usual way
  std::signal(SIGINT, SIG_DFL);
}

// installs the Ctrl-C handler for the lifetime of a training run
class SigintScope {
 public:
  explicit SigintScope(bool enabled) : enabled_(enabled) {
    g_sigint.store(false);
    if (enabled_) previous_ = std::signal(SIGINT, OnSigint);
  }
  ~SigintScope() {
    if (enabled_) std::signal(SIGINT, previous_);
  }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  bool enabled_;
  void (*previous_)(int) = SIG_DFL;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// cosine decay from lr to lr * final_fraction over the epochs (epoch is 1-based)
double LearningRate(const TrainConfig& c, int epoch) {
  if (c.epochs <= 1 || c.lr_final_fraction >= 1.0) return c.lr;
  const double t = double(epoch - 1) / double(c.epochs - 1);
  return c.lr * (c.lr_final_fraction + (1 - c.lr_final_fraction) * 0.5 * (1 + std::cos(M_PI * t)));
}

// the demo-major order: the pool's demos in a seeded order, `group` demos at a time, the pool
// entries of each group shuffled together; as many passes as `count` needs
std::vector<int64_t> DemoMajorOrder(uint64_t seed, int epoch, const data::WindowSource& source,
                                    const std::vector<int64_t>& pool, int64_t count, int group) {
  Rng rng = Rng::Stream(seed, "model.demo_order", uint64_t(epoch));
  std::map<int64_t, std::vector<int64_t>> by_demo;
  for (int64_t w : pool) by_demo[source.DemoOf(w)].push_back(w);
  std::vector<const std::vector<int64_t>*> demos;
  for (const auto& [d, windows] : by_demo) demos.push_back(&windows);
  std::vector<int64_t> order;
  order.reserve(size_t(count));
  while (int64_t(order.size()) < count) {
    rng.Shuffle(demos.begin(), demos.end());
    for (size_t g = 0; g < demos.size() && int64_t(order.size()) < count; g += size_t(group)) {
      std::vector<int64_t> buffer;
      for (size_t d = g; d < std::min(demos.size(), g + size_t(group)); ++d)
        buffer.insert(buffer.end(), demos[d]->begin(), demos[d]->end());
      rng.Shuffle(buffer.begin(), buffer.end());
      for (size_t i = 0; i < buffer.size() && int64_t(order.size()) < count; ++i)
        order.push_back(buffer[i]);
    }
  }
  return order;
}

// the epoch's window order: seeded permutations of the pool, as many as needed
std::vector<int64_t> EpochOrder(uint64_t seed, int epoch, const std::vector<int64_t>& pool,
                                int64_t count) {
  Rng rng = Rng::Stream(seed, "model.batch_order", uint64_t(epoch));
  std::vector<int64_t> perm(pool.size());
  std::vector<int64_t> order;
  order.reserve(size_t(count));
  while (int64_t(order.size()) < count) {
    std::copy(pool.begin(), pool.end(), perm.begin());
    rng.Shuffle(perm.begin(), perm.end());
    for (size_t i = 0; i < perm.size() && int64_t(order.size()) < count; ++i)
      order.push_back(perm[i]);
  }
  return order;
}

struct ValidationL2 {
  double all = 0;                   // mean per-window L2 over every scored window
  double gesture = std::nan("");    // ... over the gesture-phase windows among them
};

// the per-window L2 sums of `net` over the windows `indices`: {sum, count, gesture-phase sum,
// gesture-phase count}
std::vector<double> ValidationSums(Gesture2PathNetImpl& net, const data::WindowSource& source,
                                   const std::vector<int64_t>& indices, int batch_size,
                                   const TrainConfig& config) {
  const std::vector<std::array<double, 2>> l2 = WindowL2(net, source, indices, batch_size);
  double sum = 0, sum_gesture = 0;
  int64_t n_gesture = 0;
  for (size_t j = 0; j < indices.size(); ++j) {
    const double window_l2 = l2[j][0] + l2[j][1];
    sum += window_l2;
    if (InGesturePhase(source, indices[j], config)) {
      sum_gesture += window_l2;
      ++n_gesture;
    }
  }
  return {sum, double(indices.size()), sum_gesture, double(n_gesture)};
}

ValidationL2 ValidationMeans(const std::vector<double>& sums) {
  ValidationL2 out;
  out.all = sums[0] / sums[1];
  if (sums[3] > 0) out.gesture = sums[2] / sums[3];
  return out;
}

nlohmann::json HistoryToJson(const std::vector<EpochMetrics>& history, int best_epoch) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& m : history) {
    const nlohmann::json gesture =
        std::isnan(m.val_l2_gesture) ? nlohmann::json() : nlohmann::json(m.val_l2_gesture);
    rows.push_back({m.epoch, m.train_l2, m.val_l2, m.lr, m.seconds, gesture});
  }
  return {{"history", rows}, {"best_epoch", best_epoch}};
}

std::vector<EpochMetrics> HistoryFromJson(const std::string& text, const std::string& path,
                                          int* best_epoch) {
  std::vector<EpochMetrics> history;
  try {
    const auto j = nlohmann::json::parse(text);
    for (const auto& r : j.at("history")) {
      EpochMetrics m{r.at(0).get<int>(), r.at(1).get<double>(), r.at(2).get<double>(),
                     r.at(3).get<double>(), r.at(4).get<double>()};
      if (r.size() > 5 && r.at(5).is_number()) m.val_l2_gesture = r.at(5).get<double>();
      history.push_back(m);
    }
    *best_epoch = j.at("best_epoch").get<int>();
  } catch (const std::exception& e) {
    Fail("checkpoint '{}' has an unreadable training history: {}", path, e.what());
  }
  return history;
}

void WriteMetricsCsv(const std::vector<EpochMetrics>& history, const std::string& path) {
  std::string text = std::string(kMetricsHeader) + "\n";
  for (const auto& m : history) {
    const std::string gesture =
        std::isnan(m.val_l2_gesture) ? "" : fmt::format("{:.9g}", m.val_l2_gesture);
    text += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.3f},{}\n", m.epoch, m.train_l2, m.val_l2, m.lr,
                        m.seconds, gesture);
  }
  WriteFileAtomic(path, text);
}

}  // namespace

std::vector<int64_t> EpochWindowOrder(const TrainConfig& config, const data::WindowSource& source,
                                      const std::vector<int64_t>& pool, int epoch, int64_t count) {
  return config.shuffle_demos > 0
             ? DemoMajorOrder(config.seed, epoch, source, pool, count, config.shuffle_demos)
             : EpochOrder(config.seed, epoch, pool, count);
}

bool InGesturePhase(const data::WindowSource& source, int64_t index, const TrainConfig& c) {
  const double s = source.SinceOnset(index);
  return s != data::kNoOnset && s >= c.gesture_phase_s[0] && s <= c.gesture_phase_s[1];
}

// The sampling pool: every training window once, gesture-phase windows gesture_weight times;
// with balance_gestures each gesture's windows round(largest gesture count / its count) times.
// Logs how many windows are in the gesture phase (and the gesture weights when balancing).
std::vector<int64_t> SamplingPool(const data::WindowSource& source, const TrainConfig& c) {
  std::map<std::string, int64_t> count;
  std::vector<std::string> gesture(c.balance_gestures ? size_t(source.size()) : 0);
  if (c.balance_gestures)
    for (int64_t i = 0; i < source.size(); ++i) ++count[gesture[size_t(i)] = source.GestureOf(i)];
  int64_t largest = 0;
  for (const auto& [g, n] : count) largest = std::max(largest, n);
  std::map<std::string, int> weight;
  for (const auto& [g, n] : count)
    weight[g] = std::max(1, int(std::lround(double(largest) / double(n))));
  std::vector<int64_t> pool;
  pool.reserve(size_t(source.size()));
  int64_t phase = 0;
  for (int64_t i = 0; i < source.size(); ++i) {
    const bool in_phase = InGesturePhase(source, i, c);
    phase += in_phase;
    int copies = c.gesture_weight > 1 && in_phase ? c.gesture_weight : 1;
    if (c.balance_gestures) copies *= weight[gesture[size_t(i)]];
    for (int j = 0; j < copies; ++j) pool.push_back(i);
  }
  log::info("gesture phase [{:g}, {:g}] s after the onset: {} of {} training windows (sampled x{})",
            c.gesture_phase_s[0], c.gesture_phase_s[1], phase, source.size(), c.gesture_weight);
  if (c.balance_gestures && count.size() > 1) {
    std::string text;
    for (const auto& [g, n] : count)
      text += fmt::format("{}{} {} windows x{}", text.empty() ? "" : ", ", g.empty() ? "?" : g, n,
                          weight[g]);
    log::info("balanced gestures: {}", text);
  }
  return pool;
}

std::vector<EpochMetrics> ReadMetricsCsv(const std::string& path) {
  const std::string text = ReadFile(path);
  std::vector<EpochMetrics> rows;
  size_t pos = text.find('\n');
  const std::string header = pos == std::string::npos ? text : text.substr(0, pos);
  // files from before the gesture-phase column have the first five columns only
  const bool with_gesture = header == kMetricsHeader;
  Require(with_gesture || header == "epoch,train_l2,val_l2,lr,seconds",
          "'{}' is not a metrics.csv (bad header)", path);
  int line = 1;
  while (++line, pos + 1 < text.size()) {
    const size_t end = text.find('\n', pos + 1);
    const std::string row = text.substr(pos + 1, end - pos - 1);
    pos = end == std::string::npos ? text.size() : end;
    if (row.empty()) continue;
    EpochMetrics m;
    double gesture = 0;
    const int fields = std::sscanf(row.c_str(), "%d,%lf,%lf,%lf,%lf,%lf", &m.epoch, &m.train_l2,
                                   &m.val_l2, &m.lr, &m.seconds, &gesture);
    Require(fields >= 5, "{}:{}: expected {} comma-separated numbers", path, line,
            with_gesture ? "5 or 6" : "5");
    if (fields == 6) m.val_l2_gesture = gesture;
    rows.push_back(m);
  }
  return rows;
}

TrainResult Train(const TrainConfig& config_in, const data::WindowSource& train_in,
                  const data::WindowSource& val, const TrainRun& run) {
  // augmentation: the mirror images of the left/right windows join the training windows
  std::optional<MirroredWindows> mirrored;
  if (config_in.mirror) mirrored.emplace(train_in);
  const data::WindowSource& train = mirrored ? *mirrored : train_in;
  if (mirrored)
    log::info("mirror augmentation: {} mirrored left/right windows added to {}",
              train.size() - train_in.size(), train_in.size());
  // tiny Adam moments and activations would otherwise become denormals, which are very slow
  at::globalContext().setFlushDenormal(true);
  // the window shape comes from the data
  const data::WindowShape shape = train.shape();
  Require(val.shape() == shape,
          "validation windows (k={}, l={}, image {}, grid {}) differ from training windows "
          "(k={}, l={}, image {}, grid {})",
          val.shape().k, val.shape().l, val.shape().image_size, val.shape().grid_size, shape.k,
          shape.l, shape.image_size, shape.grid_size);
  Require(train.size() > 0, "no training windows");
  Require(val.size() > 0, "no validation windows");
  Require(!run.out_dir.empty(), "training needs an output folder");
  TrainConfig config = config_in;
  config.net.k = shape.k;
  config.net.l = shape.l;
  config.net.image_size = shape.image_size;
  config.net.grid_size = shape.grid_size;
  config.Validate();

  TuneMalloc();
  torch::set_num_threads(config.threads);
  // a rank of a data-parallel job: rendezvous first, so a missing rank fails before any work
  std::optional<internal::DataParallel> dp;
  if (run.distributed.enabled()) {
    Require(config.batch_size % run.distributed.world_size == 0,
            "data-parallel training: batch_size {} is not divisible by WORLD_SIZE {} (every rank "
            "trains on batch_size / WORLD_SIZE windows of each batch)",
            config.batch_size, run.distributed.world_size);
    dp.emplace(run.distributed);
  }
  const bool root = !dp || dp->rank() == 0;
  if (root) MakeDirs(run.out_dir);
  const std::filesystem::path dir(run.out_dir);
  TrainResult result;
  result.best_path = (dir / "best.pt").string();
  result.last_path = (dir / "last.pt").string();
  const std::string metrics_path = (dir / "metrics.csv").string();
  const std::string curve_path = (dir / "curve.png").string();
  if (root) WriteConfig(config, (dir / "config.yaml").string());
  const std::string run_config =
      run.run_config_json.empty() ? ToJson(config).dump() : run.run_config_json;

  // the network: fresh (seeded, statistics from the training windows) or from last.pt
  Gesture2PathNet net{nullptr};
  int start_epoch = 0;
  result.best_val_l2 = std::numeric_limits<double>::infinity();
  // the other ranks of a job resume from rank 0's last.pt, sent over the process group
  std::string resume_path = result.last_path;
  if (run.resume && dp) {
    const std::string bytes = dp->BroadcastBytes(root ? ReadFile(result.last_path) : "");
    if (!root) {
      resume_path = (std::filesystem::temp_directory_path() /
                     fmt::format("g2p_rank{}_{}_last.pt", dp->rank(), ::getpid()))
                        .string();
      WriteFileAtomic(resume_path, bytes);
    }
  }
  if (run.resume) {
    LoadedCheckpoint loaded = LoadCheckpoint(resume_path, &config.net);
    net = loaded.net;
    start_epoch = loaded.info.epoch;
    result.history = HistoryFromJson(loaded.train_state_json, result.last_path, &result.best_epoch);
    if (result.best_epoch > 0) result.best_val_l2 = loaded.info.best_val_l2;
    log::info("resuming {} after epoch {} (best val L2 {:.6g} at epoch {})", result.last_path,
              start_epoch, result.best_val_l2, result.best_epoch);
  } else {
    torch::manual_seed(config.seed);
    net = Gesture2PathNet(config.net);
    net->SetStats(ComputeNormStats(train, config.norm_max_windows));
  }
  net->train();
  torch::optim::Adam optimizer(
      net->parameters(), torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay));
  if (run.resume) LoadOptimizerState(resume_path, &optimizer);
  if (resume_path != result.last_path) std::filesystem::remove(resume_path);
  const std::vector<torch::Tensor> parameters = net->parameters();
  if (dp) {
    // every rank starts from rank 0's weights and normalization buffers
    std::vector<torch::Tensor> state = parameters;
    for (const auto& b : net->buffers()) state.push_back(b);
    dp->Broadcast(state);
  }

  // a fixed validation subset (evenly spaced) or every validation window
  std::vector<int64_t> val_indices;
  const int64_t val_n = config.val_max_windows > 0
                            ? std::min<int64_t>(val.size(), config.val_max_windows)
                            : val.size();
  for (int64_t i = 0; i < val_n; ++i)
    if (!dp || i % dp->world_size() == dp->rank()) val_indices.push_back(i * val.size() / val_n);

  const int64_t batches = config.batches_per_epoch > 0
                              ? config.batches_per_epoch
                              : (train.size() + config.batch_size - 1) / config.batch_size;
  const int64_t bs = config.batch_size;
  // this rank's slice of every global batch
  const int64_t rank_bs = dp ? bs / dp->world_size() : bs;
  const int64_t rank_offset = dp ? dp->rank() * rank_bs : 0;
  const std::vector<int64_t> pool = SamplingPool(train, config);

  auto save = [&](const std::string& path, int epoch, bool with_optimizer) {
    if (!root) return;
    CheckpointMeta meta;
    meta.epoch = epoch;
    meta.best_val_l2 = result.best_val_l2;
    meta.run_config_json = run_config;
    meta.train_state_json = HistoryToJson(result.history, result.best_epoch).dump();
    SaveCheckpoint(path, *net, meta, with_optimizer ? &optimizer : nullptr);
  };

  SigintScope sigint(run.handle_sigint);
  auto stop_requested = [&] { return g_sigint.load() || (run.stop && run.stop->load()); };
  std::optional<Progress> progress;
  if (run.show_progress && root)
    progress.emplace("train", int64_t(config.epochs - start_epoch) * batches, "batches",
                     config.progress_period_s);
  int64_t done = 0;
  double last_train = std::nan(""), last_val = std::nan(""), last_gesture = std::nan("");
  if (!result.history.empty()) {  // a resumed run that is already complete reports its last epoch
    last_train = result.history.back().train_l2;
    last_val = result.history.back().val_l2;
  }

  for (int epoch = start_epoch + 1; epoch <= config.epochs && !result.interrupted; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    const double lr = LearningRate(config, epoch);
    for (auto& group : optimizer.param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    const std::vector<int64_t> order = EpochWindowOrder(config, train, pool, epoch, batches * bs);
    auto indices_of = [&](int64_t b) {
      const long first = long(b * bs + rank_offset);
      return std::vector<int64_t>(order.begin() + first, order.begin() + first + long(rank_bs));
    };
    // the next batch is assembled in a second thread while this one trains
    auto assemble = [&train](std::vector<int64_t> idx) { return AssembleBatch(train, idx); };
    std::future<Batch> next = std::async(
        config.prefetch ? std::launch::async : std::launch::deferred, assemble, indices_of(0));
    double loss_sum = 0;
    int64_t batches_done = 0;
    for (int64_t b = 0; b < batches; ++b) {
      if (!dp && stop_requested()) {
        result.interrupted = true;
        break;
      }
      Batch batch = next.get();
      if (b + 1 < batches)
        next = std::async(config.prefetch ? std::launch::async : std::launch::deferred, assemble,
                          indices_of(b + 1));
      // one Adam step on the L2 of the deltas
      optimizer.zero_grad();
      const auto loss = DeltaL2(net->forward(batch.rgb, batch.grid, batch.tau), batch.deltas);
      loss.backward();
      bool stop_now = false;
      if (dp) {
        // the reducer: every rank steps with the mean gradient of the global batch; the losses
        // and the stop requests are summed in the same round
        dp->AverageGradients(parameters);
        const std::vector<double> sums = dp->Sum({loss.item<double>(), stop_requested() ? 1.0 : 0.0});
        last_train = sums[0] / dp->world_size();
        stop_now = sums[1] > 0;
      } else {
        last_train = loss.item<double>();
      }
      optimizer.step();
      loss_sum += last_train;
      ++batches_done;
      ++done;
      if (progress) {
        const double rate = double(batches_done) / std::max(1e-9, Seconds(t0));
        std::string val_text = std::isnan(last_val) ? "-" : fmt::format("{:.4g}", last_val);
        if (!std::isnan(last_gesture))
          val_text += fmt::format(" (gesture phase {:.4g})", last_gesture);
        progress->Update(done, fmt::format("epoch {}/{} | {:.2f} batch/s | train {:.4g} | val {}",
                                           epoch, config.epochs, rate, last_train, val_text));
      }
      if (stop_now) {  // after a completed step, on every rank at once
        result.interrupted = true;
        break;
      }
    }
    if (next.valid()) next.wait();
    if (result.interrupted) {
      // keep what was learned; the interrupted epoch is run again on resume
      save(result.last_path, epoch - 1, true);
      log::warn("interrupted in epoch {}: saved {} (resume with --resume)", epoch,
                result.last_path);
      break;
    }

    // validation, checkpoints, metrics, curve
    EpochMetrics m;
    m.epoch = epoch;
    m.train_l2 = loss_sum / double(std::max<int64_t>(1, batches_done));
    std::vector<double> sums = ValidationSums(*net, val, val_indices, int(bs), config);
    if (dp) sums = dp->Sum(sums);
    const ValidationL2 v = ValidationMeans(sums);
    m.val_l2 = v.all;
    m.val_l2_gesture = v.gesture;
    m.lr = lr;
    m.seconds = Seconds(t0);
    last_val = m.val_l2;
    last_gesture = m.val_l2_gesture;
    result.history.push_back(m);
    if (m.val_l2 < result.best_val_l2) {
      result.best_val_l2 = m.val_l2;
      result.best_epoch = epoch;
      save(result.best_path, epoch, false);
    }
    save(result.last_path, epoch, true);
    if (config.save_every > 0 && epoch % config.save_every == 0)
      save(fmt::format("{}/epoch_{:03d}.pt", run.out_dir, epoch), epoch, false);
    if (root) {
      WriteMetricsCsv(result.history, metrics_path);
      DrawTrainingCurve(result.history, curve_path, run.out_dir);
    }
    log::debug("epoch {}: train {:.6g} val {:.6g} lr {:.3g} {:.1f}s", epoch, m.train_l2, m.val_l2,
               m.lr, m.seconds);
    if (run.on_epoch) run.on_epoch(m);
    const bool stop_after_epoch =
        dp ? dp->Sum({stop_requested() ? 1.0 : 0.0})[0] > 0 : stop_requested();
    if (stop_after_epoch && epoch < config.epochs) {
      result.interrupted = true;
      log::warn("interrupted after epoch {}: {} is up to date (resume with --resume)", epoch,
                result.last_path);
    }
  }
  if (dp && dp->reduce_calls() > 0)
    log::info("data-parallel rank {} of {}: gradient all-reduce {:.2f} ms per step ({} steps)",
              dp->rank(), dp->world_size(), dp->reduce_ms() / double(dp->reduce_calls()),
              dp->reduce_calls());
  if (progress)
    progress->Finish(fmt::format("train {:.4g} | val {:.4g} | best {:.4g} (epoch {})", last_train,
                                 last_val, result.best_val_l2, result.best_epoch));
  return result;
}

TrainResult TrainFromSources(const TrainConfig& config, const data::WindowSource& train,
                             const data::WindowSource& val, const TrainRun& run) {
  const auto s = train.shape();
  log::info("training on {} windows, validating on {} (k={}, l={}, image {}, grid {}) -> {}",
            train.size(), val.size(), s.k, s.l, s.image_size, s.grid_size, run.out_dir);
  TrainResult result = Train(config, train, val, run);
  if (run.distributed.rank > 0)
    log::info("rank {} of {} done (rank 0 wrote {})", run.distributed.rank,
              run.distributed.world_size, run.out_dir);
  else if (result.best_epoch > 0)
    log::info("best validation L2 {:.6g} m^2 at epoch {}: {}", result.best_val_l2,
              result.best_epoch, result.best_path);
  return result;
}

}  // namespace g2p::model
